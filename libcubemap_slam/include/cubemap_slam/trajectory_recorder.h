#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "cubemap_slam/io/tum_trajectory.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/tracking/tracked_frame.h"

namespace cubemap_slam {

/// Every frame's pose kept relative to its reference keyframe, so that the final trajectory
/// follows what local BA and loop closing did to the keyframes afterwards (the offset from
/// the reference shrinking with it where a correction rescaled its part of the map), and
/// survives keyframe culling through Map::keyframe_placement.
class TrajectoryRecorder {
 public:
  /// Records a tracked frame (and the earlier frames it carries, see TrackedFrame::earlier),
  /// in the map of the atlas it was posed in (TrackedFrame::map). Frames without a pose get
  /// no trajectory entry.
  void record(const TrackedFrame& frame);

  /// The trajectory of the frames of one map of the atlas, T_wc, in frame order: each frame
  /// where its reference keyframe is now (after local BA, loop closing, global BA and merges:
  /// a frame of a map merged into `which` is one of its frames). Frames whose map was
  /// discarded (a reset) are left out.
  Trajectory frames(const Map& map, MapId which) const;
  /// The frames tracked in map `which` as tracking estimated them then, never corrected
  /// afterwards (frames of a map merged into it later are in another frame, and left out).
  Trajectory online_frames(const Map& map, MapId which) const;
  /// The keyframes of map `which` taken by camera 0, T_wc, by time.
  static Trajectory keyframes(const Map& map, MapId which);

 private:
  struct Entry {
    uint64_t index = 0;
    double timestamp = 0.0;
    MapId map = 0;  ///< where it was tracked
    KeyFrameId reference = 0;
    cubemap::Rigid3d cam_from_reference;
    double reference_scale = 1.0;     ///< the reference's KeyFrame::scale when tracked
    cubemap::Rigid3d cam_from_world;  ///< as tracked, used if the reference cannot be resolved
  };
  std::vector<Entry> in_frame_order() const;
  std::vector<Entry> entries_;
};

}  // namespace cubemap_slam
