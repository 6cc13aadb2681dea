#pragma once

#include <string>

#include "cubemap/camera_models/camera_rig.h"

namespace cubemap_cli {

/// The rig `synth --rig` renders: a built-in one (synth::builtin_rig: stereo, lafida3,
/// dual360) or a calibration file read_camera_rig reads.
/// Throws std::runtime_error for an unknown name that is no file.
cubemap::CameraRig synth_rig(const std::string& name);

}  // namespace cubemap_cli
