#include "cubemap/camera_models/camera_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cubemap {
namespace {

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

}  // namespace

std::string_view model_name(const CameraModel& camera) {
  return std::visit(
      Overloaded{[](const OcamModel&) { return std::string_view("ocam"); },
                 [](const KannalaBrandtModel&) { return std::string_view("kb4"); },
                 [](const DoubleSphereModel&) { return std::string_view("ds"); },
                 [](const ExtendedUnifiedModel&) { return std::string_view("eucm"); },
                 [](const UnifiedModel&) { return std::string_view("ucm"); },
                 [](const PinholeRadtanModel&) { return std::string_view("pinhole-radtan"); }},
      camera);
}

Eigen::Vector2i image_size(const CameraModel& camera) {
  return std::visit(
      Overloaded{[](const OcamModel& m) { return Eigen::Vector2i(m.width(), m.height()); },
                 [](const auto& m) { return Eigen::Vector2i(m.width, m.height); }},
      camera);
}

bool project(const CameraModel& camera, const Eigen::Vector3d& ray, Eigen::Vector2d* pixel) {
  return std::visit([&](const auto& m) { return m.project(ray, pixel); }, camera);
}

bool unproject(const CameraModel& camera, const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) {
  return std::visit(Overloaded{[&](const OcamModel& m) {
                                 *ray = m.unproject(pixel);
                                 return true;
                               },
                               [&](const auto& m) { return m.unproject(pixel, ray); }},
                    camera);
}

bool in_field_of_view(const CameraModel& camera, const Eigen::Vector3d& ray) {
  const double norm = ray.norm();
  if (!(norm > 0.0)) return false;
  return ray.z() >= std::cos(field_of_view_half_angle(camera)) * norm;
}

bool is_valid_pixel(const CameraModel& camera, const Eigen::Vector2d& pixel) {
  if (const auto* ocam = std::get_if<OcamModel>(&camera)) return ocam->is_valid_pixel(pixel);
  const Eigen::Vector2i size = image_size(camera);
  if (!within_image(pixel, size.x(), size.y())) return false;
  Eigen::Vector3d ray;
  return unproject(camera, pixel, &ray) && in_field_of_view(camera, ray);
}

CameraModel scaled(const CameraModel& camera, double scale, int new_width, int new_height) {
  if (const auto* ocam = std::get_if<OcamModel>(&camera)) {
    return ocam->scaled(scale, new_width, new_height);
  }
  CameraModel result = camera;
  std::visit(
      [&](auto& m) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(m)>, OcamModel>) {
          m.fx *= scale;
          m.fy *= scale;
          m.cx = (m.cx + 0.5) * scale - 0.5;
          m.cy = (m.cy + 0.5) * scale - 0.5;
          m.width = new_width;
          m.height = new_height;
        }
      },
      result);
  return result;
}

Eigen::Vector2d project_unchecked(const CameraModel& camera, const Eigen::Vector3d& ray) {
  return std::visit([&](const auto& m) -> Eigen::Vector2d { return m.project_unchecked(ray); },
                    camera);
}

CameraModel with_field_of_view(CameraModel camera, double half_angle) {
  if (const auto* ocam = std::get_if<OcamModel>(&camera)) {
    OcamParams params = ocam->params();
    params.max_angle = half_angle;
    return OcamModel(params);
  }
  std::visit(
      [&](auto& m) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(m)>, OcamModel>) {
          m.max_angle = half_angle;
          m.fov_from_image_extent = false;
        }
      },
      camera);
  return camera;
}

bool fov_from_image_extent(const CameraModel& camera) {
  return std::visit(
      [](const auto& m) {
        if constexpr (std::is_same_v<std::decay_t<decltype(m)>, OcamModel>)
          return m.fov_from_image_extent();
        else
          return m.fov_from_image_extent;
      },
      camera);
}

CameraModel with_fov_degrees(const CameraModel& camera, double fov_degrees) {
  if (!(fov_degrees > 0.0 && fov_degrees <= 360.0))
    throw std::invalid_argument("field of view must lie in (0, 360] degrees");
  return with_field_of_view(camera, fov_degrees * M_PI / 360.0);
}

double field_of_view_half_angle(const CameraModel& camera) {
  return std::visit(
      Overloaded{
          [](const OcamModel& m) { return m.max_angle(); },
          [](const KannalaBrandtModel& m) { return m.max_angle; },
          [](const DoubleSphereModel& m) {
            return std::min(m.max_angle, std::acos(m.min_cos_angle()));
          },
          [](const ExtendedUnifiedModel& m) {
            // The bound is on z / d, d = sqrt(beta r^2 + z^2): as an angle off the axis.
            const double w2 = m.min_z_over_d() * m.min_z_over_d();
            const double c = -std::sqrt(m.beta * w2 / (1.0 - w2 + m.beta * w2));
            return std::min(m.max_angle, std::acos(c));
          },
          [](const UnifiedModel& m) { return std::min(m.max_angle, std::acos(m.min_cos_angle())); },
          [](const PinholeRadtanModel& m) { return m.max_angle; }},
      camera);
}

double fov_degrees(const CameraModel& camera) {
  return 2.0 * field_of_view_half_angle(camera) * 180.0 / M_PI;
}

}  // namespace cubemap
