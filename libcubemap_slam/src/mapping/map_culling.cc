#include "cubemap_slam/mapping/map_culling.h"

#include <cmath>

#include "cubemap_slam/optim/pose_optimization.h"

namespace cubemap_slam {

size_t cull_recent_points(Map& map, std::vector<RecentPoint>& recent, uint64_t keyframes_processed,
                          const PointCullingOptions& options) {
  size_t removed = 0;
  std::vector<RecentPoint> kept;
  for (const RecentPoint& r : recent) {
    const auto point = map.map_point(r.id);
    if (!point) continue;  // gone already (fused or culled elsewhere)
    const uint64_t age = keyframes_processed - r.created_at;
    const double found_ratio = static_cast<double>(point->found) / point->visible;
    if (found_ratio < options.min_found_ratio ||
        (age >= options.observation_grace &&
         point->observations.size() < options.min_observations)) {
      map.remove_map_point(r.id);
      ++removed;
    } else if (age < options.watch_keyframes) {
      kept.push_back(r);
    }
  }
  recent = std::move(kept);
  return removed;
}

size_t remove_outlier_observations(Map& map, const Rig& rig, const std::vector<KeyFrameId>& kfs,
                                   ResidualMetric metric, const FeatureNoise& noise, double chi2) {
  size_t removed = 0;
  for (KeyFrameId id : kfs) {
    const auto kf = map.keyframe(id);
    if (!kf || !kf->features) continue;
    const auto positions = map.positions(linked_points(kf->points));
    for (size_t i = 0; i < kf->points.size(); ++i) {
      const auto it = positions.find(kf->points[i]);
      if (it == positions.end()) continue;
      const PointObservation o{it->second, face_observation(rig, *kf->features, i, noise),
                               std::nullopt};
      const double e = whitened_squared_error(metric, kf->cam_from_world, o);
      if (std::isfinite(e) && e <= chi2) continue;
      map.erase_observation(it->first, id);
      ++removed;
      const auto left = map.map_point(it->first);
      if (left && left->observations.size() < 2) map.remove_map_point(it->first);
    }
  }
  return removed;
}

std::vector<KeyFrameId> cull_redundant_keyframes(Map& map,
                                                 const std::vector<KeyFrameId>& candidates,
                                                 const KeyframeCullingOptions& options) {
  std::vector<KeyFrameId> removed;
  for (KeyFrameId id : candidates) {
    if (map.has_loop_edges(id)) continue;  // loop ends stay
    if (map.share_observed_elsewhere(id, options.min_observers) < options.redundancy) continue;
    // So does each map's first keyframe (the root of its spanning tree, its gauge).
    const auto k = map.keyframe(id);
    if (!k || !k->parent) continue;
    map.remove_keyframe(id);
    removed.push_back(id);
    // A base's partner cameras' keyframes go with it.
    removed.insert(removed.end(), k->rig_partners.begin(), k->rig_partners.end());
  }
  return removed;
}

}  // namespace cubemap_slam
