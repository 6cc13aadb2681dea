#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "cubemap/camera_models/image_bounds.h"
#include "cubemap/camera_models/radial_tangential.h"

namespace cubemap {

/// Unified camera model (Geyer and Daniilidis; Mei and Rives 2007, with their radial-tangential
/// distortion; Kalibr's `omni`): a point goes onto the unit sphere, then through a pinhole xi
/// behind the sphere's centre,
///   m = (xs, ys) / (zs + xi),  pixel = (fx, fy) * distort(m) + (cx, cy).
/// xi = 0 is a pinhole, 0 < xi < 1 a hyperbolic mirror or a fisheye, xi = 1 a parabolic
/// mirror (the catadioptric case), xi > 1 a fisheye wider than 180 degrees. A ray projects
/// when zs > -min(xi, 1 / xi) (positive denominator; for xi > 1, before the image folds);
/// the lift back to the sphere is closed form, undistortion iterative.
struct UnifiedModel {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double xi = 1.0;
  RadialTangential distortion;
  int width = 0, height = 0;
  double max_angle = 3.141592653589793;  ///< an extra cone (radians) on top of the model's own
  /// The cone above is where the image corners reach, not the lens' own field of view (the
  /// file gave none): detect_lens_field_of_view can read that off the frames.
  bool fov_from_image_extent = false;

  /// The model's own bound on zs = z / |p|.
  double min_cos_angle() const { return xi > 0.0 ? -std::min(xi, 1.0 / xi) : 0.0; }

  template <typename T>
  Eigen::Matrix<T, 2, 1> project_unchecked(const Eigen::Matrix<T, 3, 1>& p) const {
    const Eigen::Matrix<T, 3, 1> s = p / p.norm();
    const T denominator = s.z() + T(xi);
    const Eigen::Matrix<T, 2, 1> m(s.x() / denominator, s.y() / denominator);
    const Eigen::Matrix<T, 2, 1> d = distortion.distort(m);
    return Eigen::Matrix<T, 2, 1>(T(fx) * d.x() + T(cx), T(fy) * d.y() + T(cy));
  }

  template <typename T>
  bool project(const Eigen::Matrix<T, 3, 1>& p, Eigen::Matrix<T, 2, 1>* pixel) const {
    using std::cos;
    const T norm = p.norm();
    if (!(norm > T(0.0))) return false;
    const double bound = std::max(min_cos_angle(), cos(max_angle));
    if (!(p.z() > T(bound) * norm)) return false;
    *pixel = project_unchecked(p);
    return in_image(*pixel);
  }

  template <typename T>
  bool unproject(const Eigen::Matrix<T, 2, 1>& pixel, Eigen::Matrix<T, 3, 1>* ray) const {
    using std::sqrt;
    const Eigen::Matrix<T, 2, 1> distorted((pixel.x() - T(cx)) / T(fx),
                                           (pixel.y() - T(cy)) / T(fy));
    Eigen::Matrix<T, 2, 1> m = distorted;
    if (!distortion.is_zero() && !distortion.undistort(distorted, &m)) return false;
    const T r2 = m.squaredNorm();
    const T discriminant = T(1.0) + T(1.0 - xi * xi) * r2;
    if (!(discriminant >= T(0.0))) return false;
    const T k = (T(xi) + sqrt(discriminant)) / (r2 + T(1.0));
    Eigen::Matrix<T, 3, 1> v(k * m.x(), k * m.y(), k - T(xi));
    *ray = v / v.norm();
    return true;
  }

  template <typename T>
  bool in_image(const Eigen::Matrix<T, 2, 1>& p) const {
    return within_image(p, width, height);
  }
};

}  // namespace cubemap
