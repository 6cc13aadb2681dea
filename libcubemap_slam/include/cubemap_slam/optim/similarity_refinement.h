#pragma once

#include <cmath>
#include <vector>

#include <ceres/ceres.h>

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
  /// An inlier's depths also agree within this factor (cubemap::SimilarityOptions'
  /// max_depth_ratio): the reprojection errors alone leave the scale free when the two
  /// keyframes stand close together.
  double max_depth_ratio = 2.0;
  /// Each match also holds the similarity to its depths, log(|x2'| / |x2|) with x2' point1
  /// carried into keyframe 2, whitened by this relative depth uncertainty (0: reprojections
  /// only, as ORB-SLAM). Without it nothing holds the scale when the keyframes nearly
  /// coincide, and a refinement started at the right scale wanders off it.
  double depth_sigma = 0.1;
  /// The scale held at 1 (the initial similarity's scale is dropped): a rigid refinement,
  /// for keyframes of maps in the same metric unit, on the reprojections alone (the depth
  /// residuals serve to hold the scale; with it fixed, far points' depth errors would only
  /// pull the translation).
  bool fix_scale = false;
};

/// The depth residual of a match under (q, t, log s), the parameters of
/// FaceReprojectionSim3Functor: log(|s R point1 + t| / |point2|) / sigma. Autodiff.
struct SimilarityDepthFunctor {
  SimilarityDepthFunctor(const Eigen::Vector3d& point_in_cam1, const Eigen::Vector3d& point_in_cam2,
                         double sigma)
      : point1(point_in_cam1), log_depth2(std::log(point_in_cam2.norm())), weight(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* sim3, const T* log_scale, T* residual) const {
    using std::exp;
    using std::log;
    const Eigen::Quaternion<T> q(sim3[3], sim3[0], sim3[1], sim3[2]);
    const Eigen::Matrix<T, 3, 1> in_cam2 = exp(log_scale[0]) * (q * point1.cast<T>()) +
                                           Eigen::Matrix<T, 3, 1>(sim3[4], sim3[5], sim3[6]);
    const T depth = in_cam2.norm();
    if (!(depth > T(1e-12))) return false;
    residual[0] = T(weight) * (log(depth) - T(log_depth2));
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& point_in_cam1,
                                     const Eigen::Vector3d& point_in_cam2, double sigma) {
    return new ceres::AutoDiffCostFunction<SimilarityDepthFunctor, 1, 7, 1>(
        new SimilarityDepthFunctor(point_in_cam1, point_in_cam2, sigma));
  }
  Eigen::Vector3d point1;
  double log_depth2;
  double weight;
};

struct SimilarityRefinementResult {
  bool success = false;
  cubemap::Similarity3d cam2_from_cam1;
  std::vector<char> inliers;  ///< per match: within chi2 in both keyframes
  size_t num_inliers = 0;
};

/// Refines the similarity cam2_from_cam1 between two keyframes' reconstructions with the
/// per-face r_u both ways (points of 1 reprojected in 2, points of 2 in 1), Huber-robust, in
/// Ceres, with each match's depth residual (depth_sigma); the points hold (ORB-SLAM's
/// OptimizeSim3 on bearings, plus the depths). Inliers reproject within chi2 both ways and
/// keep their depths within max_depth_ratio. With fix_scale the result's scale is 1.
SimilarityRefinementResult refine_similarity(const cubemap::Similarity3d& initial,
                                             const std::vector<SimilarityMatch>& matches,
                                             const SimilarityRefinementOptions& options = {});

}  // namespace cubemap_slam
