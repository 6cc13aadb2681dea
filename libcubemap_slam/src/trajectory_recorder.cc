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
  if (frame.reference) {
    e.reference = *frame.reference;
    e.cam_from_reference = frame.cam_from_reference;
    e.reference_scale = frame.reference_scale;
  } else {
    e.reference = kNoKeyframe;
  }
  entries_.push_back(e);
}

Trajectory TrajectoryRecorder::frames(const Map& map) const { return trajectory(&map); }

Trajectory TrajectoryRecorder::online_frames() const { return trajectory(nullptr); }

Trajectory TrajectoryRecorder::trajectory(const Map* map) const {
  std::vector<Entry> sorted = entries_;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Entry& a, const Entry& b) { return a.index < b.index; });
  Trajectory trajectory;
  for (const Entry& e : sorted) {
    cubemap::Rigid3d cam_from_world = e.cam_from_world;
    if (map && e.reference != kNoKeyframe) {
      if (const auto ref = map->keyframe_placement(e.reference))
        cam_from_world = ref->place(e.cam_from_reference, e.reference_scale);
    }
    trajectory.push_back({e.timestamp, cam_from_world.inverse()});
  }
  return trajectory;
}

Trajectory TrajectoryRecorder::keyframes(const Map& map) {
  Trajectory trajectory;
  for (KeyFrameId id : map.keyframe_ids()) {
    const auto kf = map.keyframe(id);
    if (kf) trajectory.push_back({kf->timestamp, kf->cam_from_world.inverse()});
  }
  std::sort(trajectory.begin(), trajectory.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  return trajectory;
}

}  // namespace cubemap_slam
