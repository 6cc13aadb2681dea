"""The Python module against the C++ library: the same numbers for cameras of every model,
remapping, the inlier metrics and essential RANSAC."""
import math

import numpy as np
import pytest

import cubemap

KALIBR = {
    "kb": """cam0:
  camera_model: pinhole
  intrinsics: [190.98, 190.97, 254.93, 256.90]
  distortion_model: equidistant
  distortion_coeffs: [0.0034, 0.0007, -0.0020, 0.0002]
  resolution: [512, 512]
""",
    "ds": """cam0:
  camera_model: ds
  intrinsics: [-0.172, 0.593, 158.3, 158.3, 255.0, 256.9]
  distortion_model: none
  distortion_coeffs: []
  resolution: [512, 512]
""",
    "eucm": """cam0:
  camera_model: eucm
  intrinsics: [0.63, 1.04, 191.0, 191.0, 255.0, 256.9]
  distortion_model: none
  distortion_coeffs: []
  resolution: [512, 512]
""",
    "ucm": """cam0:
  camera_model: omni
  intrinsics: [1.2, 330.0, 330.0, 376.5, 239.5]
  distortion_model: radtan
  distortion_coeffs: [-0.01, 0.002, 0.0003, -0.0002]
  resolution: [754, 480]
""",
    "pinhole": """cam0:
  camera_model: pinhole
  intrinsics: [260.0, 261.0, 376.5, 239.5]
  distortion_model: radtan
  distortion_coeffs: [-0.05, 0.01, 0.0005, -0.0003]
  resolution: [754, 480]
""",
}


def camera_files(folder):
    """A calibration file per model; the OCamCalib one written by the module itself."""
    paths = {}
    for name, text in KALIBR.items():
        paths[name] = folder / f"{name}.yaml"
        paths[name].write_text(text)
    paths["ocam"] = folder / "calib_results.txt"
    paths["ocam"].write_text(cubemap.camera_file_text(cubemap.lafida_cam0()))
    return paths


def random_rays(rng, n, max_angle_deg):
    theta = np.radians(max_angle_deg) * np.sqrt(rng.uniform(0, 1, n))
    phi = rng.uniform(0, 2 * math.pi, n)
    length = rng.uniform(0.5, 3.0, n)
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], 1) * length[:, None]


def as_array(values, width):
    return np.array([[math.nan] * width if v is None else v for v in values], dtype=float)


def test_every_model_projects_and_unprojects_as_the_library_does(tmp_path, reference):
    rng = np.random.default_rng(1)
    paths = camera_files(tmp_path)
    rays = random_rays(rng, 400, 100.0)
    pixels = np.stack([rng.uniform(-20, 774, 400), rng.uniform(-20, 500, 400)], 1)
    answer = reference({"cameras": [str(p) for p in paths.values()], "rays": rays.tolist(),
                        "pixels": pixels.tolist(), "bearings1": [], "bearings2": [],
                        "rotation": np.eye(3).tolist(), "translation": [1, 0, 0],
                        "face_size": 100, "metrics": [], "seed": 0})
    for (name, path), cpp in zip(paths.items(), answer["cameras"]):
        camera = cubemap.read_camera(str(path))
        assert camera.model == cpp["model"], name
        assert camera.fov_degrees == pytest.approx(cpp["fov_degrees"], abs=1e-12)
        projected, seen = camera.project(rays)
        expected = as_array(cpp["project"], 2)
        np.testing.assert_array_equal(seen, ~np.isnan(expected[:, 0]), err_msg=name)
        np.testing.assert_allclose(projected[seen], expected[seen], rtol=0, atol=1e-9, err_msg=name)
        assert np.isnan(projected[~seen]).all()
        unprojected, valid = camera.unproject(pixels)
        expected = as_array(cpp["unproject"], 3)
        np.testing.assert_array_equal(valid, ~np.isnan(expected[:, 0]), err_msg=name)
        np.testing.assert_allclose(unprojected[valid], expected[valid], rtol=0, atol=1e-12, err_msg=name)
        assert seen.sum() > 100 and valid.sum() > 100, name


