#include "cubemap_slam/map/map.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cubemap_slam {

KeyFrame& Map::keyframe_locked(KeyFrameId kf) {
  const auto it = keyframes_.find(kf);
  if (it == keyframes_.end()) throw std::invalid_argument("no keyframe " + std::to_string(kf));
  return it->second;
}

MapPoint& Map::point_locked(MapPointId point) {
  const auto it = points_.find(point);
  if (it == points_.end()) throw std::invalid_argument("no map point " + std::to_string(point));
  return it->second;
}

KeyFrameId Map::add_keyframe(uint64_t frame_index, double timestamp,
                             const cubemap::Rigid3d& cam_from_world,
                             std::shared_ptr<const FrameFeatures> features) {
  const std::lock_guard<std::mutex> lock(mutex_);
  KeyFrame kf;
  kf.id = next_keyframe_id_++;
  kf.frame_index = frame_index;
  kf.timestamp = timestamp;
  kf.cam_from_world = cam_from_world;
  kf.points.assign(features ? features->size() : 0, kNoMapPoint);
  kf.features = std::move(features);
  const KeyFrameId id = kf.id;
  keyframes_.emplace(id, std::move(kf));
  return id;
}

MapPointId Map::add_map_point(const Eigen::Vector3d& position, KeyFrameId reference) {
  const std::lock_guard<std::mutex> lock(mutex_);
  keyframe_locked(reference);
  MapPoint point;
  point.id = next_point_id_++;
  point.position = position;
  point.reference = reference;
  const MapPointId id = point.id;
  points_.emplace(id, std::move(point));
  return id;
}

void Map::add_observation(MapPointId point, KeyFrameId kf, size_t keypoint) {
  const std::lock_guard<std::mutex> lock(mutex_);
  KeyFrame& frame = keyframe_locked(kf);
  MapPoint& p = point_locked(point);
  if (keypoint >= frame.points.size()) throw std::invalid_argument("keypoint index out of range");
  if (frame.points[keypoint] != kNoMapPoint)
    throw std::invalid_argument("keypoint already observes a point");
  if (p.observations.count(kf))
    throw std::invalid_argument("the point is already observed by this keyframe");
  frame.points[keypoint] = point;
  p.observations[kf] = keypoint;
  if (p.observations.size() == 1 && frame.features) {
    std::copy_n(frame.features->descriptor(keypoint), 32, p.descriptor.begin());
  }
}

void Map::erase_observation_locked(MapPointId point, KeyFrameId kf) {
  MapPoint& p = point_locked(point);
  const auto it = p.observations.find(kf);
  if (it == p.observations.end()) return;
  keyframe_locked(kf).points[it->second] = kNoMapPoint;
  p.observations.erase(it);
  if (p.observations.empty()) points_.erase(point);
}

void Map::erase_observation(MapPointId point, KeyFrameId kf) {
  const std::lock_guard<std::mutex> lock(mutex_);
  erase_observation_locked(point, kf);
}

void Map::remove_map_point_locked(MapPointId point) {
  MapPoint& p = point_locked(point);
  for (const auto& [kf, keypoint] : p.observations)
    keyframe_locked(kf).points[keypoint] = kNoMapPoint;
  points_.erase(point);
}

void Map::remove_map_point(MapPointId point) {
  const std::lock_guard<std::mutex> lock(mutex_);
  remove_map_point_locked(point);
}

void Map::remove_keyframe(KeyFrameId id) {
  const std::lock_guard<std::mutex> lock(mutex_);
  KeyFrame& kf = keyframe_locked(id);
  for (MapPointId point : std::vector<MapPointId>(kf.points)) {
    if (point != kNoMapPoint) erase_observation_locked(point, id);
  }
  for (const auto& [neighbour, weight] : kf.covisibility)
    keyframe_locked(neighbour).covisibility.erase(id);
  // Spanning tree: children go to this keyframe's parent (or become roots).
  for (KeyFrameId child : kf.children) {
    KeyFrame& c = keyframe_locked(child);
    c.parent = kf.parent;
    if (kf.parent) keyframe_locked(*kf.parent).children.insert(child);
  }
  if (kf.parent) keyframe_locked(*kf.parent).children.erase(id);
  // Points whose reference was this keyframe take one of their remaining observers.
  for (auto& [pid, p] : points_) {
    if (p.reference == id && !p.observations.empty()) p.reference = p.observations.begin()->first;
  }
  keyframes_.erase(id);
}

void Map::update_connections(KeyFrameId id, int min_shared) {
  const std::lock_guard<std::mutex> lock(mutex_);
  KeyFrame& kf = keyframe_locked(id);
  std::map<KeyFrameId, int> counts;
  for (MapPointId point : kf.points) {
    if (point == kNoMapPoint) continue;
    for (const auto& [other, keypoint] : point_locked(point).observations) {
      if (other != id) ++counts[other];
    }
  }
  for (const auto& [neighbour, weight] : kf.covisibility)
    keyframe_locked(neighbour).covisibility.erase(id);
  kf.covisibility.clear();
  KeyFrameId best = id;
  int best_weight = 0;
  for (const auto& [other, weight] : counts) {
    if (weight > best_weight) best = other, best_weight = weight;
    if (weight >= min_shared) kf.covisibility[other] = weight;
  }
  if (kf.covisibility.empty() && best_weight > 0) kf.covisibility[best] = best_weight;
  for (const auto& [neighbour, weight] : kf.covisibility)
    keyframe_locked(neighbour).covisibility[id] = weight;
  if (!kf.parent) {
    // The best neighbour created earlier becomes the parent.
    KeyFrameId parent = id;
    int parent_weight = 0;
    for (const auto& [other, weight] : kf.covisibility) {
      if (other < id && weight > parent_weight) parent = other, parent_weight = weight;
    }
    if (parent != id) {
      kf.parent = parent;
      keyframe_locked(parent).children.insert(id);
    }
  }
}

std::vector<KeyFrameId> Map::best_covisible(KeyFrameId id, size_t n) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end()) return {};
  std::vector<std::pair<int, KeyFrameId>> ranked;
  for (const auto& [neighbour, weight] : it->second.covisibility)
    ranked.emplace_back(-weight, neighbour);
  std::sort(ranked.begin(), ranked.end());
  std::vector<KeyFrameId> best;
  for (size_t i = 0; i < ranked.size() && i < n; ++i) best.push_back(ranked[i].second);
  return best;
}

std::optional<KeyFrame> Map::keyframe(KeyFrameId id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end()) return std::nullopt;
  return it->second;
}

std::optional<MapPoint> Map::map_point(MapPointId id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = points_.find(id);
  if (it == points_.end()) return std::nullopt;
  return it->second;
}

void Map::set_keyframe_pose(KeyFrameId id, const cubemap::Rigid3d& cam_from_world) {
  const std::lock_guard<std::mutex> lock(mutex_);
  keyframe_locked(id).cam_from_world = cam_from_world;
}

void Map::set_map_point_position(MapPointId id, const Eigen::Vector3d& position) {
  const std::lock_guard<std::mutex> lock(mutex_);
  point_locked(id).position = position;
}

std::vector<KeyFrameId> Map::keyframe_ids() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<KeyFrameId> ids;
  for (const auto& [id, kf] : keyframes_) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<MapPointId> Map::map_point_ids() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<MapPointId> ids;
  for (const auto& [id, p] : points_) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

size_t Map::num_keyframes() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return keyframes_.size();
}

size_t Map::num_map_points() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return points_.size();
}

}  // namespace cubemap_slam
