#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cubemap/rigid3.h"

namespace cubemap_slam {

/// How an analytic cost lays out the Jacobian of its 7-number pose block. kAmbient: the
/// derivatives by (qx, qy, qz, qw, tx, ty, tz), which Ceres multiplies by the manifold's Plus
/// Jacobian. kTangent: J_xi itself, by the left perturbation xi, in the first six columns and
/// zeros in the seventh: no quaternion derivative and no 7 x 6 product per residual.
enum class PoseJacobian { kAmbient, kTangent };

/// A pose cam_from_world stored for Ceres as 7 numbers (qx, qy, qz, qw, tx, ty, tz), moved by a
/// left perturbation xi = (phi, rho) in R^6: R' = Exp(phi) R, t' = Exp(phi) t + rho. To first
/// order this is the SE(3) perturbation exp(xi^) T of the CubemapSLAM paper (its J_xi). For
/// costs laid out as `layout`: with kTangent the Plus Jacobian is [I6; 0], which keeps the
/// costs' J_xi (every cost on the block must then give its Jacobian that way).
class PoseManifold final : public ceres::Manifold {
 public:
  explicit PoseManifold(PoseJacobian layout = PoseJacobian::kAmbient) : layout_(layout) {}
  PoseJacobian layout() const { return layout_; }
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

 private:
  PoseJacobian layout_;
};

/// Packs a pose into the 7 numbers PoseManifold works on, and back.
void pose_to_parameters(const cubemap::Rigid3d& pose, double* parameters);
cubemap::Rigid3d pose_from_parameters(const double* parameters);

/// d(R(q) p) / d(qx, qy, qz, qw) for a unit quaternion q.
Eigen::Matrix<double, 3, 4> rotated_point_quaternion_jacobian(const Eigen::Quaterniond& q,
                                                              const Eigen::Vector3d& p);

}  // namespace cubemap_slam
