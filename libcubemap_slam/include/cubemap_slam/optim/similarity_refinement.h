#pragma once

#include <vector>

#include "cubemap/similarity3.h"
#include "cubemap_slam/optim/face_cost_functions.h"

namespace cubemap_slam {

/// A point known to two keyframes: its position in each one's camera frame (each in its own
/// map's scale) and the feature it was measured at in each.
struct SimilarityMatch {
  Eigen::Vector3d point1 = Eigen::Vector3d::Zero();  ///< in keyframe 1's camera frame
  Eigen::Vector3d point2 = Eigen::Vector3d::Zero();  ///< in keyframe 2's camera frame
  FaceObservation observation1;                      ///< the feature in keyframe 1
  FaceObservation observation2;                      ///< the feature in keyframe 2
};

struct SimilarityRefinementOptions {
  int max_iterations = 10;  ///< per round
  int rounds = 2;           ///< outliers are dropped between rounds (ORB-SLAM: 5 + 10)
  /// Whitened squared error (per direction) of an inlier, also the Huber threshold
  /// (ORB-SLAM's OptimizeSim3: 10).
  double chi2 = 10.0;
  /// Matches this far off at the start of a round stay out of it: on a face the point does
  /// not project near, the pixel error and its gradient grow without bound (a wrong match
  /// seen at 80 degrees off the face's axis would outweigh every good one).
  double max_start_chi2 = 2500.0;
};

struct SimilarityRefinementResult {
  bool success = false;
  cubemap::Similarity3d cam2_from_cam1;
  std::vector<char> inliers;  ///< per match: within chi2 in both keyframes
  size_t num_inliers = 0;
};

/// Refines the similarity cam2_from_cam1 between two keyframes' reconstructions with the
/// per-face r_u both ways (points of 1 reprojected in 2, points of 2 in 1), Huber-robust, in
/// Ceres; the points hold (ORB-SLAM's OptimizeSim3 on bearings).
SimilarityRefinementResult refine_similarity(const cubemap::Similarity3d& initial,
                                             const std::vector<SimilarityMatch>& matches,
                                             const SimilarityRefinementOptions& options = {});

}  // namespace cubemap_slam
