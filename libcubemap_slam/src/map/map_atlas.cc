// The atlas members of Map: which map each keyframe belongs to, and the maps as wholes.
#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

#include "cubemap_slam/map/map.h"

namespace cubemap_slam {

std::vector<KeyframeNode> Map::pose_graph(MapId map) const {
  std::vector<KeyframeNode> nodes = pose_graph();
  nodes.erase(std::remove_if(nodes.begin(), nodes.end(),
                             [&](const KeyframeNode& n) { return n.map != map; }),
              nodes.end());
  return nodes;
}

bool Map::point_in_map_locked(const MapPoint& point, MapId map) const {
  // The reference keyframe (a point just made has no observation yet), else an observer.
  auto kf = keyframes_.find(point.reference);
  if (kf == keyframes_.end() && !point.observations.empty())
    kf = keyframes_.find(point.observations.begin()->first);
  return kf != keyframes_.end() && kf->second.map == map;
}

MapId Map::active_map() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return active_map_;
}

void Map::set_active_map(MapId map) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (map == active_map_) return;
  const bool held = std::any_of(keyframes_.begin(), keyframes_.end(),
                                [&](const auto& entry) { return entry.second.map == map; });
  if (!held) throw std::invalid_argument("no map " + std::to_string(map) + " with keyframes");
  active_map_ = map;
}

MapId Map::start_new_map() {
  const std::lock_guard<std::mutex> lock(mutex_);
  active_map_ = next_map_id_++;
  return active_map_;
}

std::optional<MapId> Map::map_of(KeyFrameId kf) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = keyframes_.find(kf); it != keyframes_.end()) return it->second.map;
  if (const auto it = retired_.find(kf); it != retired_.end()) return it->second.map;
  return std::nullopt;
}

std::vector<MapId> Map::map_ids() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::set<MapId> maps;
  for (const auto& [id, kf] : keyframes_) maps.insert(kf.map);
  return {maps.begin(), maps.end()};
}

std::vector<KeyFrameId> Map::keyframe_ids(MapId map) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<KeyFrameId> ids;
  for (const auto& [id, kf] : keyframes_)
    if (kf.map == map) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

size_t Map::num_keyframes(MapId map) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<size_t>(
      std::count_if(keyframes_.begin(), keyframes_.end(),
                    [&](const auto& entry) { return entry.second.map == map; }));
}

size_t Map::num_map_points(MapId map) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  size_t n = 0;
  for (const auto& [id, p] : points_) n += point_in_map_locked(p, map);
  return n;
}

std::vector<MapPointId> Map::map_point_ids(MapId map) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<MapPointId> ids;
  for (const auto& [id, p] : points_)
    if (point_in_map_locked(p, map)) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

void Map::remove_map(MapId map) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = points_.begin(); it != points_.end();)
    it = point_in_map_locked(it->second, map) ? points_.erase(it) : std::next(it);
  for (auto it = keyframes_.begin(); it != keyframes_.end();)
    it = it->second.map == map ? keyframes_.erase(it) : std::next(it);
  for (auto it = retired_.begin(); it != retired_.end();)
    it = it->second.map == map ? retired_.erase(it) : std::next(it);
}

void Map::move_to_map(MapId from, MapId into) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [id, kf] : keyframes_)
    if (kf.map == from) kf.map = into;
  for (auto& [id, retired] : retired_)
    if (retired.map == from) retired.map = into;
  if (active_map_ == from) active_map_ = into;
}

}  // namespace cubemap_slam
