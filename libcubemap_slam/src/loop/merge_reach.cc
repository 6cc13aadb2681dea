#include "cubemap_slam/loop/merge_reach.h"

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

namespace cubemap_slam {
namespace {

struct Placed {
  KeyFrameId id = 0;
  MapId map = 0;
  double timestamp = 0.0;
  Eigen::Vector3d centre;  ///< in the loop keyframe's world
};

/// Timeline entry i and up to n keyframes of its map beside it, walking in direction step
/// (-1: back in time, +1: on) while in that map, as (time, centre) in time order.
std::vector<std::pair<double, Eigen::Vector3d>> stretch(const std::vector<Placed>& timeline,
                                                        size_t i, int step, size_t n) {
  std::vector<std::pair<double, Eigen::Vector3d>> samples{
      {timeline[i].timestamp, timeline[i].centre}};
  for (long j = static_cast<long>(i) + step;
       j >= 0 && j < static_cast<long>(timeline.size()) && samples.size() <= n; j += step) {
    const Placed& p = timeline[static_cast<size_t>(j)];
    if (p.map != timeline[i].map) break;  // the map's stretch ends here
    samples.emplace_back(p.timestamp, p.centre);
  }
  if (step < 0) std::reverse(samples.begin(), samples.end());
  return samples;
}

}  // namespace

MergeReach check_merge_reach(const Map& map, const LoopMatch& match, KeyFrameId first_of_run,
                             const MergeReachOptions& options) {
  MergeReach out;
  if (!options.enabled) return out;
  const auto here = map.keyframe_pose(match.keyframe);
  const auto map_here = map.map_of(match.keyframe), map_there = map.map_of(match.loop_keyframe);
  if (!here || !map_here || !map_there || *map_here == *map_there) return out;
  // The keyframe's map into the loop keyframe's world: world_there_from_world_here.
  const cubemap::Similarity3d here_from_world(1.0, here->rotation, here->translation);
  const cubemap::Similarity3d there_from_here =
      match.corrected_cam_from_world.inverse() * here_from_world;
  std::vector<Placed> timeline;
  for (const MapId m : {*map_here, *map_there})
    for (const KeyframeNode& n : map.pose_graph(m)) {
      if (n.id < first_of_run) continue;
      Eigen::Vector3d centre = n.cam_from_world.inverse().translation;
      if (m == *map_here) centre = there_from_here * centre;
      timeline.push_back({n.id, m, n.timestamp, centre});
    }
  std::sort(timeline.begin(), timeline.end(),
            [](const Placed& a, const Placed& b) { return a.id < b.id; });
  for (size_t i = 0; i + 1 < timeline.size(); ++i) {
    const Placed& from = timeline[i];
    const Placed& to = timeline[i + 1];
    if (from.map == to.map || to.timestamp < from.timestamp) continue;
    ++out.handovers;
    const double speed = std::max(top_speed(stretch(timeline, i, -1, options.speed_keyframes)),
                                  top_speed(stretch(timeline, i + 1, +1, options.speed_keyframes)));
    const double reach = options.reach.distance(speed, to.timestamp - from.timestamp);
    const double distance = (to.centre - from.centre).norm();
    const double ratio = reach > 0 ? distance / reach : (distance > 0 ? 1e9 : 0.0);
    if (ratio > out.worst) out.worst = ratio;
    if (ratio > 1.0 && out.within) {
      out.within = false;
      char note[200];
      std::snprintf(note, sizeof(note),
                    "keyframes %llu and %llu, %.1f s apart, would be %.2f apart (reach %.2f)",
                    static_cast<unsigned long long>(from.id),
                    static_cast<unsigned long long>(to.id), to.timestamp - from.timestamp, distance,
                    reach);
      out.note = note;
    }
  }
  return out;
}

}  // namespace cubemap_slam
