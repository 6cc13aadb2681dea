#include "cubemap_slam/loop/map_merging.h"

#include <algorithm>
#include <chrono>
#include <set>

#include "cubemap_slam/lap_timer.h"
#include "cubemap_slam/optim/map_optimization.h"

namespace cubemap_slam {

MapMergeStats merge_maps(Map& map, const Rig& rig, const LoopMatch& match,
                         const MapMergeOptions& options) {
  MapMergeStats stats;
  auto mark = std::chrono::steady_clock::now();
  const auto kf = map.keyframe(match.keyframe);
  const std::optional<MapId> other = map.map_of(match.loop_keyframe);
  if (!kf || !other || !map.has_keyframe(match.loop_keyframe) || *other == kf->map) return stats;
  stats.applied = true;
  // other_from_own maps the keyframe's world into the other map's: the match places the
  // keyframe there (corrected_cam_from_world).
  const cubemap::Similarity3d own_from_other =
      cubemap::Similarity3d(kf->cam_from_world).inverse() * match.corrected_cam_from_world;
  // A map the rig made metric keeps its unit: a map without scale moves into it; else the
  // smaller map moves.
  const bool own_metric = map.is_metric(kf->map), other_metric = map.is_metric(*other);
  const bool own_moves = own_metric != other_metric
                             ? other_metric
                             : map.num_keyframes(kf->map) <= map.num_keyframes(*other);
  stats.moved = own_moves ? kf->map : *other;
  stats.into = own_moves ? *other : kf->map;
  const cubemap::Similarity3d into_from_moved =
      own_moves ? own_from_other : own_from_other.inverse();
  // 1. The moving map into the other's frame, rigidly (with its scale).
  MapCorrection move;
  for (const KeyframeNode& n : map.pose_graph(stats.moved)) {
    const cubemap::Similarity3d placed = cubemap::Similarity3d(n.cam_from_world) * into_from_moved;
    move.keyframes[n.id] = {n.cam_from_world, placed.rigid_pose(), placed.scale};
  }
  move.snapshot_newest = kNoKeyframe;  // the caller holds the map: nothing is added meanwhile
  stats.moved_keyframes = map.apply_correction(move);
  map.move_to_map(stats.moved, stats.into);

  // 2. Fusion at the seam: the keyframe's matched points of the other side replace its own;
  //    the other side's points are fused into its covisible keyframes.
  for (size_t i = 0; i < match.loop_points.size(); ++i)
    if (match.loop_points[i] != kNoMapPoint)
      stats.fused += map.fuse_observation(match.loop_points[i], match.keyframe, i);
  std::vector<KeyFrameId> own_side = map.best_covisible(match.keyframe, options.weld_neighbours);
  own_side.push_back(match.keyframe);
  for (KeyFrameId g : own_side)
    if (map.has_keyframe(g))
      stats.fused +=
          fuse_points_into(map, rig, g, match.loop_side_points, options.noise, options.fusion);
  std::vector<KeyFrameId> other_side =
      map.best_covisible(match.loop_keyframe, options.weld_neighbours);
  other_side.push_back(match.loop_keyframe);
  for (KeyFrameId g : own_side)
    if (map.has_keyframe(g)) map.update_connections(g);
  for (KeyFrameId g : other_side)
    if (map.has_keyframe(g)) map.update_connections(g);
  if (map.has_keyframe(match.keyframe) && map.has_keyframe(match.loop_keyframe))
    map.add_loop_edge(match.keyframe, match.loop_keyframe);

  // The welding window: both sides' neighbourhoods free, the other observers of their
  // points fixed (and the merged map's oldest keyframe, its gauge, never free).
  std::set<KeyFrameId> window;
  for (KeyFrameId g : own_side)
    if (map.has_keyframe(g)) window.insert(g);
  for (KeyFrameId g : other_side)
    if (map.has_keyframe(g)) window.insert(g);
  const std::vector<KeyFrameId> merged = map.keyframe_ids(stats.into);
  if (!merged.empty()) window.erase(merged.front());
  stats.weld_free.assign(window.begin(), window.end());
  stats.weld_fixed =
      map.observers_of(map.points_of(stats.weld_free), stats.weld_free, options.weld_max_fixed);
  if (!merged.empty() && std::find(stats.weld_fixed.begin(), stats.weld_fixed.end(),
                                   merged.front()) == stats.weld_fixed.end())
    stats.weld_fixed.push_back(merged.front());
  stats.seconds = lap_seconds(mark);
  return stats;
}

bool weld_merged_maps(Map& map, const Rig& rig, const MapMergeStats& merged,
                      const MapMergeOptions& options) {
  if (!merged.applied || merged.weld_free.empty() || merged.weld_fixed.empty()) return false;
  return bundle_adjust_map(map, rig, merged.weld_free, merged.weld_fixed, options.noise,
                           options.weld_bundle)
      .success;
}

}  // namespace cubemap_slam
