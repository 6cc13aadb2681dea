#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "cubemap_slam/io/tum_trajectory.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/tracking/tracker.h"

namespace cubemap_slam {

/// Every frame's pose kept relative to its reference keyframe, so that the final trajectory
/// follows what local BA and loop closing did to the keyframes afterwards (the offset from
/// the reference shrinking with it where a correction rescaled its part of the map), and
/// survives keyframe culling through Map::keyframe_placement.
class TrajectoryRecorder {
 public:
  /// Records a tracked frame (and the earlier frames it carries, see TrackedFrame::earlier).
  /// Frames without a pose get no trajectory entry.
  void record(const TrackedFrame& frame);
  /// Forgets every frame recorded so far (after a map reset their map is gone).
  void clear() { entries_.clear(); }

  /// The trajectory of every tracked frame, T_wc, in frame order: each frame where its
  /// reference keyframe is now (after local BA, loop closing and global BA).
  Trajectory frames(const Map& map) const;
  /// The same as tracking estimated it on each frame, never corrected afterwards.
  Trajectory online_frames() const;
  /// The keyframes still in the map, T_wc, by time.
  static Trajectory keyframes(const Map& map);

 private:
  /// Frames on their reference keyframes in `map`, or as tracked without one.
  Trajectory trajectory(const Map* map) const;
  struct Entry {
    uint64_t index = 0;
    double timestamp = 0.0;
    KeyFrameId reference = 0;
    cubemap::Rigid3d cam_from_reference;
    double reference_scale = 1.0;     ///< the reference's KeyFrame::scale when tracked
    cubemap::Rigid3d cam_from_world;  ///< as tracked, used if the reference cannot be resolved
  };
  std::vector<Entry> entries_;
};

}  // namespace cubemap_slam
