#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "cubemap/camera_models/image_bounds.h"

namespace cubemap {

/// Double sphere model (Usenko, Demmel and Cremers 2018; basalt's `ds`): a point is projected
/// onto a unit sphere, then onto a second one shifted by xi along z, then through a pinhole
/// shifted by alpha / (1 - alpha):
///   d1 = |p|,  d2 = |(x, y, xi d1 + z)|,  u = fx x / (alpha d2 + (1 - alpha)(xi d1 + z)) + cx.
/// Projection and unprojection are closed form. A ray projects when
/// z > -w2 d1 with w1 = alpha / (1 - alpha) for alpha <= 0.5, else (1 - alpha) / alpha, and
/// w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1); a pixel unprojects when alpha <= 0.5 or
/// r^2 <= 1 / (2 alpha - 1) on the normalized plane.
struct DoubleSphereModel {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double xi = 0, alpha = 0.5;
  int width = 0, height = 0;
  double max_angle = 3.141592653589793;  ///< an extra cone (radians) on top of the model's own
  /// The cone above is where the image corners reach, not the lens' own field of view (the
  /// file gave none): detect_lens_field_of_view can read that off the frames.
  bool fov_from_image_extent = false;

  /// The model's own bound: rays with z / |p| above this project.
  double min_cos_angle() const {
    const double w1 = alpha <= 0.5 ? alpha / (1.0 - alpha) : (1.0 - alpha) / alpha;
    return -(w1 + xi) / std::sqrt(2.0 * w1 * xi + xi * xi + 1.0);
  }

  template <typename T>
  Eigen::Matrix<T, 2, 1> project_unchecked(const Eigen::Matrix<T, 3, 1>& p) const {
    using std::sqrt;
    const T d1 = p.norm();
    const T zs = T(xi) * d1 + p.z();
    const T d2 = sqrt(p.x() * p.x() + p.y() * p.y() + zs * zs);
    const T denominator = T(alpha) * d2 + T(1.0 - alpha) * zs;
    return Eigen::Matrix<T, 2, 1>(T(fx) * p.x() / denominator + T(cx),
                                  T(fy) * p.y() / denominator + T(cy));
  }

  template <typename T>
  bool project(const Eigen::Matrix<T, 3, 1>& p, Eigen::Matrix<T, 2, 1>* pixel) const {
    using std::cos;
    const T d1 = p.norm();
    if (!(d1 > T(0.0))) return false;
    const double bound = std::max(min_cos_angle(), cos(max_angle));
    if (!(p.z() > T(bound) * d1)) return false;
    *pixel = project_unchecked(p);
    return in_image(*pixel);
  }

  template <typename T>
  bool unproject(const Eigen::Matrix<T, 2, 1>& pixel, Eigen::Matrix<T, 3, 1>* ray) const {
    using std::sqrt;
    const T mx = (pixel.x() - T(cx)) / T(fx);
    const T my = (pixel.y() - T(cy)) / T(fy);
    const T r2 = mx * mx + my * my;
    if (alpha > 0.5 && !(r2 <= T(1.0 / (2.0 * alpha - 1.0)))) return false;
    const T mz = (T(1.0) - T(alpha * alpha) * r2) /
                 (T(alpha) * sqrt(T(1.0) - T(2.0 * alpha - 1.0) * r2) + T(1.0 - alpha));
    const T mz2 = mz * mz;
    const T k = (mz * T(xi) + sqrt(mz2 + T(1.0 - xi * xi) * r2)) / (mz2 + r2);
    Eigen::Matrix<T, 3, 1> v(k * mx, k * my, k * mz - T(xi));
    *ray = v / v.norm();
    return true;
  }

  template <typename T>
  bool in_image(const Eigen::Matrix<T, 2, 1>& p) const {
    return within_image(p, width, height);
  }
};

}  // namespace cubemap
