#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "cubemap/rigid3.h"

namespace cubemap {

/// A similarity transform named after the frames it maps, e.g. b_from_a:
/// x_b = scale * rotation * x_a + translation. Monocular maps are known up to such a
/// transform; loop closing corrects scale drift with it.
struct Similarity3d {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Similarity3d() = default;
  Similarity3d(double s, const Eigen::Quaterniond& q, const Eigen::Vector3d& t)
      : scale(s), rotation(q.normalized()), translation(t) {}
  /// The rigid transform as a similarity of scale 1.
  explicit Similarity3d(const Rigid3d& rigid)
      : rotation(rigid.rotation), translation(rigid.translation) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
  /// (a_from_b * b_from_c) = a_from_c.
  Similarity3d operator*(const Similarity3d& o) const {
    return Similarity3d(scale * o.scale, rotation * o.rotation,
                        scale * (rotation * o.translation) + translation);
  }
  Similarity3d inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return Similarity3d(1.0 / scale, inv, -(inv * translation) / scale);
  }
  Eigen::Matrix3d rotation_matrix() const { return rotation.toRotationMatrix(); }

  /// For a camera pose cam_from_world given as a similarity: the rigid pose of the same
  /// camera in the world, (rotation, translation / scale). It projects every world point
  /// along the same bearing; distances in the camera frame shrink by 1 / scale.
  Rigid3d rigid_pose() const { return Rigid3d(rotation, translation / scale); }
};

/// Umeyama's closed-form alignment (Umeyama 1991): the similarity (or, without scale, the
/// rigid transform) `to_from_from` minimising sum |to_i - T * from_i|^2. Needs at least 3
/// non-collinear pairs; throws std::invalid_argument otherwise.
Similarity3d umeyama_alignment(const std::vector<Eigen::Vector3d>& from,
                               const std::vector<Eigen::Vector3d>& to, bool with_scale = true);

}  // namespace cubemap
