#include "cubemap_slam/map/covisibility_graph.h"

#include <algorithm>
#include <cstddef>

namespace cubemap_slam {

void update_connections(MapStore& store, KeyFrameId id, int min_shared) {
  KeyFrame& kf = store.keyframe(id);
  std::map<KeyFrameId, int> counts;
  for (MapPointId point : kf.points) {
    if (point == kNoMapPoint) continue;
    for (const auto& [other, keypoint] : store.point(point).observations)
      if (other != id) ++counts[other];
  }
  for (const auto& [neighbour, weight] : kf.covisibility)
    store.keyframe(neighbour).covisibility.erase(id);
  kf.covisibility.clear();
  KeyFrameId best = id;
  int best_weight = 0;
  for (const auto& [other, weight] : counts) {
    if (weight > best_weight) best = other, best_weight = weight;
    if (weight >= min_shared) kf.covisibility[other] = weight;
  }
  if (kf.covisibility.empty() && best_weight > 0) kf.covisibility[best] = best_weight;
  for (const auto& [neighbour, weight] : kf.covisibility)
    store.keyframe(neighbour).covisibility[id] = weight;
  if (kf.parent) return;
  // The best neighbour created earlier becomes the parent.
  KeyFrameId parent = id;
  int parent_weight = 0;
  for (const auto& [other, weight] : kf.covisibility)
    if (other < id && weight > parent_weight) parent = other, parent_weight = weight;
  if (parent != id) {
    kf.parent = parent;
    store.keyframe(parent).children.insert(id);
  }
}

std::vector<KeyFrameId> best_covisible_of(const MapStore& store, const std::vector<KeyFrameId>& kfs,
                                          size_t n) {
  std::vector<KeyFrameId> best;
  std::vector<std::pair<int, KeyFrameId>> ranked;
  for (KeyFrameId id : kfs) {
    const KeyFrame* kf = store.find_keyframe(id);
    if (!kf) continue;
    ranked.clear();
    for (const auto& [neighbour, weight] : kf->covisibility)
      ranked.emplace_back(-weight, neighbour);
    const auto end = ranked.begin() + static_cast<std::ptrdiff_t>(std::min(n, ranked.size()));
    std::partial_sort(ranked.begin(), end, ranked.end());
    for (auto r = ranked.begin(); r != end; ++r) best.push_back(r->second);
  }
  return best;
}

void add_loop_edge(MapStore& store, KeyFrameId a, KeyFrameId b) {
  if (a == b) return;
  KeyFrame& first = store.keyframe(a);
  store.keyframe(b).loop_edges.insert(a);
  first.loop_edges.insert(b);
}

void detach_keyframe(MapStore& store, KeyFrameId id) {
  KeyFrame& kf = store.keyframe(id);
  for (const auto& [neighbour, weight] : kf.covisibility)
    store.keyframe(neighbour).covisibility.erase(id);
  kf.covisibility.clear();
  for (KeyFrameId other : kf.loop_edges) store.keyframe(other).loop_edges.erase(id);
  kf.loop_edges.clear();
  // Spanning tree: children go to this keyframe's parent (or become roots).
  for (KeyFrameId child : kf.children) {
    store.keyframe(child).parent = kf.parent;
    if (kf.parent) store.keyframe(*kf.parent).children.insert(child);
  }
  kf.children.clear();
  if (kf.parent) store.keyframe(*kf.parent).children.erase(id);
  // The trajectory after a relocalization: keyframes relocalized against this one go on from
  // its parent; if this one was relocalized, the next keyframe made takes its link.
  std::optional<KeyFrameId> next;
  for (auto& [other_id, other] : store.keyframes()) {
    if (other.relocalized_against == id)
      other.relocalized_against =
          kf.parent && *kf.parent != other_id ? kf.parent : std::optional<KeyFrameId>();
    if (other_id > id && (!next || other_id < *next)) next = other_id;
  }
  if (kf.relocalized_against && next && !store.keyframe(*next).relocalized_against)
    store.keyframe(*next).relocalized_against = kf.relocalized_against;
}

std::vector<KeyframeNode> pose_graph_nodes(const MapStore& store, std::optional<MapId> map) {
  std::vector<KeyframeNode> nodes;
  nodes.reserve(store.keyframes().size());
  for (const auto& [id, kf] : store.keyframes()) {
    if (map && kf.map != *map) continue;
    nodes.push_back({id, kf.map, kf.cam_from_world, kf.parent, kf.covisibility, kf.loop_edges,
                     kf.relocalized_against, kf.timestamp});
  }
  std::sort(nodes.begin(), nodes.end(),
            [](const KeyframeNode& a, const KeyframeNode& b) { return a.id < b.id; });
  return nodes;
}

}  // namespace cubemap_slam
