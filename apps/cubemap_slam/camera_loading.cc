#include "camera_loading.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap/file_format_error.h"

namespace cubemap_cli {

cubemap::CameraModel with_fov_degrees(const cubemap::CameraModel& camera, double fov_degrees) {
  if (!(fov_degrees > 0.0)) return camera;
  if (fov_degrees > 360.0) {
    throw std::invalid_argument("a field of view of " + std::to_string(fov_degrees) +
                                " deg is beyond 360 deg");
  }
  return cubemap::with_field_of_view(camera, fov_degrees * M_PI / 360.0);
}

cubemap::CameraModel load_camera_file(const std::string& path, double fov_degrees, size_t index) {
  const cubemap::CameraModel camera = cubemap::read_camera_model(path, index);
  try {
    return with_fov_degrees(camera, fov_degrees);
  } catch (const std::invalid_argument& e) {
    throw cubemap::FileFormatError(path, 0, e.what());
  }
}

}  // namespace cubemap_cli
