#pragma once

#include <Eigen/Core>
#include <cmath>

#include "cubemap/camera_models/image_bounds.h"
#include "cubemap/camera_models/scalar_part.h"

namespace cubemap {

/// Kannala-Brandt / equidistant fisheye model with four coefficients (Kalibr `pinhole-equi`,
/// OpenCV's fisheye module, ORB-SLAM3's `KannalaBrandt8`, basalt's `kb4`). A ray at angle
/// theta off the optical axis lands at radius
///   d(theta) = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
/// on the normalized plane: u = fx d x / r + cx, v = fy d y / r + cy, r = |(x, y)|.
/// Unprojection inverts d by Newton's method to kUnprojectTolerance radians.
/// Camera frame x right, y down, z forward; pixels (u, v) = (column, row).
struct KannalaBrandtModel {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, k3 = 0, k4 = 0;
  int width = 0, height = 0;
  /// Half angle of the field-of-view cone around +z (radians); rays beyond it do not project.
  double max_angle = 1.5707963267948966;
  /// The cone above is where the image corners reach, not the lens' own field of view (the
  /// file gave none): detect_lens_field_of_view can read that off the frames.
  bool fov_from_image_extent = false;

  static constexpr double kUnprojectTolerance = 1e-12;  ///< on theta, radians

  template <typename T>
  T distorted_radius(const T& theta) const {
    const T t2 = theta * theta;
    return theta * (T(1.0) + t2 * (T(k1) + t2 * (T(k2) + t2 * (T(k3) + t2 * T(k4)))));
  }
  template <typename T>
  T distorted_radius_derivative(const T& theta) const {
    const T t2 = theta * theta;
    return T(1.0) + t2 * (T(3 * k1) + t2 * (T(5 * k2) + t2 * (T(7 * k3) + t2 * T(9 * k4))));
  }

  /// Pixel of a ray (any length) without field-of-view or image checks.
  template <typename T>
  Eigen::Matrix<T, 2, 1> project_unchecked(const Eigen::Matrix<T, 3, 1>& ray) const {
    using std::atan2;
    using std::sqrt;
    const T r2 = ray.x() * ray.x() + ray.y() * ray.y();
    if (!(r2 > T(0.0))) return Eigen::Matrix<T, 2, 1>(T(cx), T(cy));
    const T r = sqrt(r2);
    const T d = distorted_radius(atan2(r, ray.z()));
    return Eigen::Matrix<T, 2, 1>(T(fx) * d * ray.x() / r + T(cx), T(fy) * d * ray.y() / r + T(cy));
  }

  /// False when the ray is outside the field of view or its pixel outside the image.
  template <typename T>
  bool project(const Eigen::Matrix<T, 3, 1>& ray, Eigen::Matrix<T, 2, 1>* pixel) const {
    using std::atan2;
    using std::sqrt;
    const T r = sqrt(ray.x() * ray.x() + ray.y() * ray.y());
    if (!(atan2(r, ray.z()) <= T(max_angle)) || !(ray.norm() > T(0.0))) return false;
    *pixel = project_unchecked(ray);
    return in_image(*pixel);
  }

  /// Unit bearing of a pixel; false when no angle up to the field of view gives its radius.
  template <typename T>
  bool unproject(const Eigen::Matrix<T, 2, 1>& pixel, Eigen::Matrix<T, 3, 1>* ray) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T mx = (pixel.x() - T(cx)) / T(fx);
    const T my = (pixel.y() - T(cy)) / T(fy);
    const T rho2 = mx * mx + my * my;
    if (!(rho2 > T(0.0))) {
      *ray = Eigen::Matrix<T, 3, 1>(T(0.0), T(0.0), T(1.0));
      return true;
    }
    const T rho = sqrt(rho2);
    double theta0 = 0.0;
    if (!solve_theta(scalar_part(rho), &theta0)) return false;
    // One Newton step in T: exact value, and the derivatives of the implicit theta(rho).
    const T theta = T(theta0) - (distorted_radius(T(theta0)) - rho) /
                                    distorted_radius_derivative(T(theta0));
    const T s = sin(theta) / rho;
    *ray = Eigen::Matrix<T, 3, 1>(s * mx, s * my, cos(theta));
    return true;
  }

  template <typename T>
  bool in_image(const Eigen::Matrix<T, 2, 1>& p) const {
    return within_image(p, width, height);
  }

  /// theta in [0, max_angle] with d(theta) = rho (Newton from theta = rho, bisection-safe).
  bool solve_theta(double rho, double* theta) const;
};

}  // namespace cubemap
