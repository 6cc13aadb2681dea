#include "cubemap_slam/tracking/projection_search.h"

#include "cubemap_slam/features/best_match.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

namespace cubemap_slam {

size_t search_by_projection(Frame& frame, const cubemap::Rigid3d& cam_from_world, const Map& map,
                            const std::vector<MapPointId>& candidates, const Rig& rig,
                            const ProjectionSearchOptions& options,
                            std::vector<MapPointId>* in_view, const SeenDescriptors* seen) {
  if (!frame.features) return 0;
  const FrameFeatures& features = *frame.features;
  const std::unordered_set<MapPointId> held(frame.points.begin(), frame.points.end());
  std::unordered_map<size_t, int> taken;  // keypoint -> distance of its new match
  std::unordered_map<size_t, MapPointId> proposal;
  for (const TrackingPointView& point : map.tracking_views(candidates)) {
    if (held.count(point.id)) continue;
    const Eigen::Vector3d in_cam = cam_from_world * point.position;
    if (!(in_cam.norm() > 0.0)) continue;
    const Eigen::Vector3d bearing = in_cam.normalized();
    if (!rig.locate(bearing)) continue;  // not seen by any active face
    if (in_view) in_view->push_back(point.id);
    const int level =
        point.predicted_level(in_cam.norm(), options.level_scale_factor, options.num_levels);
    const double radius = options.radius_px * std::pow(options.level_scale_factor, level);
    const uint8_t* seen_descriptor = nullptr;
    if (seen) {
      const auto it = seen->find(point.id);
      if (it != seen->end()) seen_descriptor = it->second;
    }
    BestMatch m;
    for (size_t k :
         search_by_bearing(rig, features, bearing, radius, level - options.level_tolerance,
                           level + options.level_tolerance)) {
      if (frame.points[k] != kNoMapPoint) continue;
      int distance = hamming_distance(point.descriptor.data(), features.descriptor(k));
      if (seen_descriptor)
        distance = std::min(distance, hamming_distance(seen_descriptor, features.descriptor(k)));
      m.offer(distance, k);
    }
    if (!m.accepted(options.max_descriptor_distance, options.ratio)) continue;
    const size_t k = static_cast<size_t>(m.index);
    const auto it = taken.find(k);
    if (it != taken.end() && it->second <= m.best) continue;  // a closer point holds it
    taken[k] = m.best;
    proposal[k] = point.id;
  }
  for (const auto& [k, id] : proposal) frame.points[k] = id;
  return proposal.size();
}

void search_partners_by_projection(Frame& frame,
                                   const std::vector<cubemap::Rigid3d>& partner_from_cam,
                                   const Map& map, const std::vector<MapPointId>& candidates,
                                   const Rig& rig, const ProjectionSearchOptions& options,
                                   std::vector<MapPointId>* in_view) {
  const size_t partners = std::min(partner_from_cam.size(), frame.partner_features.size());
  frame.partner_points.assign(partners, {});
  for (size_t k = 0; k < partners; ++k) {
    if (!frame.partner_features[k]) continue;
    Frame seen(frame.index, frame.timestamp, frame.partner_features[k]->get());
    search_by_projection(seen, partner_from_cam[k] * *frame.cam_from_world, map, candidates, rig,
                         options, in_view);
    frame.partner_points[k] = std::move(seen.points);
  }
}

}  // namespace cubemap_slam
