#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/optim/pose_optimization.h"
#include "cubemap_slam/rig.h"
#include "cubemap_slam/tracking/keyframe_matching.h"
#include "cubemap_slam/tracking/motion_model.h"
#include "cubemap_slam/tracking/projection_search.h"

namespace cubemap_slam {

/// The searches and pose optimisations that give a frame its first pose against the map.
struct FrameTrackingOptions {
  ProjectionSearchOptions motion_search;  ///< last frame's points around the predicted pose
  DescriptorMatchOptions reference_match;
  PoseOptimizationOptions pose;
  FeatureNoise noise;
  size_t min_motion_matches = 20;  ///< below this the window doubles, then the model fails
  /// When the points' own descriptors find fewer than this share of the last frame's points,
  /// the rest are searched by the descriptors the last frame saw of them. On the random
  /// population (48 sequences, docs/results.md) this tracked a 10 fps corner that was lost
  /// for 6 s, and left the ATE as it was (geometric mean 0.98 of it); searching by both
  /// always tracked the corner too but cost 9 % of ATE (more points tracked, fewer keyframes).
  double seen_search_below = 0.5;
  size_t min_pose_inliers = 10;       ///< after motion-model or reference-keyframe tracking
  size_t min_local_map_inliers = 30;  ///< after tracking the local map
};

// Each step leaves its matches in frame.points and its pose in frame.cam_from_world, and
// returns whether the pose holds (enough matches, then enough inliers).

/// The last frame's points searched around the motion model's prediction. `across_blackout`:
/// the prediction spans frames without information, and the neighbourhood of `reference`
/// is searched instead of the last frame's points.
bool track_with_motion_model(Frame& frame, const MotionModel& motion, const Frame& last,
                             std::optional<KeyFrameId> reference, const Map& map, const Rig& rig,
                             const FrameTrackingOptions& options, bool across_blackout);
/// The last frame's points searched in a wide window from the last frame's pose (right after
/// a relocalization, before the motion model has a velocity). Matches cleared on failure.
bool track_from_last_pose(Frame& frame, const Frame& last, const Map& map, const Rig& rig,
                          const FrameTrackingOptions& options);
/// Descriptor matching against a keyframe's points, optimised from `guess`.
bool track_reference_keyframe(Frame& frame, const KeyFrame& reference,
                              const cubemap::Rigid3d& guess, const Map& map, const Rig& rig,
                              const FrameTrackingOptions& options);
/// A frame taken between the initial pair, searched for the initial map's `points` from
/// `guess`; min_local_map_inliers must hold (over every camera). With `partner_from_cam`
/// (partner k at [k - 1] from camera 0) the partners' features are searched too and their
/// matches (frame.partner_points) join the pose through the rig.
bool track_against_initial_map(Frame& frame, const cubemap::Rigid3d& guess,
                               const std::vector<MapPointId>& points, const Map& map,
                               const Rig& rig, const FrameTrackingOptions& options,
                               const std::vector<cubemap::Rigid3d>& partner_from_cam = {});

/// Unlinks every keypoint of the frame, its partner cameras' too.
void clear_matches(Frame& frame);

}  // namespace cubemap_slam
