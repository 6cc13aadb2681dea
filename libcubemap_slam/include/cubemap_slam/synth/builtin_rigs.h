#pragma once

#include <optional>
#include <string_view>

#include "cubemap/camera_models/camera_rig.h"

namespace cubemap_slam::synth {

/// The rigs the synthetic sequences are rendered with, by name: "stereo" (a TUM-VI-like pair
/// of 512x512 195-degree Kannala-Brandt cameras 10 cm apart, looking forward), "lafida3" (three
/// 754x480 190-degree OCamCalib cameras looking forward, left and right, as the Lafida rig),
/// "dual360" (two 200-degree fisheyes back to back, 3 cm apart: a consumer 360-degree camera).
/// The body frame is cam0's. Empty for another name.
std::optional<cubemap::CameraRig> builtin_rig(std::string_view name);

}  // namespace cubemap_slam::synth
