#pragma once

#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/ransac.h"
#include "cubemap/similarity3.h"

namespace cubemap {

/// A scene point reconstructed twice, once by each of two cameras (each in its own frame
/// and scale, as two monocular maps know it), with the feature it was measured at in each.
struct PointPair {
  Eigen::Vector3d point1 = Eigen::Vector3d::Zero();  ///< in camera 1's frame
  Eigen::Vector3d point2 = Eigen::Vector3d::Zero();  ///< in camera 2's frame
  BearingMeasurement measurement1;                   ///< on a face of camera 1
  BearingMeasurement measurement2;                   ///< on a face of camera 2
};

struct SimilarityOptions {
  RansacOptions ransac;
  /// Inlier test in both cameras, each on the measurement's own face: squared pixel error
  /// below chi2 * (sigma_px * level_scale_factor^level)^2 (ORB-SLAM's Sim3Solver: 9.21).
  double chi2 = 9.21;
  double sigma_px = 1.0;
  double level_scale_factor = 1.2;
  /// And its depths agree: point1 carried into camera 2 lies within this factor of point2's
  /// distance from camera 2. Reprojection alone cannot tell the scale when the two cameras
  /// stand close together (a loop closed where the camera stood before), and a far point
  /// whose depth one map got wrong along its ray would otherwise set Umeyama's scale.
  double max_depth_ratio = 2.0;
  /// The scale held at 1: a rigid motion (Kabsch on the samples and on the inliers), for two
  /// reconstructions in the same metric unit (maps a camera rig made metric).
  bool fix_scale = false;
  void validate() const;
};

struct SimilarityResult {
  bool success = false;
  Similarity3d cam2_from_cam1;
  std::vector<char> inliers;  ///< per pair
  size_t num_inliers = 0;
  RansacStats stats;
};

/// Squared pixel errors of a pair under cam2_from_cam1: point1 carried into camera 2 against
/// measurement2, and point2 carried back into camera 1 against measurement1 (infinity where
/// a point falls behind the measurement's face).
Eigen::Vector2d similarity_errors_squared(const Similarity3d& cam2_from_cam1, const PointPair& pair,
                                          const FaceViews& faces1, const FaceViews& faces2);
/// Whether point1 carried into camera 2 and point2 lie within max_depth_ratio of each other's
/// distance from camera 2.
bool depths_agree(const Similarity3d& cam2_from_cam1, const PointPair& pair,
                  double max_depth_ratio);

/// The similarity between two cameras' reconstructions of the same points (loop closing's
/// Sim(3), or SE(3) with fix_scale): Horn's closed form on three pairs (Umeyama with scale)
/// inside our RANSAC (MSAC),
/// a pair an inlier when it reprojects within the threshold in both cameras and its depths
/// agree within max_depth_ratio, then Umeyama on
/// all inliers. Fewer than three pairs, or no model with `min_inliers`, give success = false.
SimilarityResult estimate_similarity(const std::vector<PointPair>& pairs, const FaceViews& faces1,
                                     const FaceViews& faces2, const SimilarityOptions& options = {},
                                     size_t min_inliers = 6);

}  // namespace cubemap
