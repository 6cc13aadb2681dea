#!/usr/bin/env bash
# Installs the dependencies (Chromium and Xvfb for the report's and the viewer's tests), builds
# (the Python module too), and runs the whole test suite with ctest (pytest included); then
# the unit suite and a threaded end-to-end run under ASan + UBSan (scripts/asan.sh), the
# threaded tests under TSan (scripts/tsan.sh) and each fuzz target for 5000 executions on its
# seeds (scripts/fuzz.sh). Any failure fails; each stage's time is printed.
# Tests that need ../shared/data (or $CUBEMAP_SHARED_DATA) skip when it is absent, and fail
# when CUBEMAP_SHARED_DATA is set but a test cannot find it there (.ci/run sets it).
set -euo pipefail
cd "$(dirname "$0")/.."
# Chromium opens the HTML report, Xvfb (with xauth, which xvfb-run needs and apt only
# recommends) gives the live viewer a display and xdotool its keys
# (tests/cli).
# Each stage's time, for keeping the whole under CI's budget (README).
stage() { echo "test.sh: $1 done at $((SECONDS / 60)) min $((SECONDS % 60)) s"; }
bash scripts/install_deps.sh chromium fonts-liberation xvfb xauth xdotool
stage "dependencies"
jobs="$(nproc)"
# The benchmarks are built: their smoke tests (benchmarks/*_smoke) run each once, no time
# asserted. -g1 (line tables: a failure's stack still names lines) compiles in 30 % less time
# than -g.
cmake -S . -B build-test -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DCUBEMAP_BUILD_PYTHON=ON -DCUBEMAP_BUILD_BENCHMARKS=ON
cmake --build build-test -j"$jobs"
stage "build"
ctest --test-dir build-test --output-on-failure -j"$jobs"
stage "test suite"
bash scripts/asan.sh
stage "ASan + UBSan"
bash scripts/tsan.sh
stage "TSan"
# 5000 executions per fuzz target from a fixed seed: the same run on every machine.
FUZZ_RUNS="${CUBEMAP_FUZZ_RUNS:-5000}" FUZZ_SEED=1 bash scripts/fuzz.sh
stage "fuzzing"
