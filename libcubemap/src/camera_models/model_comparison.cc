#include "cubemap/camera_models/model_comparison.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace cubemap {

CameraComparison compare_cameras(const CameraModel& a, const CameraModel& b, double step_px) {
  const Eigen::Vector2i size = image_size(a);
  if (size != image_size(b)) throw std::invalid_argument("the cameras' images differ in size");
  if (!(step_px > 0.0)) throw std::invalid_argument("the pixel step must be positive");
  struct Pair {
    Eigen::Vector2d pixel;
    Eigen::Vector3d ray_a, ray_b;
  };
  std::vector<Pair> pairs;
  for (double v = 0.0; v <= size.y() - 1; v += step_px) {
    for (double u = 0.0; u <= size.x() - 1; u += step_px) {
      Pair p{Eigen::Vector2d(u, v), {}, {}};
      if (is_valid_pixel(a, p.pixel) && is_valid_pixel(b, p.pixel) &&
          unproject(a, p.pixel, &p.ray_a) && unproject(b, p.pixel, &p.ray_b))
        pairs.push_back(p);
    }
  }
  if (pairs.size() < 10) throw std::invalid_argument("fewer than 10 pixels are valid in both");
  // The roll: the mean of b's azimuth minus a's, weighted by how far off the axis each ray is
  // (the azimuth of a ray on the axis says nothing).
  Eigen::Vector2d roll_sum = Eigen::Vector2d::Zero();
  for (const Pair& p : pairs) {
    const double weight =
        std::hypot(p.ray_a.x(), p.ray_a.y()) * std::hypot(p.ray_b.x(), p.ray_b.y());
    const double d = std::atan2(p.ray_b.y(), p.ray_b.x()) - std::atan2(p.ray_a.y(), p.ray_a.x());
    roll_sum += weight * Eigen::Vector2d(std::cos(d), std::sin(d));
  }
  const double roll = std::atan2(roll_sum.y(), roll_sum.x());
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CameraComparison c;
  c.roll_deg = roll * 180.0 / M_PI;
  double squares = 0.0;
  for (const Pair& p : pairs) {
    const double e = (project_unchecked(b, turn * p.ray_a) - p.pixel).norm();
    squares += e * e;
    c.max_px = std::max(c.max_px, e);
    c.up_to_deg =
        std::max(c.up_to_deg, std::acos(std::clamp(p.ray_a.z(), -1.0, 1.0)) * 180.0 / M_PI);
  }
  c.pixels = pairs.size();
  c.rms_px = std::sqrt(squares / pairs.size());
  return c;
}

}  // namespace cubemap
