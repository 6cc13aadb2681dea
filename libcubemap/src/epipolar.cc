#include "cubemap/epipolar.h"

#include <Eigen/SVD>

namespace cubemap {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Matrix3d essential_from_pose(const Rigid3d& cam2_from_cam1) {
  return skew(cam2_from_cam1.translation) * cam2_from_cam1.rotation_matrix();
}

std::array<Rigid3d, 4> decompose_essential(const Eigen::Matrix3d& essential) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(essential, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  Eigen::Matrix3d v = svd.matrixV();
  if (u.determinant() < 0.0) u = -u;
  if (v.determinant() < 0.0) v = -v;
  Eigen::Matrix3d w;
  w << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d r1 = u * w * v.transpose();
  const Eigen::Matrix3d r2 = u * w.transpose() * v.transpose();
  const Eigen::Vector3d t = u.col(2).normalized();
  return {Rigid3d(r1, t), Rigid3d(r1, -t), Rigid3d(r2, t), Rigid3d(r2, -t)};
}

}  // namespace cubemap
