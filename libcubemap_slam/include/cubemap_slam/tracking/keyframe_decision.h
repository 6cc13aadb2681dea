#pragma once

#include <cstddef>
#include <cstdint>

namespace cubemap_slam {

/// ORB-SLAM's monocular keyframe rules, counting tracked points over all faces.
struct KeyframeDecisionOptions {
  uint64_t min_frames = 0;     ///< frames since the last keyframe before any insertion
  uint64_t max_frames = 30;    ///< insert at the latest after this many (the frame rate)
  double tracked_ratio = 0.9;  ///< insert when tracking less than this of the reference
  size_t min_tracked = 15;     ///< never insert a frame tracking fewer points
};

struct KeyframeSituation {
  size_t tracked_points = 0;    ///< map points the current frame tracks
  size_t reference_points = 0;  ///< points of the reference keyframe seen by >= 2 keyframes
  uint64_t frames_since_keyframe = 0;
  bool mapping_idle = true;  ///< local mapping accepts keyframes now
};

/// True when the current frame should become a keyframe: enough points tracked, and either
/// long since the last keyframe, or mapping idle and past min_frames, or tracking falling
/// below tracked_ratio of the reference (ORB-SLAM's c1a / c1b / c2 conditions).
bool should_insert_keyframe(const KeyframeSituation& s,
                            const KeyframeDecisionOptions& options = {});

}  // namespace cubemap_slam
