"""Fixtures of the Python tests: the C++ reference program and the shared data folder."""
import json
import os
import subprocess

import pytest


@pytest.fixture
def reference(tmp_path):
    """reference(request) -> the C++ library's answers to a JSON request (reference_values.cc)."""
    program = os.environ.get("CUBEMAP_REFERENCE_VALUES")
    if not program:
        pytest.skip("CUBEMAP_REFERENCE_VALUES is not set (run through ctest)")

    def run(request):
        path = tmp_path / "request.json"
        path.write_text(json.dumps(request))
        out = subprocess.run([program, str(path)], check=True, capture_output=True, text=True)
        return json.loads(out.stdout)

    return run


@pytest.fixture
def shared_data():
    """The shared reference data folder; the test skips when it is absent, and fails when
    CUBEMAP_SHARED_DATA names a folder without it (CI sets it where the folder exists)."""
    required = os.environ.get("CUBEMAP_SHARED_DATA")
    folder = required or os.environ.get("CUBEMAP_SHARED_DATA_DEFAULT")
    if not folder or not os.path.isdir(os.path.join(folder, "calib")):
        if required:
            pytest.fail(f"CUBEMAP_SHARED_DATA={required} holds no calib/ folder")
        pytest.skip("shared reference data not found; set CUBEMAP_SHARED_DATA")
    return folder
