#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/init/stream_initializer.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/optim/pose_optimization.h"
#include "cubemap_slam/rig.h"
#include "cubemap_slam/tracking/keyframe_decision.h"
#include "cubemap_slam/tracking/keyframe_matching.h"
#include "cubemap_slam/tracking/local_map.h"
#include "cubemap_slam/tracking/motion_model.h"
#include "cubemap_slam/tracking/projection_search.h"

namespace cubemap_slam {

enum class TrackingState { kNotInitialized, kOk, kLost };
std::string_view state_name(TrackingState state);

struct TrackingOptions {
  StreamInitializerOptions initializer;
  ProjectionSearchOptions motion_search;  ///< last frame's points around the predicted pose
  ProjectionSearchOptions local_search;   ///< the local map's points around the tracked pose
  DescriptorMatchOptions reference_match;
  PoseOptimizationOptions pose;
  FeatureNoise noise;
  LocalMapOptions local_map;
  KeyframeDecisionOptions keyframes;
  size_t min_motion_matches = 20;     ///< below this the window doubles, then the model fails
  size_t min_pose_inliers = 10;       ///< after motion-model or reference-keyframe tracking
  size_t min_local_map_inliers = 30;  ///< after tracking the local map
  TrackingOptions() {
    local_search.radius_px = 4.0;
    local_search.ratio = 0.8;
  }
};

/// How one frame was tracked.
struct TrackedFrame {
  uint64_t index = 0;
  double timestamp = 0.0;
  TrackingState state = TrackingState::kNotInitialized;
  std::optional<cubemap::Rigid3d> cam_from_world;
  size_t tracked_points = 0;  ///< map points matched after the last pose optimisation
  /// The reference keyframe and the pose relative to it (for the final trajectory).
  std::optional<KeyFrameId> reference;
  cubemap::Rigid3d cam_from_reference;
  std::optional<KeyFrameId> new_keyframe;  ///< set when this frame became a keyframe
  /// On the frame that completed the initialization: the earlier frames that got their
  /// pose only now, in order: the first frame of the pair (the world origin, the first
  /// keyframe) and the frames between the pair that track against the initial map.
  std::vector<TrackedFrame> earlier;
  std::string note;  ///< why initialization or tracking failed, when it did
};

/// The tracking thread's logic (ORB-SLAM's Tracking, cut into units): initialization from
/// the stream, then per frame the constant-velocity model with a projection search across
/// faces (or, when it fails, descriptor matching against the reference keyframe), pose
/// optimisation, the local map, pose optimisation again, and the keyframe decision. New
/// keyframes go to the local mapper. When lost, each frame retries against the reference
/// keyframe from the last pose (relocalization proper comes with loop closing).
class Tracker {
 public:
  /// Keeps references to map, rig and mapper, which must outlive the tracker.
  Tracker(Map& map, const Rig& rig, LocalMapper& mapper, const TrackingOptions& options = {});

  TrackedFrame track(const Frame& frame);
  TrackingState state() const { return state_; }

 private:
  TrackedFrame initialize(const Frame& frame);
  /// Tracks a frame taken between the initial pair against the initial map's `points` from
  /// `guess`.
  TrackedFrame track_against_initial_map(const Frame& frame, const cubemap::Rigid3d& guess,
                                         const std::vector<MapPointId>& points,
                                         KeyFrameId reference);
  bool track_with_motion_model(Frame& frame);
  bool track_reference_keyframe(Frame& frame, const cubemap::Rigid3d& guess);
  bool track_local_map(Frame& frame);
  void decide_keyframe(const Frame& frame, TrackedFrame& result);

  Map& map_;
  const Rig& rig_;
  LocalMapper& mapper_;
  TrackingOptions options_;
  StreamInitializer initializer_;
  MotionModel motion_;
  TrackingState state_ = TrackingState::kNotInitialized;
  std::optional<Frame> last_frame_;  ///< the last frame tracked
  std::optional<KeyFrameId> reference_;
  uint64_t last_keyframe_index_ = 0;
};

}  // namespace cubemap_slam
