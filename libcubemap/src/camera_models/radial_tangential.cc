#include "cubemap/camera_models/radial_tangential.h"

#include <cmath>

namespace cubemap {

Eigen::Matrix2d RadialTangential::jacobian(const Eigen::Vector2d& m) const {
  const double x = m.x(), y = m.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double g = 2.0 * k1 + r2 * (4.0 * k2 + r2 * 6.0 * k3);  // d radial / d(x, y) = g (x, y)
  Eigen::Matrix2d j;
  j(0, 0) = radial + g * x * x + 2.0 * p1 * y + 6.0 * p2 * x;
  j(0, 1) = g * x * y + 2.0 * p1 * x + 2.0 * p2 * y;
  j(1, 0) = j(0, 1);
  j(1, 1) = radial + g * y * y + 6.0 * p1 * y + 2.0 * p2 * x;
  return j;
}

bool RadialTangential::undistort_scalar(const Eigen::Vector2d& distorted,
                                        Eigen::Vector2d* m) const {
  Eigen::Vector2d x = distorted;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const Eigen::Vector2d f = distort(x) - distorted;
    if (f.norm() < kUndistortTolerance) {
      *m = x;
      return true;
    }
    const Eigen::Matrix2d j = jacobian(x);
    if (!(std::abs(j.determinant()) > 1e-12)) return false;  // where the distortion folds
    x -= j.inverse() * f;
    if (!x.allFinite()) return false;
  }
  return false;
}

}  // namespace cubemap
