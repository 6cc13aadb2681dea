#include "cubemap/similarity3.h"

#include <Eigen/SVD>
#include <stdexcept>

namespace cubemap {

Similarity3d umeyama_alignment(const std::vector<Eigen::Vector3d>& from,
                               const std::vector<Eigen::Vector3d>& to, bool with_scale) {
  if (from.size() != to.size() || from.size() < 3) {
    throw std::invalid_argument("alignment needs at least 3 matched positions");
  }
  const double n = static_cast<double>(from.size());
  Eigen::Vector3d mean_from = Eigen::Vector3d::Zero(), mean_to = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    mean_from += from[i];
    mean_to += to[i];
  }
  mean_from /= n;
  mean_to /= n;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double variance_from = 0.0;
  for (size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d a = from[i] - mean_from, b = to[i] - mean_to;
    covariance += b * a.transpose();
    variance_from += a.squaredNorm();
  }
  covariance /= n;
  variance_from /= n;
  if (variance_from < 1e-18) throw std::invalid_argument("alignment: the positions do not spread");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2, 2) = -1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * s * svd.matrixV().transpose();
  const double scale =
      with_scale ? (svd.singularValues().asDiagonal() * s).trace() / variance_from : 1.0;
  if (!(scale > 0.0) || !rotation.allFinite())
    throw std::invalid_argument("alignment: the positions are degenerate");
  return Similarity3d(scale, Eigen::Quaterniond(rotation),
                      mean_to - scale * (rotation * mean_from));
}

}  // namespace cubemap