def test_unproject_inverts_project(tmp_path):
    rng = np.random.default_rng(2)
    for name, path in camera_files(tmp_path).items():
        camera = cubemap.read_camera(str(path))
        rays = random_rays(rng, 300, 95.0)
        pixels, seen = camera.project(rays)
        back, valid = camera.unproject(pixels[seen])
        assert valid.all(), name
        unit = rays[seen] / np.linalg.norm(rays[seen], axis=1, keepdims=True)
        # OCamCalib projects through its fitted inverse polynomial (0.05 px at most).
        tolerance = 2e-4 if name == "ocam" else 1e-9
        np.testing.assert_allclose(back, unit, rtol=0, atol=tolerance, err_msg=name)


def test_the_shared_calibrations_read(shared_data):
    kb = cubemap.read_camera(f"{shared_data}/calib/tumvi_512_kalibr_equidistant.yaml")
    assert (kb.model, kb.width, kb.height) == ("kb4", 512, 512)
    ds = cubemap.read_cameras(f"{shared_data}/calib/basalt/tumvi_512_ds_calib.json")
    assert len(ds) == 2 and ds[0].model == "ds"
    # One physical camera in two models: within 0.1 px of each other 10 degrees off the axis.
    theta = math.radians(10)
    ray = np.array([[math.sin(theta) * 0.6, math.sin(theta) * 0.8, math.cos(theta)]])
    assert np.linalg.norm(kb.project(ray)[0] - ds[0].project(ray)[0]) < 0.1
    ocam = cubemap.read_camera(f"{shared_data}/calib/lafida_cam0.txt")
    assert ocam.model == "ocam" and ocam.width == 754


def test_a_rig_reads_with_its_poses(shared_data):
    rig = cubemap.read_rig(f"{shared_data}/calib/basalt/tumvi_512_ds_calib.json")
    assert rig["body"] == "imu" and [c["name"] for c in rig["cameras"]] == ["cam0", "cam1"]
    assert rig["cameras"][1]["camera"].model == "ds"
    t0, t1 = (np.linalg.inv(c["cam_from_body"]) for c in rig["cameras"])
    # TUM-VI's published stereo baseline (camera_rig_test.cc: 0.101000 m).
    assert abs(np.linalg.norm(t0[:3, 3] - t1[:3, 3]) - 0.101000) < 1e-6
    np.testing.assert_allclose(t0[3], [0, 0, 0, 1])
    with pytest.raises(cubemap.FileFormatError, match="cam1.T_cn_cnm1: missing"):
        cubemap.read_rig(f"{shared_data}/calib/tumvi_512_kalibr_equidistant.yaml")


