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
  /// Tracking less than this share of the reference while mapping is busy: the map is
  /// running out under the camera, and mapping's BA is asked to give way.
  double interrupt_ratio = 0.5;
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

/// True when mapping is busy and tracking holds less than interrupt_ratio of the reference:
/// the local BA running should stop so that a keyframe gets in soon (ORB-SLAM interrupts it
/// only after max_frames, too late for a fast turn when frames come faster than real time).
bool should_interrupt_mapping(const KeyframeSituation& s,
                              const KeyframeDecisionOptions& options = {});

}  // namespace cubemap_slam
