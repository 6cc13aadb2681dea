#pragma once

#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/ransac.h"
#include "cubemap/rigid3.h"

namespace cubemap {

/// OpenGV's central absolute-pose solvers.
enum class AbsolutePoseSolver {
  kP3PKneip,  ///< Kneip's P3P (OpenGV p3p_kneip), up to four poses from three bearings
  kP3PGao,    ///< Gao's P3P (OpenGV p3p_gao)
  kEPnP,      ///< EPnP on six bearings (OpenGV epnp)
};

/// A world point and the bearing it was measured at, on one of the views' faces.
struct PointBearing {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< world frame
  BearingMeasurement measurement;
};

struct AbsolutePoseOptions {
  RansacOptions ransac;
  AbsolutePoseSolver solver = AbsolutePoseSolver::kP3PKneip;
  /// Inlier test on the measurement's own face: squared pixel error below
  /// chi2 * (sigma_px * level_scale_factor^level)^2 (ORB-SLAM: 5.991, two degrees of freedom).
  double chi2 = 5.991;
  double sigma_px = 1.0;
  double level_scale_factor = 1.2;
  bool refine = true;  ///< non-linear refinement (OpenGV optimize_nonlinear) on the inliers
  void validate() const;
};

struct AbsolutePoseResult {
  bool success = false;
  Rigid3d cam_from_world;
  std::vector<char> inliers;  ///< per correspondence
  size_t num_inliers = 0;
  RansacStats stats;
};

/// Squared pixel error of `point` seen from `cam_from_world` against its measurement, on
/// the measurement's face of `faces`; infinity when the point is behind that face.
double face_reprojection_error_squared(const Rigid3d& cam_from_world, const PointBearing& data,
                                       const FaceViews& faces);

/// Covariance (world frame) of the camera centre implied by the correspondences: the
/// Gauss-Newton information of their per-face pixel errors (sigma_px * scale^level), with
/// the rotation marginalised out. Large along a direction the data do not fix (points all far
/// ahead leave the distance along the view open). False when the information is singular.
bool camera_centre_covariance(const Rigid3d& cam_from_world, const std::vector<PointBearing>& data,
                              const FaceViews& faces, double sigma_px, double level_scale_factor,
                              Eigen::Matrix3d* covariance);

/// Camera pose from 2D-3D correspondences on bearing vectors: the solver inside our RANSAC
/// (MSAC), inliers counted per face in pixels, then refined on the inliers. Fewer
/// correspondences than the solver's sample, or no model with `min_inliers`, give
/// success = false, never a crash.
AbsolutePoseResult estimate_absolute_pose(const std::vector<PointBearing>& data,
                                          const FaceViews& faces,
                                          const AbsolutePoseOptions& options = {},
                                          size_t min_inliers = 6);

}  // namespace cubemap
