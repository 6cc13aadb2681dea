// Any calibration file read_camera_models takes (Kalibr YAML, basalt JSON, OCamCalib, the
// CubemapSLAM YAML), told by its content; then every camera read projects and unprojects.
// The same text as a rig (read_camera_rig: the cameras' poses too).
#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/camera_rig_file.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject([&] {
    for (const cubemap::CameraModel& camera :
         cubemap::parse_camera_models(cubemap_fuzz::as_text(data, size), "fuzz")) {
      std::visit(
          [](const auto& model) {
            const Eigen::Vector2i size = cubemap::image_size(model);
            Eigen::Vector3d ray;
            Eigen::Vector2d pixel;
            if constexpr (std::is_same_v<std::decay_t<decltype(model)>, cubemap::OcamModel>) {
              ray = model.unproject(Eigen::Vector2d(size.x() / 2.0, size.y() / 3.0));
              (void)model.project(ray, &pixel);
            } else if (model.unproject(Eigen::Vector2d(size.x() / 2.0, size.y() / 3.0), &ray)) {
              (void)model.project(ray, &pixel);
            }
            (void)cubemap::field_of_view_half_angle(model);
          },
          camera);
    }
  });
  cubemap_fuzz::expect_parse_or_reject([&] {
    const cubemap::CameraRig rig =
        cubemap::parse_camera_rig(cubemap_fuzz::as_text(data, size), "fuzz");
    for (size_t i = 0; i < rig.size(); ++i) (void)rig.baseline(0, i);
  });
  return 0;
}
