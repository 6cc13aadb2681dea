#pragma once

#include <opencv2/core.hpp>

#include "cubemap/camera_models/camera_model.h"

namespace cubemap_cli {

/// A colour fisheye frame of a procedural box-shaped room (checkered walls, floor and
/// ceiling, a few discs), seen from its middle through `camera`; 2x2 supersampled. Pixels
/// outside the field of view are black. Gives the CLI a built-in input.
cv::Mat render_demo_fisheye(const cubemap::CameraModel& camera);

}  // namespace cubemap_cli
