#include "synth_rigs.h"

#include <filesystem>
#include <stdexcept>

#include "cubemap/camera_models/camera_rig_file.h"
#include "cubemap_slam/synth/builtin_rigs.h"

namespace cubemap_cli {

cubemap::CameraRig synth_rig(const std::string& name) {
  if (std::optional<cubemap::CameraRig> rig = cubemap_slam::synth::builtin_rig(name)) return *rig;
  std::error_code error;
  if (!std::filesystem::exists(name, error))
    throw std::runtime_error("--rig: '" + name +
                             "' is neither stereo, lafida3, dual360 nor a calibration file");
  return cubemap::read_camera_rig(name);
}

}  // namespace cubemap_cli
