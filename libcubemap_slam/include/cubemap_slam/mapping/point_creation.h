#pragma once

#include <vector>

#include "cubemap/inlier_metrics.h"
#include "cubemap_slam/init/two_view_initializer.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct PointCreationOptions {
  int max_descriptor_distance = 50;  ///< ORB-SLAM's TH_LOW
  double ratio = 0.6;                ///< best / second-best among epipolar-consistent candidates
  /// Pyramid levels a match may span; the triangulated point must agree with them
  /// (scale_consistency). Beside a fast camera a point's distance changes by more than one
  /// level between keyframes (the ground beside a 4.4 m/s camera at 10 frames/s): at 1, two
  /// population seeds (2004, 2008) ran out of map in such turns; at 3 all 48 tracked >= 99 %
  /// in a threaded run, ATE x0.996 over the tuning set's deterministic runs; 2 still lost 2004,
  /// 3 without the scale check drifted it to 2.4 % (docs/results.md).
  int max_level_difference = 3;
  /// The point's distance ratio from the two cameras must lie within this times the pyramid's
  /// scale factor of the two levels' scale ratio (ORB-SLAM's 1.5).
  double scale_consistency = 1.5;
  double min_parallax_degrees = 1.0;
  double reprojection_chi2 = 5.991;   ///< per view, on the measured face (2 dof)
  double min_baseline_ratio = 0.01;   ///< baseline / median scene depth of the neighbour
  cubemap::InlierThreshold epipolar;  ///< sin-theta bound on bearings (1 dof)
  cubemap::InlierMetricKind epipolar_metric = cubemap::InlierMetricKind::kSinTheta;
};

/// Matches keypoints of two keyframes that observe no map point yet: pyramid levels at most
/// max_level_difference apart, Hamming distance within bound with a ratio test, and the epipolar
/// constraint of their known relative pose under the configured bearing metric (the paper's
/// sin-theta by default), one match per keypoint of either frame.
/// With both keyframes' direct indices (`words1`, `words2`), only keypoints under the same
/// vocabulary node are compared (ORB-SLAM's SearchForTriangulation); without, all pairs.
std::vector<TwoViewMatch> match_for_triangulation(const KeyFrame& kf1, const KeyFrame& kf2,
                                                  const cubemap::EpipolarInlierMetric& metric,
                                                  const PointCreationOptions& options,
                                                  const FeatureVector* words1 = nullptr,
                                                  const FeatureVector* words2 = nullptr);

/// Triangulates new map points between `kf` and each neighbour (ORB-SLAM's
/// CreateNewMapPoints): matches from match_for_triangulation, then points in front of both
/// views, with parallax, reprojecting within the bound on both measured faces, and at distances
/// that agree with the two keypoints' pyramid levels. Returns the ids of the points created
/// (each observed by the two keyframes).
/// With a `database`, matching is BoW-guided wherever both keyframes have their words in it.
std::vector<MapPointId> create_map_points(Map& map, const Rig& rig, KeyFrameId kf,
                                          const std::vector<KeyFrameId>& neighbours,
                                          const FeatureNoise& noise,
                                          const PointCreationOptions& options = {},
                                          const KeyframeDatabase* database = nullptr);

/// The median distance from the camera of the points a keyframe observes (0 without any).
double median_scene_depth(const Map& map, const KeyFrame& kf);

}  // namespace cubemap_slam
