#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include "cubemap/camera_models/scalar_part.h"

namespace cubemap {

/// Radial-tangential (Brown-Conrady, OpenCV's k1 k2 p1 p2 k3, Kalibr's `radtan`) distortion of
/// a point m = (x, y) on the normalized plane, r^2 = x^2 + y^2:
///   x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
///   y' = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
/// Undistortion is Newton's method on the 2x2 system to kUndistortTolerance.
struct RadialTangential {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  static constexpr double kUndistortTolerance = 1e-12;  ///< on the normalized plane
  static constexpr int kMaxIterations = 50;

  bool is_zero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }

  template <typename T>
  Eigen::Matrix<T, 2, 1> distort(const Eigen::Matrix<T, 2, 1>& m) const {
    const T x = m.x(), y = m.y();
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + r2 * (T(k1) + r2 * (T(k2) + r2 * T(k3)));
    return Eigen::Matrix<T, 2, 1>(x * radial + T(2.0 * p1) * x * y + T(p2) * (r2 + T(2.0) * x * x),
                                  y * radial + T(p1) * (r2 + T(2.0) * y * y) + T(2.0 * p2) * x * y);
  }

  /// d distort / d m at m.
  Eigen::Matrix2d jacobian(const Eigen::Vector2d& m) const;

  /// m with distort(m) = distorted; false when Newton does not converge (far outside the
  /// region where the distortion is invertible).
  template <typename T>
  bool undistort(const Eigen::Matrix<T, 2, 1>& distorted, Eigen::Matrix<T, 2, 1>* m) const {
    const Eigen::Vector2d target(scalar_part(distorted.x()), scalar_part(distorted.y()));
    Eigen::Vector2d m0;
    if (!undistort_scalar(target, &m0)) return false;
    // A last Newton step in T: the value stays, the derivatives are J^-1 d(distorted).
    const Eigen::Matrix2d j_inverse = jacobian(m0).inverse();
    const Eigen::Matrix<T, 2, 1> m0_t = m0.cast<T>();
    *m = m0_t - j_inverse.cast<T>() * (distort(m0_t) - distorted);
    return true;
  }

  bool undistort_scalar(const Eigen::Vector2d& distorted, Eigen::Vector2d* m) const;
};

}  // namespace cubemap