def test_remap_samples_the_fisheye_where_the_camera_projects():
    camera = cubemap.lafida_cam0()
    remapper = cubemap.CubemapRemapper(camera, face_size=64)
    assert remapper.faces == ["front", "right", "left", "top", "bottom"]
    # An image whose value is a third of the column: a face pixel tells where it sampled.
    image = np.tile((np.arange(camera.width) // 3).astype(np.uint8), (camera.height, 1))
    faces = remapper.remap(image)
    assert set(faces) == set(remapper.faces) and faces["front"].shape == (64, 64)
    # Face pixel (x, y) of the front face looks along ((x - 32) / 32, (y - 32) / 32, 1): focal
    # length and principal point W / 2.
    for x, y in [(10, 20), (31, 31), (50, 5)]:
        ray = np.array([[(x - 32) / 32, (y - 32) / 32, 1.0]])
        (u, _), = camera.project(ray)[0]
        assert abs(int(faces["front"][y, x]) - u / 3) <= 1.0
    cross = remapper.remap_cross(np.dstack([image] * 3))
    assert cross.shape == (192, 256, 3)
    assert remapper.mask("front").max() == 255 and remapper.cross_mask().shape == (192, 256)
    with pytest.raises(ValueError):
        remapper.remap(np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError):
        remapper.mask("back")


def two_view_scene(rng, n=200, outliers=0.3):
    """Bearings of random points seen from two poses of a wide camera (x2 = R x1 + t)."""
    angle = math.radians(8)
    rotation = np.array([[math.cos(angle), 0, math.sin(angle)], [0, 1, 0],
                         [-math.sin(angle), 0, math.cos(angle)]])
    translation = np.array([0.4, 0.05, 0.1])
    directions = random_rays(rng, n, 150.0)
    points = directions / np.linalg.norm(directions, axis=1, keepdims=True) * rng.uniform(2, 8, n)[:, None]
    bearings1 = points
    bearings2 = points @ rotation.T + translation
    bad = rng.uniform(0, 1, n) < outliers
    bearings2[bad] = random_rays(rng, int(bad.sum()), 150.0)
    return rotation, translation, bearings1, bearings2, bad


METRICS = ["sin-theta", "constant-angle", "reprojection-angle", "algebraic", "pixel-distance"]


def test_inlier_metrics_and_essential_ransac_match_the_library(reference):
    rng = np.random.default_rng(3)
    rotation, translation, bearings1, bearings2, bad = two_view_scene(rng)
    answer = reference({"cameras": [], "rays": [], "pixels": [],
                        "bearings1": bearings1.tolist(), "bearings2": bearings2.tolist(),
                        "rotation": rotation.tolist(), "translation": translation.tolist(),
                        "face_size": 400, "metrics": METRICS, "seed": 7})
    for metric in METRICS:
        cpp = answer["metrics"][metric]
        errors, inliers = cubemap.inlier_errors(rotation, translation, bearings1, bearings2,
                                                metric=metric, face_size=400)
        expected = np.array([e[:2] for e in cpp["errors"]])
        finite = np.isfinite(expected)
        np.testing.assert_allclose(errors[finite], expected[finite], rtol=1e-9, atol=1e-12, err_msg=metric)
        np.testing.assert_array_equal(inliers, [e[2] for e in cpp["errors"]], err_msg=metric)
        result = cubemap.estimate_essential(bearings1, bearings2, metric=metric, face_size=400, seed=7)
        assert result["success"] == cpp["success"]
        np.testing.assert_array_equal(result["inliers"], cpp["inliers"], err_msg=metric)
        assert result["iterations"] == cpp["iterations"]
        np.testing.assert_allclose(result["rotation"], cpp["rotation"], atol=1e-9)
        np.testing.assert_allclose(result["translation"], cpp["translation"], atol=1e-9)
    # The paper's metric finds the true inliers and the pose.
    errors, inliers = cubemap.inlier_errors(rotation, translation, bearings1, bearings2, face_size=400)
    assert inliers[~bad].all() and not inliers[bad].any()
    result = cubemap.estimate_essential(bearings1, bearings2, face_size=400, seed=7)
    assert result["success"] and result["num_inliers"] >= (~bad).sum() - 2
    E = result["essential"]
    assert np.linalg.matrix_rank(E, tol=1e-6) == 2
    t = translation / np.linalg.norm(translation)
    skew = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    truth = skew @ rotation
    assert min(np.linalg.norm(E - truth), np.linalg.norm(E + truth)) < 0.02


def test_bad_input_raises_clear_errors(tmp_path):
    camera = cubemap.lafida_cam0()
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        camera.project(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="unknown inlier metric"):
        cubemap.inlier_errors(np.eye(3), [1, 0, 0], np.ones((3, 3)), np.ones((3, 3)), metric="nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text("cam0:\n  camera_model: ds\n  intrinsics: [1, 2]\n  resolution: [10, 10]\n")
    with pytest.raises(cubemap.FileFormatError, match="bad.yaml"):
        cubemap.read_camera(str(bad))
    with pytest.raises(cubemap.FileFormatError, match="cannot open"):
        cubemap.read_camera(str(tmp_path / "none.txt"))
