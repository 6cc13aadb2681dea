#pragma once

#include <string>
#include <vector>

#include "cubemap/camera_models/camera_model.h"

namespace cubemap {

/// The cameras of a calibration file, told by its content, not its name:
/// - Kalibr camchain YAML (`cam0:` ... with `camera_model` pinhole / omni / ds / eucm,
///   `intrinsics`, `distortion_model` none / radtan / equidistant, `distortion_coeffs`,
///   `resolution`);
/// - a EuRoC sensor.yaml (`camera_model` pinhole, `intrinsics`, `distortion_model`
///   radial-tangential or equidistant, `distortion_coefficients`, `resolution`, `T_BS`);
/// - basalt's calibration JSON (`value0.intrinsics[i].camera_type` kb4 / ds / eucm / ucm /
///   pinhole with its `intrinsics`, `value0.resolution[i]`);
/// - ORB-SLAM3 settings (`Camera.type` KannalaBrandt8 or PinHole, `Camera1.fx`... and a stereo
///   pair's `Camera2.fx`..., or `Camera.fx`..., `Camera.width`, `Camera.height`);
/// - an OpenCV fisheye calibration (`K` and `D`, or `camera_matrix` and
///   `distortion_coefficients`, as OpenCV matrices; `image_width`, `image_height`);
/// - stella_vslam's camera configuration (`Camera:` with `model` fisheye or perspective, fx fy
///   cx cy, the coefficients, `cols`, `rows`);
/// - an OCamCalib calib_results.txt, or the CubemapSLAM YAML camera (`%YAML:1.0`,
///   `Camera.a0`...).
/// Fisheye fields of view: a Kannala-Brandt camera's cone ends where its polynomial stops
/// growing or leaves the image's farthest corner; a double sphere, extended unified or
/// unified camera's at the farthest corner, or at the model's own bound where that is nearer;
/// a pinhole's at its farthest corner undistorted. Our own Kalibr files carry the field of
/// view as a comment, which is read back.
/// Throws FileFormatError "<file>:<line>: <problem>" naming the key for a missing or
/// malformed entry, an unknown model or a file of no known kind.
std::vector<CameraModel> read_camera_models(const std::string& path);

/// read_camera_models of a file's text; `name` is the file in error messages.
std::vector<CameraModel> parse_camera_models(const std::string& text, const std::string& name);

/// Camera `index` of the file (0 for cam0); FileFormatError when the file has fewer.
CameraModel read_camera_model(const std::string& path, size_t index = 0);

/// The camera as a file read_camera_models reads back to the same numbers: OCamCalib's
/// calib_results.txt for an OcamModel (write_ocam_calib_txt), a one-camera Kalibr camchain
/// (`cam0:`) for the others, with a comment line first (a pinhole's k3, which Kalibr's
/// radtan has not, is left out).
std::string camera_file_text(const CameraModel& camera);

}  // namespace cubemap
