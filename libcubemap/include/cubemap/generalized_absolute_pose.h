#pragma once

#include <vector>

#include "cubemap/absolute_pose_estimation.h"
#include "cubemap/rig_face_views.h"

namespace cubemap {

/// OpenGV's non-central absolute-pose solvers (bearings from several camera centres).
enum class GeneralizedAbsolutePoseSolver {
  kGP3P,  ///< Kneip's generalized P3P (OpenGV gp3p), up to eight poses from three bearings
  kGPnP,  ///< generalized PnP on six bearings (OpenGV gpnp)
};

struct GeneralizedAbsolutePoseOptions {
  RansacOptions ransac;
  GeneralizedAbsolutePoseSolver solver = GeneralizedAbsolutePoseSolver::kGP3P;
  /// Inlier test on the measurement's own face, as AbsolutePoseOptions.
  double chi2 = 5.991;
  double sigma_px = 1.0;
  double level_scale_factor = 1.2;
  bool refine = true;  ///< non-linear refinement (OpenGV optimize_nonlinear) on the inliers
  void validate() const;
};

struct GeneralizedAbsolutePoseResult {
  bool success = false;
  Rigid3d body_from_world;
  std::vector<char> inliers;  ///< per correspondence
  size_t num_inliers = 0;
  RansacStats stats;
};

/// A rig's pose from 2D-3D correspondences whose measurements lie on any of its cameras'
/// faces (`faces` says which camera, and where it sits in the body): the non-central solver
/// inside our RANSAC (MSAC), inliers per face in pixels, refined on the inliers. The rig's
/// extrinsics fix the scale, so a metric map gives a metric pose. Too few correspondences, or
/// no model with `min_inliers`, give success = false.
GeneralizedAbsolutePoseResult estimate_generalized_absolute_pose(
    const std::vector<PointBearing>& data, const RigFaceViews& faces,
    const GeneralizedAbsolutePoseOptions& options = {}, size_t min_inliers = 6);

/// Covariance (world frame) of the rig's body origin implied by correspondences on any of its
/// cameras' faces (camera_centre_covariance for a rig: each measurement's pixel error on its
/// own face, sigma_px * scale^level, the rotation marginalised out). False when the
/// information is singular.
bool rig_centre_covariance(const Rigid3d& body_from_world, const std::vector<PointBearing>& data,
                           const RigFaceViews& faces, double sigma_px, double level_scale_factor,
                           Eigen::Matrix3d* covariance);

}  // namespace cubemap
