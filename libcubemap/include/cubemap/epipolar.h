#pragma once

#include <Eigen/Core>
#include <array>

#include "cubemap/rigid3.h"

namespace cubemap {

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

/// Essential matrix E = [t]x R of cam2_from_cam1 = (R, t): r2^T E r1 = 0 for bearings of the
/// same point. The translation is used as given (normalize it for a unit-norm E).
Eigen::Matrix3d essential_from_pose(const Rigid3d& cam2_from_cam1);

/// The four (R, t) with E ~ [t]x R, |t| = 1 (Hartley & Zisserman, 9.6.2): (R1, t), (R1, -t),
/// (R2, t), (R2, -t).
std::array<Rigid3d, 4> decompose_essential(const Eigen::Matrix3d& essential);

/// An essential matrix and the pose it was taken from (one of its four decompositions,
/// chosen by cheirality), as RANSAC hypothesises them.
struct EpipolarModel {
  Eigen::Matrix3d essential = Eigen::Matrix3d::Zero();
  Rigid3d cam2_from_cam1;
};

}  // namespace cubemap
