#include "camera_loading.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap/file_format_error.h"

namespace cubemap_cli {

cubemap::CameraModel load_camera_file(const std::string& path, double fov_degrees, size_t index) {
  const cubemap::CameraModel camera = cubemap::read_camera_model(path, index);
  if (!(fov_degrees > 0.0)) return camera;
  try {
    return cubemap::with_fov_degrees(camera, fov_degrees);
  } catch (const std::invalid_argument& e) {
    throw cubemap::FileFormatError(path, 0, e.what());
  }
}

}  // namespace cubemap_cli
