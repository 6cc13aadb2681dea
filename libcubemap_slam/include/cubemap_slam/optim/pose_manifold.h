#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cubemap/rigid3.h"

namespace cubemap_slam {

/// A pose cam_from_world stored for Ceres as 7 numbers (qx, qy, qz, qw, tx, ty, tz), moved by a
/// left perturbation xi = (phi, rho) in R^6: R' = Exp(phi) R, t' = Exp(phi) t + rho. To first
/// order this is the SE(3) perturbation exp(xi^) T of the CubemapSLAM paper (its J_xi).
class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// PoseManifold's Plus and Minus for costs that give their pose Jacobian in its tangent space
/// already (PoseJacobian::kTangent: J_xi in the first six of seven columns): the Plus Jacobian
/// is [I6; 0], so Ceres' product with it keeps the cost's J_xi. Every cost on a block with this
/// manifold must lay its Jacobian out that way.
class TangentPoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// Packs a pose into the 7 numbers PoseManifold works on, and back.
void pose_to_parameters(const cubemap::Rigid3d& pose, double* parameters);
cubemap::Rigid3d pose_from_parameters(const double* parameters);

/// d(R(q) p) / d(qx, qy, qz, qw) for a unit quaternion q.
Eigen::Matrix<double, 3, 4> rotated_point_quaternion_jacobian(const Eigen::Quaterniond& q,
                                                              const Eigen::Vector3d& p);

}  // namespace cubemap_slam
