#pragma once

#include <string>

#include "cubemap/camera_models/camera_rig.h"

namespace cubemap_cli {

/// The rig `synth --rig` renders: "stereo" (a TUM-VI-like pair of 512x512 195-degree
/// Kannala-Brandt cameras 10 cm apart, looking forward), "lafida3" (three 754x480 190-degree
/// OCamCalib cameras looking forward, left and right, as the Lafida rig), "dual360" (two
/// 200-degree fisheyes back to back, 3 cm apart: a consumer 360-degree camera), or a
/// calibration file read_camera_rig reads. The body frame is cam0's for the built-in rigs.
/// Throws std::runtime_error for an unknown name that is no file.
cubemap::CameraRig synth_rig(const std::string& name);

}  // namespace cubemap_cli
