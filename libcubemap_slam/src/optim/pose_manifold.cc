#include "cubemap_slam/optim/pose_manifold.h"

#include <Eigen/QR>

#include "cubemap/epipolar.h"

namespace cubemap_slam {
namespace {

Eigen::Quaterniond exp_so3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12)
    return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

Eigen::Vector3d log_so3(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.normalized());
  return aa.angle() * aa.axis();
}

}  // namespace

void pose_to_parameters(const cubemap::Rigid3d& pose, double* x) {
  const Eigen::Quaterniond q = pose.rotation.normalized();
  x[0] = q.x(), x[1] = q.y(), x[2] = q.z(), x[3] = q.w();
  x[4] = pose.translation.x(), x[5] = pose.translation.y(), x[6] = pose.translation.z();
}

cubemap::Rigid3d pose_from_parameters(const double* x) {
  return cubemap::Rigid3d(Eigen::Quaterniond(x[3], x[0], x[1], x[2]),
                          Eigen::Vector3d(x[4], x[5], x[6]));
}

bool PoseManifold::Plus(const double* x, const double* delta, double* out) const {
  const cubemap::Rigid3d pose = pose_from_parameters(x);
  const Eigen::Vector3d phi(delta[0], delta[1], delta[2]);
  const Eigen::Vector3d rho(delta[3], delta[4], delta[5]);
  const Eigen::Quaterniond dq = exp_so3(phi);
  pose_to_parameters(cubemap::Rigid3d(dq * pose.rotation, dq * pose.translation + rho), out);
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  // Row-major 7 x 6 at delta = 0.
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> j(jacobian);
  j.setZero();
  if (layout_ == PoseJacobian::kTangent) {
    j.topRows<6>().setIdentity();
    return true;
  }
  const Eigen::Vector3d v(x[0], x[1], x[2]);
  const double w = x[3];
  // (phi / 2, 1) * q: vector part q_v + (w phi + phi x q_v) / 2, scalar w - phi . q_v / 2.
  j.block<3, 3>(0, 0) = 0.5 * (w * Eigen::Matrix3d::Identity() - cubemap::skew(v));
  j.block<1, 3>(3, 0) = -0.5 * v.transpose();
  j.block<3, 3>(4, 0) = -cubemap::skew(Eigen::Vector3d(x[4], x[5], x[6]));
  j.block<3, 3>(4, 3) = Eigen::Matrix3d::Identity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* out) const {
  const cubemap::Rigid3d a = pose_from_parameters(y), b = pose_from_parameters(x);
  const Eigen::Quaterniond dq = a.rotation * b.rotation.conjugate();
  const Eigen::Vector3d phi = log_so3(dq);
  const Eigen::Vector3d rho = a.translation - exp_so3(phi) * b.translation;
  for (int i = 0; i < 3; ++i) out[i] = phi(i), out[3 + i] = rho(i);
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  // The left inverse of PlusJacobian at x (d Minus(y, x) / dy at y = x).
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
  PlusJacobian(x, plus.data());
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> j(jacobian);
  j = (plus.transpose() * plus).inverse() * plus.transpose();  // [I6 0] for kTangent
  return true;
}

Eigen::Matrix<double, 3, 4> rotated_point_quaternion_jacobian(const Eigen::Quaterniond& q,
                                                              const Eigen::Vector3d& p) {
  // R p = p + 2 w (v x p) + 2 v (v . p) - 2 p (v . v)
  const Eigen::Vector3d v = q.vec();
  const double w = q.w();
  Eigen::Matrix<double, 3, 4> j;
  j.leftCols<3>() = 2.0 * (-w * cubemap::skew(p) + v.dot(p) * Eigen::Matrix3d::Identity() +
                           v * p.transpose() - 2.0 * p * v.transpose());
  j.col(3) = 2.0 * v.cross(p);
  return j;
}

}  // namespace cubemap_slam
