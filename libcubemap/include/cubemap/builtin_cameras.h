#pragma once

#include "cubemap/ocam_model.h"

namespace cubemap {

/// The Lafida dataset's camera 0 (754 x 480, 190-degree fisheye; the camera of the
/// CubemapSLAM paper's Table 1), from its published OCamCalib calibration.
OcamModel lafida_cam0_camera();

}  // namespace cubemap
