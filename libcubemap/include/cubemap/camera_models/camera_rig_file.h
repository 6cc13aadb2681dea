#pragma once

#include <string>
#include <vector>

#include "cubemap/camera_models/camera_rig.h"

namespace cubemap {

/// The cameras of a calibration file and their poses on the rig, told by the file's content:
/// - a Kalibr camchain: cam0's frame is the body and each later camN's `T_cn_cnm1` (4x4, camN
///   from cam(N-1)) chains it on; where every camera has `T_cam_imu` (Kalibr's camchain-imucam)
///   the IMU is the body instead;
/// - basalt's calibration JSON: `value0.T_imu_cam[i]` (px py pz qx qy qz qw), the IMU the body;
/// - ORB-SLAM3 settings: Camera1 is the body; a stereo pair's Camera2 sits where
///   `Stereo.T_c1_c2` (a 4x4 OpenCV matrix mapping camera 2 to camera 1) or the older `Tlr`
///   (3x4, right to left) puts it;
/// - a EuRoC sensor.yaml: one camera, the body the IMU, `T_BS` (rows, cols, data: body from
///   sensor) its pose;
/// - our rig YAML (camera_rig_text): `rig:` with `body` and `cameras`, each a calibration
///   `file` (any kind read_camera_models reads; relative paths from the rig file's folder),
///   the camera's `index` in it (default 0), its `name` and `T_cam_body` (4x4);
/// - any other calibration with one camera: a rig of it, the body its own frame.
/// The intrinsics are read_camera_models'. Rotations must be orthonormal to 1e-3 and right-
/// handed, the last row of a 4x4 [0 0 0 1]. Throws FileFormatError "<file>:<line>: <key>:
/// <problem>" for a missing or malformed pose, a camera file that cannot be read, or a file
/// with several cameras and no poses for them.
CameraRig read_camera_rig(const std::string& path);

/// read_camera_rig of a file's text; `name` is the file in error messages, and its folder is
/// where a rig YAML's relative camera files are looked for.
CameraRig parse_camera_rig(const std::string& text, const std::string& name);

/// The rig as our rig YAML, camera i's calibration in `camera_files[i]` (written as given:
/// relative paths are read from the rig file's folder). Throws std::invalid_argument when the
/// counts differ.
std::string camera_rig_text(const CameraRig& rig, const std::vector<std::string>& camera_files);

}  // namespace cubemap
