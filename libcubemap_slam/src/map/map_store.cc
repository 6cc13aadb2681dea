#include "cubemap_slam/map/map_store.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cubemap_slam {

KeyFrameId MapStore::add_keyframe(KeyFrame kf) {
  kf.id = next_keyframe_id_++;
  kf.points.assign(kf.features ? kf.features->size() : 0, kNoMapPoint);
  const KeyFrameId id = kf.id;
  keyframes_.emplace(id, std::move(kf));
  return id;
}

MapPointId MapStore::add_point(const Eigen::Vector3d& position, KeyFrameId reference) {
  keyframe(reference);
  MapPoint p;
  p.id = next_point_id_++;
  p.position = position;
  p.reference = reference;
  const MapPointId id = p.id;
  points_.emplace(id, std::move(p));
  return id;
}

bool MapStore::can_link(MapPointId point, KeyFrameId kf, size_t keypoint) const {
  const KeyFrame* frame = find_keyframe(kf);
  const MapPoint* p = find_point(point);
  return frame && p && keypoint < frame->points.size() && frame->points[keypoint] == kNoMapPoint &&
         !p->observations.count(kf);
}

void MapStore::link(MapPointId point, KeyFrameId kf, size_t keypoint) {
  KeyFrame& frame = keyframe(kf);
  MapPoint& p = this->point(point);
  if (keypoint >= frame.points.size()) throw std::invalid_argument("keypoint index out of range");
  if (frame.points[keypoint] != kNoMapPoint)
    throw std::invalid_argument("keypoint already observes a point");
  if (p.observations.count(kf))
    throw std::invalid_argument("the point is already observed by this keyframe");
  frame.points[keypoint] = point;
  p.observations[kf] = keypoint;
  if (p.observations.size() == 1 && frame.features) {
    std::copy_n(frame.features->descriptor(keypoint), 32, p.descriptor.begin());
    p.level = frame.features->keypoints()[keypoint].level;
    p.face = frame.features->keypoints()[keypoint].face;
    p.level_distance = (p.position - frame.cam_from_world.inverse().translation).norm();
  }
}

void MapStore::unlink(MapPointId point, KeyFrameId kf) {
  MapPoint& p = this->point(point);
  const auto it = p.observations.find(kf);
  if (it == p.observations.end()) return;
  keyframe(kf).points[it->second] = kNoMapPoint;
  p.observations.erase(it);
  if (p.observations.empty()) points_.erase(point);
}

void MapStore::remove_point(MapPointId point) {
  const MapPoint& p = this->point(point);
  for (const auto& [kf, keypoint] : p.observations) keyframe(kf).points[keypoint] = kNoMapPoint;
  points_.erase(point);
}

void MapStore::merge_points(MapPointId keep, MapPointId drop) {
  if (keep == drop) return;
  MapPoint& kept = point(keep);
  const MapPoint dropped = point(drop);
  remove_point(drop);
  for (const auto& [kf, keypoint] : dropped.observations)
    if (!kept.observations.count(kf)) link(keep, kf, keypoint);
  kept.visible += dropped.visible;
  kept.found += dropped.found;
}

void MapStore::remove_keyframe(KeyFrameId id) {
  for (MapPointId point : std::vector<MapPointId>(keyframe(id).points))
    if (point != kNoMapPoint) unlink(point, id);
  // Points whose reference was this keyframe take one of their remaining observers.
  for (auto& [pid, p] : points_)
    if (p.reference == id && !p.observations.empty()) p.reference = p.observations.begin()->first;
  keyframes_.erase(id);
}

void MapStore::clear() {
  keyframes_.clear();
  points_.clear();
}

void MapStore::replace(KeyFrames keyframes, Points points, KeyFrameId next_keyframe_id,
                       MapPointId next_point_id) {
  keyframes_ = std::move(keyframes);
  points_ = std::move(points);
  next_keyframe_id_ = next_keyframe_id;
  next_point_id_ = next_point_id;
}

const KeyFrame& MapStore::keyframe(KeyFrameId kf) const {
  const auto it = keyframes_.find(kf);
  if (it == keyframes_.end()) throw std::invalid_argument("no keyframe " + std::to_string(kf));
  return it->second;
}

KeyFrame& MapStore::keyframe(KeyFrameId kf) {
  return const_cast<KeyFrame&>(static_cast<const MapStore&>(*this).keyframe(kf));
}

const MapPoint& MapStore::point(MapPointId point) const {
  const auto it = points_.find(point);
  if (it == points_.end()) throw std::invalid_argument("no map point " + std::to_string(point));
  return it->second;
}

MapPoint& MapStore::point(MapPointId point) {
  return const_cast<MapPoint&>(static_cast<const MapStore&>(*this).point(point));
}

const KeyFrame* MapStore::find_keyframe(KeyFrameId kf) const {
  const auto it = keyframes_.find(kf);
  return it == keyframes_.end() ? nullptr : &it->second;
}

const MapPoint* MapStore::find_point(MapPointId point) const {
  const auto it = points_.find(point);
  return it == points_.end() ? nullptr : &it->second;
}

}  // namespace cubemap_slam
