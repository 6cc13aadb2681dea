#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/map/map_elements.h"
#include "cubemap_slam/tracking/relocalization.h"

namespace cubemap_slam {

enum class TrackingState { kNotInitialized, kOk, kLost };
std::string_view state_name(TrackingState state);

/// What happened to the tracking on a frame, beyond its state.
enum class TrackingEvent {
  kNone,
  kLost,           ///< tracking was ok on the previous frame and failed on this one
  kRelocalized,    ///< lost before, found again in the map through place recognition
  kRecovered,      ///< found again by the motion model after frames without information
  kReset,          ///< lost with a map too young to relocalize in: the map was cleared
  kUninformative,  ///< too few features to track (a covered lens, a blank frame)
  kNewMap,         ///< lost where no map relocalizes: a new map of the atlas initialized
};
std::string_view event_name(TrackingEvent event);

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
  double reference_scale = 1.0;            ///< the reference's KeyFrame::scale then
  std::optional<KeyFrameId> new_keyframe;  ///< set when this frame became a keyframe
  MapId map = 0;  ///< the map of the atlas it is posed in (set by SlamSystem::track)
  /// On the frame that completed the initialization: the earlier frames that got their
  /// pose only now, in order: the first frame of the pair (the world origin, the first
  /// keyframe) and the frames between the pair that track against the initial map. On the
  /// frame that confirmed a recovery: the frames held back since it.
  std::vector<TrackedFrame> earlier;
  std::string note;  ///< why initialization or tracking failed, when it did
  TrackingEvent event = TrackingEvent::kNone;
  /// Seconds tracking waited after this frame for mapping to accept keyframes
  /// (TrackingOptions::wait_for_mapping).
  double mapping_wait_s = 0.0;
  /// Set when relocalization was attempted on this frame.
  std::optional<RelocalizationResult> relocalization;
  /// Per keypoint, on a tracked frame (for a viewer): kKeypointMatched to a map point,
  /// kKeypointOutlier (matched by the local map's search, cut by the pose optimisation), or
  /// kKeypointFree (not matched: where new points may come from). Empty when not tracked.
  std::vector<uint8_t> keypoint_states;
};
inline constexpr uint8_t kKeypointFree = 0, kKeypointMatched = 1, kKeypointOutlier = 2;

}  // namespace cubemap_slam
