#pragma once

#include <cstddef>
#include <string>

#include "cubemap/camera_models/camera_model.h"

namespace cubemap_cli {

/// Camera `index` of a calibration file of any kind cubemap::read_camera_models reads (told by
/// content: OCamCalib, the CubemapSLAM YAML, Kalibr, basalt, ORB-SLAM3, OpenCV, stella_vslam),
/// with a full field of view of `fov_degrees` when it is positive (cubemap::with_fov_degrees).
/// Throws cubemap::FileFormatError naming the file.
cubemap::CameraModel load_camera_file(const std::string& path, double fov_degrees = 0.0,
                                      size_t index = 0);

}  // namespace cubemap_cli
