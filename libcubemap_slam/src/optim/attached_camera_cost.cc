#include "cubemap_slam/optim/attached_camera_cost.h"

#include <Eigen/Core>
#include <stdexcept>
#include <vector>

#include "cubemap/epipolar.h"

namespace cubemap_slam {
namespace {

/// L(a) with a * b = L(a) b for quaternions as (x, y, z, w).
Eigen::Matrix4d left_product_matrix(const Eigen::Quaterniond& a) {
  Eigen::Matrix4d m;
  // (a * b).xyz = aw bxyz + bw axyz + axyz x bxyz; (a * b).w = aw bw - axyz . bxyz
  m << a.w(), -a.z(), a.y(), a.x(),  //
      a.z(), a.w(), -a.x(), a.y(),   //
      -a.y(), a.x(), a.w(), a.z(),   //
      -a.x(), -a.y(), -a.z(), a.w();
  return m;
}

/// The pose Jacobian's layout of make_face_cost's and make_face_pose_cost's costs.
PoseJacobian pose_layout(ResidualMetric metric) {
  return metric == ResidualMetric::kReprojection ? PoseJacobian::kTangent : PoseJacobian::kAmbient;
}

}  // namespace

AttachedCameraCost::AttachedCameraCost(ceres::CostFunction* inner,
                                       const cubemap::Rigid3d& camera_from_pose,
                                       PoseJacobian layout)
    : inner_(inner), attach_(camera_from_pose), layout_(layout) {
  if (!inner_ || (inner_->parameter_block_sizes() != std::vector<int32_t>{7, 3} &&
                  inner_->parameter_block_sizes() != std::vector<int32_t>{7}))
    throw std::invalid_argument(
        "AttachedCameraCost: the inner cost must take (pose 7, point 3) or (pose 7)");
  set_num_residuals(inner_->num_residuals());
  *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
}

bool AttachedCameraCost::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  // q_camera = q_attach q, t_camera = R_attach t + t_attach, on the block's numbers as they are
  // (the ambient derivatives below are of exactly this).
  const double* pose = parameters[0];
  const Eigen::Map<const Eigen::Vector4d> q(pose);
  const Eigen::Map<const Eigen::Vector3d> t(pose + 4);
  double attached[7];
  Eigen::Map<Eigen::Vector4d> attached_q(attached);
  Eigen::Map<Eigen::Vector3d> attached_t(attached + 4);
  attached_q = left_product_matrix(attach_.rotation) * q;
  attached_t = attach_.rotation * t + attach_.translation;
  const bool with_point = parameter_block_sizes().size() == 2;
  const double* inner_parameters[2] = {attached, with_point ? parameters[1] : nullptr};
  const int n = num_residuals();
  std::vector<double> inner_pose_jacobian;
  double* inner_jacobians[2] = {nullptr, nullptr};
  if (jacobians) {
    if (jacobians[0]) {
      inner_pose_jacobian.resize(static_cast<size_t>(n) * 7);
      inner_jacobians[0] = inner_pose_jacobian.data();
    }
    if (with_point) inner_jacobians[1] = jacobians[1];  // the attached camera's own
  }
  if (!inner_->Evaluate(inner_parameters, residuals, jacobians ? inner_jacobians : nullptr))
    return false;
  if (!jacobians || !jacobians[0]) return true;
  using RowMajor7 = Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>;
  const Eigen::Map<const RowMajor7> inner_j(inner_pose_jacobian.data(), n, 7);
  Eigen::Map<RowMajor7> j(jacobians[0], n, 7);
  const Eigen::Matrix3d r = attach_.rotation_matrix();
  if (layout_ == PoseJacobian::kTangent) {
    Eigen::Matrix<double, 6, 6> adjoint = Eigen::Matrix<double, 6, 6>::Zero();
    adjoint.topLeftCorner<3, 3>() = r;
    adjoint.bottomLeftCorner<3, 3>() = cubemap::skew(attach_.translation) * r;
    adjoint.bottomRightCorner<3, 3>() = r;
    j.leftCols<6>() = inner_j.leftCols<6>() * adjoint;
    j.col(6).setZero();
  } else {
    j.leftCols<4>() = inner_j.leftCols<4>() * left_product_matrix(attach_.rotation);
    j.rightCols<3>() = inner_j.rightCols<3>() * r;
  }
  return true;
}

ceres::CostFunction* make_attached_face_cost(ResidualMetric metric,
                                             const FaceObservation& observation,
                                             const cubemap::Rigid3d& camera_from_pose) {
  return new AttachedCameraCost(make_face_cost(metric, observation), camera_from_pose,
                                pose_layout(metric));
}

ceres::CostFunction* make_attached_face_pose_cost(ResidualMetric metric,
                                                  const FaceObservation& observation,
                                                  const Eigen::Vector3d& point_world,
                                                  const cubemap::Rigid3d& camera_from_pose) {
  return new AttachedCameraCost(make_face_pose_cost(metric, observation, point_world),
                                camera_from_pose, pose_layout(metric));
}

}  // namespace cubemap_slam
