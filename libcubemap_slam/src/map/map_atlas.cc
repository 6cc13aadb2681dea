// The atlas members of Map: which map each keyframe belongs to, and the maps as wholes.
#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

#include "cubemap_slam/map/covisibility_graph.h"
#include "cubemap_slam/map/map.h"

namespace cubemap_slam {
namespace {

using Lock = std::lock_guard<std::mutex>;  // as in map.cc (one unity build may hold both)

}  // namespace

std::vector<KeyframeNode> Map::pose_graph(MapId map) const {
  const Lock lock(mutex_);
  return pose_graph_nodes(store_, map);
}

bool Map::point_in_map_locked(const MapPoint& point, MapId map) const {
  // The reference keyframe (a point just made has no observation yet), else an observer.
  const KeyFrame* kf = store_.find_keyframe(point.reference);
  if (!kf && !point.observations.empty())
    kf = store_.find_keyframe(point.observations.begin()->first);
  return kf && kf->map == map;
}

MapId Map::active_map() const {
  const Lock lock(mutex_);
  return active_map_;
}

void Map::set_active_map(MapId map) {
  const Lock lock(mutex_);
  if (map == active_map_) return;
  const auto& keyframes = store_.keyframes();
  const bool held = std::any_of(keyframes.begin(), keyframes.end(),
                                [&](const auto& entry) { return entry.second.map == map; });
  if (!held) throw std::invalid_argument("no map " + std::to_string(map) + " with keyframes");
  active_map_ = map;
}

MapId Map::start_new_map() {
  const Lock lock(mutex_);
  active_map_ = next_map_id_++;
  return active_map_;
}

std::optional<MapId> Map::map_of(KeyFrameId kf) const {
  const Lock lock(mutex_);
  if (const KeyFrame* k = store_.find_keyframe(kf)) return k->map;
  return log_.retired_map(kf);
}

std::vector<MapId> Map::map_ids() const {
  const Lock lock(mutex_);
  std::set<MapId> maps;
  for (const auto& [id, kf] : store_.keyframes()) maps.insert(kf.map);
  return {maps.begin(), maps.end()};
}

std::vector<KeyFrameId> Map::keyframe_ids(MapId map) const {
  const Lock lock(mutex_);
  std::vector<KeyFrameId> ids;
  for (const auto& [id, kf] : store_.keyframes())
    if (kf.map == map) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

size_t Map::num_keyframes(MapId map) const {
  const Lock lock(mutex_);
  const auto& keyframes = store_.keyframes();
  return static_cast<size_t>(
      std::count_if(keyframes.begin(), keyframes.end(),
                    [&](const auto& entry) { return entry.second.map == map; }));
}

size_t Map::num_base_keyframes(MapId map) const {
  const Lock lock(mutex_);
  const auto& keyframes = store_.keyframes();
  return static_cast<size_t>(std::count_if(keyframes.begin(), keyframes.end(), [&](const auto& e) {
    return e.second.map == map && e.second.camera == 0;
  }));
}

bool Map::is_metric(MapId map) const {
  const Lock lock(mutex_);
  const auto& keyframes = store_.keyframes();
  return std::any_of(keyframes.begin(), keyframes.end(), [&](const auto& entry) {
    return entry.second.map == map && entry.second.camera != 0;
  });
}

size_t Map::num_map_points(MapId map) const {
  const Lock lock(mutex_);
  size_t n = 0;
  for (const auto& [id, p] : store_.points()) n += point_in_map_locked(p, map);
  return n;
}

std::vector<MapPointId> Map::map_point_ids(MapId map) const {
  const Lock lock(mutex_);
  std::vector<MapPointId> ids;
  for (const auto& [id, p] : store_.points())
    if (point_in_map_locked(p, map)) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

void Map::remove_map(MapId map) {
  const Lock lock(mutex_);
  auto& points = store_.points();
  for (auto it = points.begin(); it != points.end();)
    it = point_in_map_locked(it->second, map) ? points.erase(it) : std::next(it);
  auto& keyframes = store_.keyframes();
  for (auto it = keyframes.begin(); it != keyframes.end();)
    it = it->second.map == map ? keyframes.erase(it) : std::next(it);
  log_.forget_map(map);
}

void Map::move_to_map(MapId from, MapId into) {
  const Lock lock(mutex_);
  for (auto& [id, kf] : store_.keyframes())
    if (kf.map == from) kf.map = into;
  log_.move_map(from, into);
  if (active_map_ == from) active_map_ = into;
}

}  // namespace cubemap_slam
