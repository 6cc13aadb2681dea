#include "cubemap_slam/trajectory_recorder.h"

#include <algorithm>

namespace cubemap_slam {

void TrajectoryRecorder::record(const TrackedFrame& frame) {
  for (const TrackedFrame& earlier : frame.earlier) record(earlier);
  if (!frame.cam_from_world) return;
  Entry e;
  e.index = frame.index;
  e.timestamp = frame.timestamp;
  e.cam_from_world = *frame.cam_from_world;
  e.map = frame.map;
  if (frame.reference) {
    e.reference = *frame.reference;
    e.cam_from_reference = frame.cam_from_reference;
    e.reference_scale = frame.reference_scale;
  } else {
    e.reference = kNoKeyframe;
  }
  entries_.push_back(e);
}

std::vector<TrajectoryRecorder::Entry> TrajectoryRecorder::in_frame_order() const {
  std::vector<Entry> sorted = entries_;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Entry& a, const Entry& b) { return a.index < b.index; });
  return sorted;
}

Trajectory TrajectoryRecorder::frames(const Map& map, MapId which) const {
  Trajectory trajectory;
  for (const Entry& e : in_frame_order()) {
    cubemap::Rigid3d cam_from_world = e.cam_from_world;
    if (e.reference != kNoKeyframe) {
      const auto now = map.map_of(e.reference);
      if (!now || *now != which) continue;
      if (const auto ref = map.keyframe_placement(e.reference))
        cam_from_world = ref->place(e.cam_from_reference, e.reference_scale);
    } else if (e.map != which) {
      continue;
    }
    trajectory.push_back({e.timestamp, cam_from_world.inverse()});
  }
  return trajectory;
}

Trajectory TrajectoryRecorder::online_frames(const Map& map, MapId which) const {
  Trajectory trajectory;
  for (const Entry& e : in_frame_order()) {
    if (e.map != which) continue;
    if (e.reference != kNoKeyframe && !map.map_of(e.reference)) continue;  // discarded
    trajectory.push_back({e.timestamp, e.cam_from_world.inverse()});
  }
  return trajectory;
}

Trajectory TrajectoryRecorder::keyframes(const Map& map, MapId which) {
  Trajectory trajectory;
  for (KeyFrameId id : map.keyframe_ids(which)) {
    const auto kf = map.keyframe(id);
    if (kf && kf->camera == 0) trajectory.push_back({kf->timestamp, kf->cam_from_world.inverse()});
  }
  std::sort(trajectory.begin(), trajectory.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  return trajectory;
}

}  // namespace cubemap_slam
