#pragma once

#include <ceres/cost_function.h>

#include <memory>

#include "cubemap/rigid3.h"
#include "cubemap_slam/optim/face_cost_functions.h"
#include "cubemap_slam/optim/pose_manifold.h"
#include "cubemap_slam/optim/residual_metric.h"

namespace cubemap_slam {

/// A per-face cost of a camera rigidly attached to the one whose pose the block holds (a
/// rig's other camera at camera_from_pose: x_camera = camera_from_pose * x_pose_camera), on
/// the same (pose, point) blocks, or the pose alone for a pose-only inner cost: the inner cost
/// (make_face_cost's, for the attached camera's measurement) is evaluated at camera_from_pose *
/// pose and its pose Jacobian carried back to the block's pose in the inner cost's layout.
/// kTangent: J_xi Ad, with Ad = [R 0; [t]x R  R] of camera_from_pose = (R, t) for PoseManifold's
/// left perturbation; kAmbient: the quaternion's derivative through q_camera = q_attach q and the
/// translation's through t_camera = R t + t_attach. So a rig's cameras share one pose per frame in
/// a BA and the rig's baseline holds the scale.
class AttachedCameraCost final : public ceres::CostFunction {
 public:
  AttachedCameraCost(ceres::CostFunction* inner, const cubemap::Rigid3d& camera_from_pose,
                     PoseJacobian layout);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  cubemap::Rigid3d attach_;
  PoseJacobian layout_;
};

/// make_face_cost's cost for a measurement of the camera at camera_from_pose.
ceres::CostFunction* make_attached_face_cost(ResidualMetric metric,
                                             const FaceObservation& observation,
                                             const cubemap::Rigid3d& camera_from_pose);

/// make_face_pose_cost's cost (a fixed point) for a measurement of the camera at
/// camera_from_pose.
ceres::CostFunction* make_attached_face_pose_cost(ResidualMetric metric,
                                                  const FaceObservation& observation,
                                                  const Eigen::Vector3d& point_world,
                                                  const cubemap::Rigid3d& camera_from_pose);

}  // namespace cubemap_slam
