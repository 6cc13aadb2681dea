#include "cubemap_slam/optim/face_cost_functions.h"

#include <stdexcept>

#include <string>
#include "cubemap/epipolar.h"

#include "cubemap_slam/optim/pose_manifold.h"

namespace cubemap_slam {
namespace {

// A bearing functor with its point held fixed: pose block only.
template <typename Functor>
struct FixedPointFunctor {
  FixedPointFunctor(const Functor& f, const Eigen::Vector3d& p) : functor(f), point(p) {}
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const T p[3] = {T(point.x()), T(point.y()), T(point.z())};
    return functor(pose, p, residual);
  }
  Functor functor;
  Eigen::Vector3d point;
};

template <ResidualMetric kMetric, int kDim>
ceres::CostFunction* bearing_cost(const FaceObservation& o) {
  return new ceres::AutoDiffCostFunction<BearingResidualFunctor<kMetric>, kDim, 7, 3>(
      new BearingResidualFunctor<kMetric>(o));
}

template <ResidualMetric kMetric, int kDim>
ceres::CostFunction* bearing_pose_cost(const FaceObservation& o, const Eigen::Vector3d& point) {
  using Fixed = FixedPointFunctor<BearingResidualFunctor<kMetric>>;
  return new ceres::AutoDiffCostFunction<Fixed, kDim, 7>(
      new Fixed(BearingResidualFunctor<kMetric>(o), point));
}

}  // namespace

bool FaceReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const double* pose = parameters[0];
  const double* point = parameters[1];
  const Eigen::Quaterniond q(pose[3], pose[0], pose[1], pose[2]);
  const Eigen::Vector3d p(point[0], point[1], point[2]);
  const Eigen::Matrix3d& r_face = observation_.face.face_from_cam;
  const Eigen::Vector3d p2 = q * p + Eigen::Vector3d(pose[4], pose[5], pose[6]);
  const Eigen::Vector3d p1 = r_face * p2;
  if (!(p1.z() > 1e-9)) return false;
  const double f = observation_.face.focal, inv_sigma = 1.0 / observation_.sigma_px;
  const double inv_z = 1.0 / p1.z();
  residuals[0] =
      (f * p1.x() * inv_z + observation_.face.principal_point.x() - observation_.pixel.x()) *
      inv_sigma;
  residuals[1] =
      (f * p1.y() * inv_z + observation_.face.principal_point.y() - observation_.pixel.y()) *
      inv_sigma;
  if (!jacobians) return true;
  // du/dP1, whitened.
  Eigen::Matrix<double, 2, 3> du_dp1;
  du_dp1 << f * inv_z, 0.0, -f * p1.x() * inv_z * inv_z, 0.0, f * inv_z,
      -f * p1.y() * inv_z * inv_z;
  const Eigen::Matrix<double, 2, 3> du_dp2 = inv_sigma * du_dp1 * r_face;
  if (jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> j(jacobians[0]);
    if (layout_ == PoseJacobian::kTangent) {
      j.leftCols<3>() = du_dp2 * -cubemap::skew(p2);
      j.block<2, 3>(0, 3) = du_dp2;
      j.col(6).setZero();
    } else {
      j.leftCols<4>() = du_dp2 * rotated_point_quaternion_jacobian(q, p);
      j.rightCols<3>() = du_dp2;
    }
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[1]);
    j = du_dp2 * q.toRotationMatrix();
  }
  return true;
}

bool FaceReprojectionCost::tangent_jacobians(const double* pose, const double* point,
                                             Eigen::Matrix<double, 2, 6>* j_xi,
                                             Eigen::Matrix<double, 2, 3>* j_p) const {
  const Eigen::Quaterniond q(pose[3], pose[0], pose[1], pose[2]);
  const Eigen::Vector3d p2 = q * Eigen::Vector3d(point[0], point[1], point[2]) +
                             Eigen::Vector3d(pose[4], pose[5], pose[6]);
  const Eigen::Vector3d p1 = observation_.face.face_from_cam * p2;
  if (!(p1.z() > 1e-9)) return false;
  const double f = observation_.face.focal, inv_z = 1.0 / p1.z();
  Eigen::Matrix<double, 2, 3> du_dp1;
  du_dp1 << f * inv_z, 0.0, -f * p1.x() * inv_z * inv_z, 0.0, f * inv_z,
      -f * p1.y() * inv_z * inv_z;
  const Eigen::Matrix<double, 2, 3> a =
      du_dp1 * observation_.face.face_from_cam / observation_.sigma_px;
  j_xi->leftCols<3>() = a * (-cubemap::skew(p2));
  j_xi->rightCols<3>() = a;
  *j_p = a * q.toRotationMatrix();
  return true;
}

bool FaceReprojectionPoseCost::Evaluate(double const* const* parameters, double* residuals,
                                        double** jacobians) const {
  const double* full_parameters[2] = {parameters[0], point_.data()};
  double* full_jacobians[2] = {jacobians ? jacobians[0] : nullptr, nullptr};
  return full_.Evaluate(full_parameters, residuals, jacobians ? full_jacobians : nullptr);
}

ceres::CostFunction* make_face_cost(ResidualMetric metric, const FaceObservation& o) {
  switch (metric) {
    case ResidualMetric::kReprojection:
      return new FaceReprojectionCost(o, PoseJacobian::kTangent);
    case ResidualMetric::kAngle:
      return bearing_cost<ResidualMetric::kAngle, 1>(o);
    case ResidualMetric::kOneMinusCos:
      return bearing_cost<ResidualMetric::kOneMinusCos, 1>(o);
    case ResidualMetric::kTangent:
      return bearing_cost<ResidualMetric::kTangent, 2>(o);
    case ResidualMetric::kVectorDifference:
      return bearing_cost<ResidualMetric::kVectorDifference, 3>(o);
  }
  throw std::invalid_argument("unknown residual metric");
}

ceres::CostFunction* make_face_pose_cost(ResidualMetric metric, const FaceObservation& o,
                                         const Eigen::Vector3d& point) {
  switch (metric) {
    case ResidualMetric::kReprojection:
      return new FaceReprojectionPoseCost(o, point, PoseJacobian::kTangent);
    case ResidualMetric::kAngle:
      return bearing_pose_cost<ResidualMetric::kAngle, 1>(o, point);
    case ResidualMetric::kOneMinusCos:
      return bearing_pose_cost<ResidualMetric::kOneMinusCos, 1>(o, point);
    case ResidualMetric::kTangent:
      return bearing_pose_cost<ResidualMetric::kTangent, 2>(o, point);
    case ResidualMetric::kVectorDifference:
      return bearing_pose_cost<ResidualMetric::kVectorDifference, 3>(o, point);
  }
  throw std::invalid_argument("unknown residual metric");
}

ceres::Manifold* make_pose_manifold(ResidualMetric metric) {
  return new PoseManifold(metric == ResidualMetric::kReprojection ? PoseJacobian::kTangent
                                                                  : PoseJacobian::kAmbient);
}

}  // namespace cubemap_slam
