#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "cubemap/camera_models/image_bounds.h"

namespace cubemap {

/// Extended unified camera model (Khomutenko, Garcia and Martinet 2016; basalt's `eucm`): the
/// unified model on an ellipsoid,
///   d = sqrt(beta (x^2 + y^2) + z^2),  u = fx x / (alpha d + (1 - alpha) z) + cx.
/// Closed form both ways. A ray projects when z > -w d, w = alpha / (1 - alpha) for
/// alpha <= 0.5, else (1 - alpha) / alpha; a pixel unprojects when alpha <= 0.5 or
/// r^2 <= 1 / (beta (2 alpha - 1)).
struct ExtendedUnifiedModel {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double alpha = 0.5, beta = 1.0;
  int width = 0, height = 0;
  double max_angle = 3.141592653589793;  ///< an extra cone (radians) on top of the model's own
  /// The cone above is where the image corners reach, not the lens' own field of view (the
  /// file gave none): detect_lens_field_of_view can read that off the frames.
  bool fov_from_image_extent = false;

  /// The model's own bound: rays whose z / d is above this project.
  double min_z_over_d() const {
    return -(alpha <= 0.5 ? alpha / (1.0 - alpha) : (1.0 - alpha) / alpha);
  }

  template <typename T>
  Eigen::Matrix<T, 2, 1> project_unchecked(const Eigen::Matrix<T, 3, 1>& p) const {
    using std::sqrt;
    const T d = sqrt(T(beta) * (p.x() * p.x() + p.y() * p.y()) + p.z() * p.z());
    const T denominator = T(alpha) * d + T(1.0 - alpha) * p.z();
    return Eigen::Matrix<T, 2, 1>(T(fx) * p.x() / denominator + T(cx),
                                  T(fy) * p.y() / denominator + T(cy));
  }

  template <typename T>
  bool project(const Eigen::Matrix<T, 3, 1>& p, Eigen::Matrix<T, 2, 1>* pixel) const {
    using std::cos;
    using std::sqrt;
    const T norm = p.norm();
    if (!(norm > T(0.0))) return false;
    const T d = sqrt(T(beta) * (p.x() * p.x() + p.y() * p.y()) + p.z() * p.z());
    if (!(p.z() > T(min_z_over_d()) * d) || !(p.z() >= T(cos(max_angle)) * norm)) return false;
    *pixel = project_unchecked(p);
    return in_image(*pixel);
  }

  template <typename T>
  bool unproject(const Eigen::Matrix<T, 2, 1>& pixel, Eigen::Matrix<T, 3, 1>* ray) const {
    using std::sqrt;
    const T mx = (pixel.x() - T(cx)) / T(fx);
    const T my = (pixel.y() - T(cy)) / T(fy);
    const T r2 = mx * mx + my * my;
    if (alpha > 0.5 && !(r2 <= T(1.0 / (beta * (2.0 * alpha - 1.0))))) return false;
    const T mz = (T(1.0) - T(beta * alpha * alpha) * r2) /
                 (T(alpha) * sqrt(T(1.0) - T((2.0 * alpha - 1.0) * beta) * r2) + T(1.0 - alpha));
    Eigen::Matrix<T, 3, 1> v(mx, my, mz);
    *ray = v / v.norm();
    return true;
  }

  template <typename T>
  bool in_image(const Eigen::Matrix<T, 2, 1>& p) const {
    return within_image(p, width, height);
  }
};

}  // namespace cubemap
