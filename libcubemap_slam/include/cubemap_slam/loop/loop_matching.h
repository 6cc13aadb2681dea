#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cubemap/similarity3.h"
#include "cubemap/similarity_estimation.h"
#include "cubemap_slam/features/bow_matching.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/optim/similarity_refinement.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/rig.h"
#include "cubemap_slam/tracking/projection_search.h"

namespace cubemap_slam {

struct LoopMatchOptions {
  BowMatchOptions bow_match;
  size_t min_bow_matches = 20;  ///< matched map points to try a candidate (ORB-SLAM: 20)
  cubemap::SimilarityOptions ransac;
  size_t min_ransac_inliers = 20;  ///< of the 3-point Sim(3) RANSAC (ORB-SLAM: 20)
  SimilarityRefinementOptions refinement;
  size_t min_refined_inliers = 20;  ///< after the Sim(3) refinement (ORB-SLAM: 20)
  /// The loop side's points (the candidate's and its covisible keyframes') searched in the
  /// keyframe from the corrected pose.
  ProjectionSearchOptions search;
  size_t min_inliers = 40;  ///< matched loop points to accept the loop (ORB-SLAM: 40)
  /// ... and at least this share of the keyframe's own map points. A revisit finds most of
  /// what the keyframe sees again (here 39-58 %); a facade that repeats elsewhere only its
  /// own part of the view (false loops here: 52 and 91 points of about 500).
  double min_inlier_share = 0.3;
  /// The correction a loop implies must be one drift could explain: the keyframe's centre
  /// moves by at most this share of the way from the loop keyframe along the trajectory
  /// (WayFrom; after a loop closed, through its loop edge).
  /// Repeated structure elsewhere can pass every other test, with a correction that is a
  /// large part of that way; real drift is a few percent of it.
  double max_correction_ratio = 0.05;
  /// The loop must also hold where the keyframe's neighbours are (ORB-SLAM3 checks a loop
  /// in 3 of the keyframe's 10 best covisible keyframes): each on the keyframe's side of the
  /// loop (nearer it than the loop keyframe along the way: WayFrom), placed where the loop
  /// puts it (its pose relative to the keyframe, carried by the correction), searches the
  /// loop side's points, and this many must find min_verify_matches (all of them, where
  /// fewer are on that side). 0: off.
  size_t verify_keyframes = 3;
  size_t verify_candidates = 10;  ///< best covisible keyframes of the keyframe tried
  size_t min_verify_matches = 30;
  /// Between two maps the rig made metric (Map::is_metric), the loop is a rigid motion: the
  /// RANSAC and the refinement hold the scale at 1 (SE(3)), and the correction keeps it.
  /// Off by default: a stereo rig's 10 cm baseline leaves a map's scale drifting (loops
  /// measured 0.95-1.04 on rendered stereo sequences), and the Sim(3) that removes it gave
  /// the lower SE(3) ATE on 3 of the 4 sequences where the two differed (docs/results.md).
  bool rigid_when_metric = false;
  LoopMatchOptions() {
    ransac.ransac.max_iterations = 300;
    ransac.ransac.min_iterations = 5;
    ransac.ransac.confidence = 0.99;
    search.radius_px = 10.0;
    search.max_descriptor_distance = 50;
  }
};

/// A loop verified between a keyframe and an older one.
struct LoopMatch {
  KeyFrameId keyframe = kNoKeyframe;
  KeyFrameId loop_keyframe = kNoKeyframe;
  /// The keyframe's pose in the loop keyframe's world (cam_from_world as a similarity): where
  /// the keyframe is according to the older part of the map.
  cubemap::Similarity3d corrected_cam_from_world;
  cubemap::Similarity3d keyframe_from_loop_keyframe;  ///< between the two cameras
  /// Both maps metric (LoopMatchOptions::rigid_when_metric): the similarities' scale is 1,
  /// and correcting the loop must not change any scale.
  bool rigid = false;
  /// Per keypoint of the keyframe: the loop side's map point it matched, or kNoMapPoint.
  std::vector<MapPointId> loop_points;
  /// Every map point of the loop side (the loop keyframe and its covisible keyframes).
  std::vector<MapPointId> loop_side_points;
  size_t bow_matches = 0, ransac_inliers = 0, refined_inliers = 0, inliers = 0;
  double correction_ratio = 0.0;  ///< the centre's move over the graph distance
  /// The loop side's points found in each neighbour tried (LoopMatchOptions::verify_keyframes),
  /// in the order tried, and how many of them found enough.
  std::vector<size_t> neighbour_matches;
  size_t verified_neighbours = 0;
};

/// The outcome of trying a keyframe's loop candidates.
struct LoopMatchAttempt {
  std::optional<LoopMatch> match;
  size_t tried = 0;
  /// Why candidates were rejected: "few word matches", "no Sim(3)", "Sim(3) refinement",
  /// "beyond drift", "few loop points", "not seen from neighbours", "gone", with counts.
  std::map<std::string, size_t> rejections;
};

/// Loop verification on bearings (ORB-SLAM's ComputeSim3): for each candidate in turn, its
/// map points matched to the keyframe's by words, a 3-point Sim(3) (SE(3) between metric
/// maps: LoopMatchOptions::rigid_when_metric) in our RANSAC with inliers
/// in pixels on the faces of both keyframes, a per-face r_u Sim(3) refinement, then the
/// loop side's points searched in the keyframe from the corrected pose, and in its covisible
/// keyframes from theirs; the first candidate with min_inliers loop points, a correction
/// within max_correction_ratio of the path and verify_keyframes neighbours that see the loop
/// side too is the loop. Reads the map and database only.
LoopMatchAttempt match_loop(const Map& map, const KeyframeDatabase& database, const Rig& rig,
                            KeyFrameId keyframe, const std::vector<KeyFrameId>& candidates,
                            const FeatureNoise& noise, const LoopMatchOptions& options = {},
                            uint64_t seed = 0);

}  // namespace cubemap_slam
