#pragma once

#include <cstddef>
#include <string>

#include "cubemap/absolute_pose_estimation.h"
#include "cubemap/generalized_absolute_pose.h"
#include "cubemap/rig_face_views.h"
#include "cubemap_slam/features/bow_matching.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/place/vocabulary.h"
#include "cubemap_slam/rig.h"
#include "cubemap_slam/tracking/projection_search.h"

namespace cubemap_slam {

struct RelocalizationOptions {
  RelocalizationQueryOptions query;
  BowMatchOptions bow_match;
  size_t max_candidates = 5;  ///< keyframes tried per frame, best group first
  /// A verified candidate with this many inliers ends the search; below it every candidate
  /// is tried and the one with most inliers wins (repeated structure can verify a wrong one).
  size_t decisive_inliers = 150;
  size_t min_bow_matches = 15;  ///< to try a candidate at all (ORB-SLAM: 15)
  cubemap::AbsolutePoseOptions ransac;
  size_t min_ransac_inliers = 10;
  ProjectionSearchOptions wide_search;    ///< more of the candidate's points (ORB-SLAM: 10 px, 100)
  ProjectionSearchOptions narrow_search;  ///< a second, tighter pass (3 px, 64)
  /// Inliers of the optimised pose needed to accept it (ORB-SLAM: 50). Nothing less is
  /// returned: a wrong relocalization is worse than none.
  size_t min_inliers = 50;
  /// The pose must also be well determined: the camera centre's standard deviation along its
  /// worst direction (from the inliers' information) at most this share of the inliers'
  /// median distance. Points all far ahead leave the distance along the view open, and
  /// such a pose can be metres off while every inlier reprojects within a pixel.
  double max_centre_std_ratio = 0.01;
  /// A rig's partner cameras (TrackingOptions::partners: camera k at partners[k - 1] from
  /// camera 0). With them, a frame's partner features are matched to the candidate's partner
  /// keyframes of the same cameras, and the pose comes from every camera's matches at once:
  /// non-central absolute pose (GP3P), then one pose optimisation over all cameras.
  std::vector<cubemap::Rigid3d> partners;
  /// Where the candidate has no keyframe of a partner, that partner's keyframe of the first
  /// of the candidate's this many best covisible keyframes that has one.
  size_t partner_neighbours = 5;
  cubemap::GeneralizedAbsolutePoseOptions rig_ransac;
  RelocalizationOptions() {
    ransac.ransac.max_iterations = 300;
    ransac.ransac.min_iterations = 5;
    ransac.ransac.confidence = 0.99;
    rig_ransac.ransac = ransac.ransac;
    wide_search.radius_px = 10.0;
    wide_search.max_descriptor_distance = 100;
    narrow_search.radius_px = 3.0;
    narrow_search.max_descriptor_distance = 64;
  }
};

struct RelocalizationResult {
  bool success = false;
  KeyFrameId keyframe = kNoKeyframe;  ///< the candidate that gave the pose
  size_t inliers = 0;
  size_t partner_inliers = 0;     ///< of them, matches of a rig's partner cameras
  size_t candidates = 0;          ///< keyframes the database proposed
  size_t tried = 0;               ///< of which geometrically checked
  std::string reason;             ///< why it failed
  double centre_std_ratio = 0.0;  ///< of the accepted pose (see max_centre_std_ratio)
};

/// How well a tracked frame's pose is fixed by its matches (its partners' too, partner k at
/// partner_from_cam[k - 1]): the camera centre's worst standard deviation over the median
/// distance of the matched points (infinity when the matches do not fix it at all).
double centre_uncertainty_ratio(const Frame& frame, const Map& map, const Rig& rig,
                                const FeatureNoise& noise,
                                const std::vector<cubemap::Rigid3d>& partner_from_cam = {});

/// Relocalization of a frame in the map (ORB-SLAM's Tracking::Relocalization on bearings):
/// candidates from the keyframe database, BoW-accelerated matching to each, absolute pose
/// RANSAC on bearings (P3P inside our ransac.h, inliers per face in pixels; GP3P over a rig's
/// cameras: RelocalizationOptions::partners), pose
/// optimisation with per-face r_u, projection search of the candidate's points for more
/// matches, and acceptance only with min_inliers. Reads the map and database only.
class Relocalizer {
 public:
  /// Keeps references, which must outlive it.
  /// The frame's words come from the database's vocabulary.
  Relocalizer(const Map& map, const KeyframeDatabase& database, const Rig& rig,
              const FeatureNoise& noise, const PoseOptimizationOptions& pose,
              const RelocalizationOptions& options = {});

  /// On success frame.cam_from_world and frame.points hold the pose and its inlier matches;
  /// on failure the frame is left without pose and matches.
  RelocalizationResult relocalize(Frame& frame, uint64_t seed = 0) const;

 private:
  /// The words of the frame's features, per camera (0, then the partners; empty where a
  /// partner's features are missing or there are no partners).
  using CameraWords = std::vector<std::optional<FeatureVector>>;
  bool try_candidate(Frame& frame, const CameraWords& words, KeyFrameId candidate, uint64_t seed,
                     size_t* inliers, size_t* partner_inliers, double* centre_ratio) const;
  /// The candidate's camera-k keyframe (itself for 0, else its partner of camera k, else
  /// that of a covisible keyframe: RelocalizationOptions::partner_neighbours).
  std::optional<KeyFrame> camera_keyframe(const KeyFrame& candidate, uint32_t camera) const;

  const Map& map_;
  const KeyframeDatabase& database_;
  const Rig& rig_;
  FeatureNoise noise_;
  PoseOptimizationOptions pose_;
  RelocalizationOptions options_;
  cubemap::RigFaceViews rig_faces_;  ///< camera 0's faces, then each partner's
};

}  // namespace cubemap_slam
