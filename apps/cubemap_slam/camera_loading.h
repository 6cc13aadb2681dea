#pragma once

#include <cstddef>
#include <string>

#include "cubemap/camera_models/camera_model.h"

namespace cubemap_cli {

/// The camera with a full field of view of `fov_degrees`; the camera unchanged when it is
/// not positive. Throws std::invalid_argument for a field of view the camera cannot take.
cubemap::CameraModel with_fov_degrees(const cubemap::CameraModel& camera, double fov_degrees);

/// Camera `index` of a calibration file of any kind cubemap::read_camera_models reads (told by
/// content: OCamCalib, the CubemapSLAM YAML, Kalibr, basalt, ORB-SLAM3, OpenCV, stella_vslam),
/// with_fov_degrees applied. Throws cubemap::FileFormatError naming the file.
cubemap::CameraModel load_camera_file(const std::string& path, double fov_degrees = 0.0,
                                      size_t index = 0);

}  // namespace cubemap_cli
