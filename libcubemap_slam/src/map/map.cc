#include "cubemap_slam/map/map.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace cubemap_slam {
namespace {

/// The distinct ids of `ids`, ascending: a bitmap over their range where that is small
/// against their number (a local map's points, listed once per observing keyframe), a sort
/// otherwise.
std::vector<uint64_t> distinct_ascending(std::vector<uint64_t> ids) {
  if (ids.empty()) return ids;
  const auto [lo, hi] = std::minmax_element(ids.begin(), ids.end());
  const uint64_t first = *lo;
  const uint64_t words = (*hi - first) / 64 + 1;
  if (words > 4 * ids.size()) {
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    return ids;
  }
  std::vector<uint64_t> bits(words, 0);
  for (uint64_t id : ids) bits[(id - first) / 64] |= uint64_t{1} << ((id - first) % 64);
  ids.clear();
  for (uint64_t w = 0; w < words; ++w)
    for (uint64_t b = bits[w]; b != 0; b &= b - 1)
      ids.push_back(first + 64 * w + static_cast<uint64_t>(__builtin_ctzll(b)));
  return ids;
}

}  // namespace

int TrackingPointView::predicted_level(double distance, double scale_factor, int num_levels) const {
  if (!(distance > 0.0) || !(level_distance > 0.0)) return level;
  const double shift = std::log(level_distance / distance) / std::log(scale_factor);
  return std::clamp(level + static_cast<int>(std::lround(shift)), 0, num_levels - 1);
}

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
  kf.map = active_map_;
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
  add_observation_locked(point, kf, keypoint);
}

bool Map::try_add_observation(MapPointId point, KeyFrameId kf, size_t keypoint) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto frame = keyframes_.find(kf);
  const auto p = points_.find(point);
  if (frame == keyframes_.end() || p == points_.end() || keypoint >= frame->second.points.size() ||
      frame->second.points[keypoint] != kNoMapPoint || p->second.observations.count(kf)) {
    return false;
  }
  add_observation_locked(point, kf, keypoint);
  return true;
}

void Map::add_observation_locked(MapPointId point, KeyFrameId kf, size_t keypoint) {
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
    p.level = frame.features->keypoints()[keypoint].level;
    p.face = frame.features->keypoints()[keypoint].face;
    p.level_distance = (p.position - frame.cam_from_world.inverse().translation).norm();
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
  for (KeyFrameId other : kf.loop_edges) keyframe_locked(other).loop_edges.erase(id);
  // Spanning tree: children go to this keyframe's parent (or become roots).
  for (KeyFrameId child : kf.children) {
    KeyFrame& c = keyframe_locked(child);
    c.parent = kf.parent;
    if (kf.parent) keyframe_locked(*kf.parent).children.insert(child);
  }
  if (kf.parent) keyframe_locked(*kf.parent).children.erase(id);
  // The trajectory after a relocalization: keyframes relocalized against this one go on from
  // its parent; if this one was relocalized, the next keyframe made takes its link.
  std::optional<KeyFrameId> next;
  for (auto& [other_id, other] : keyframes_) {
    if (other.relocalized_against == id)
      other.relocalized_against =
          kf.parent && *kf.parent != other_id ? kf.parent : std::optional<KeyFrameId>();
    if (other_id > id && (!next || other_id < *next)) next = other_id;
  }
  if (kf.relocalized_against && next && !keyframe_locked(*next).relocalized_against)
    keyframe_locked(*next).relocalized_against = kf.relocalized_against;
  RetiredKeyFrame retired;
  retired.map = kf.map;
  retired.parent = kf.parent;
  retired.cam_from_parent =
      kf.parent ? kf.cam_from_world * keyframe_locked(*kf.parent).cam_from_world.inverse()
                : kf.cam_from_world;
  retired.scale = kf.scale;
  retired.parent_scale = kf.parent ? keyframe_locked(*kf.parent).scale : 1.0;
  retired_[id] = retired;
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
  return best_covisible_of({id}, n);
}

std::vector<KeyFrameId> Map::best_covisible_of(const std::vector<KeyFrameId>& kfs, size_t n) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<KeyFrameId> best;
  std::vector<std::pair<int, KeyFrameId>> ranked;
  for (KeyFrameId id : kfs) {
    const auto it = keyframes_.find(id);
    if (it == keyframes_.end()) continue;
    ranked.clear();
    for (const auto& [neighbour, weight] : it->second.covisibility)
      ranked.emplace_back(-weight, neighbour);
    const auto end = ranked.begin() + static_cast<std::ptrdiff_t>(std::min(n, ranked.size()));
    std::partial_sort(ranked.begin(), end, ranked.end());
    for (auto r = ranked.begin(); r != end; ++r) best.push_back(r->second);
  }
  return best;
}

std::optional<KeyFrame> Map::keyframe(KeyFrameId id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end()) return std::nullopt;
  return it->second;
}

bool Map::has_keyframe(KeyFrameId id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return keyframes_.count(id) > 0;
}

void Map::clear() {
  const std::lock_guard<std::mutex> lock(mutex_);
  keyframes_.clear();
  points_.clear();
  retired_.clear();
  active_map_ = next_map_id_++;  // a map cleared is gone: what comes next is a new one
  ++epoch_;
}

MapContents Map::contents() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  MapContents out;
  out.next_keyframe_id = next_keyframe_id_;
  out.next_point_id = next_point_id_;
  out.active_map = active_map_;
  out.keyframes.reserve(keyframes_.size());
  for (const auto& [id, kf] : keyframes_) out.keyframes.push_back(kf);
  out.points.reserve(points_.size());
  for (const auto& [id, p] : points_) out.points.push_back(p);
  std::sort(out.keyframes.begin(), out.keyframes.end(),
            [](const KeyFrame& a, const KeyFrame& b) { return a.id < b.id; });
  std::sort(out.points.begin(), out.points.end(),
            [](const MapPoint& a, const MapPoint& b) { return a.id < b.id; });
  return out;
}

void Map::check_contents(const MapContents& contents) {
  auto fail = [](const std::string& problem) { throw std::invalid_argument(problem); };
  const auto keyframe_name = [](KeyFrameId id) { return "keyframe " + std::to_string(id); };
  // Per keyframe: its index, and which keypoints a point observes already.
  std::unordered_map<KeyFrameId, size_t> index;
  std::vector<std::vector<char>> taken(contents.keyframes.size());
  for (size_t i = 0; i < contents.keyframes.size(); ++i) {
    const KeyFrame& kf = contents.keyframes[i];
    if (kf.id >= contents.next_keyframe_id)
      fail(keyframe_name(kf.id) + " is at or past the next keyframe id");
    if (!index.emplace(kf.id, i).second) fail(keyframe_name(kf.id) + " is listed twice");
    taken[i].assign(kf.features ? kf.features->size() : 0, 0);
  }
  // Links stay inside a keyframe's own map of the atlas.
  const auto known = [&](KeyFrameId id, MapId map) {
    const auto it = index.find(id);
    return it != index.end() && contents.keyframes[it->second].map == map;
  };
  for (const KeyFrame& kf : contents.keyframes) {
    if (kf.parent && (*kf.parent == kf.id || !known(*kf.parent, kf.map)))
      fail(keyframe_name(kf.id) + ": its parent " + std::to_string(*kf.parent) +
           " is not in its map");
    for (const auto& [other, weight] : kf.covisibility)
      if (other == kf.id || !known(other, kf.map) || weight <= 0)
        fail(keyframe_name(kf.id) + ": covisibility with " + std::to_string(other) +
             " is not valid");
    for (KeyFrameId other : kf.loop_edges)
      if (other == kf.id || !known(other, kf.map))
        fail(keyframe_name(kf.id) + ": its loop edge to " + std::to_string(other) +
             " is not in its map");
    if (kf.relocalized_against &&
        (*kf.relocalized_against == kf.id || !known(*kf.relocalized_against, kf.map)))
      fail(keyframe_name(kf.id) + ": the keyframe it was relocalized against, " +
           std::to_string(*kf.relocalized_against) + ", is not in its map");
  }
  std::unordered_set<MapPointId> seen;
  for (const MapPoint& p : contents.points) {
    const auto name = [&] { return "map point " + std::to_string(p.id); };
    if (p.id >= contents.next_point_id) fail(name() + " is at or past the next point id");
    if (!seen.insert(p.id).second) fail(name() + " is listed twice");
    const auto reference = index.find(p.reference);
    if (reference == index.end()) fail(name() + ": its reference keyframe is not in the map");
    const MapId map = contents.keyframes[reference->second].map;
    if (p.observations.empty()) fail(name() + " has no observation");
    for (const auto& [kf_id, keypoint] : p.observations) {
      const auto it = index.find(kf_id);
      if (it == index.end())
        fail(name() + ": observed by keyframe " + std::to_string(kf_id) + ", not in the map");
      if (contents.keyframes[it->second].map != map)
        fail(name() + ": observed by keyframe " + std::to_string(kf_id) + " of another map");
      std::vector<char>& slots = taken[it->second];
      if (keypoint >= slots.size())
        fail(name() + ": keypoint " + std::to_string(keypoint) + " of keyframe " +
             std::to_string(kf_id) + " is out of range");
      if (slots[keypoint])
        fail(name() + ": keypoint " + std::to_string(keypoint) + " of keyframe " +
             std::to_string(kf_id) + " already observes a point");
      slots[keypoint] = 1;
    }
  }
}

void Map::restore(MapContents contents) {
  check_contents(contents);
  std::unordered_map<KeyFrameId, KeyFrame> keyframes;
  keyframes.reserve(contents.keyframes.size());
  for (KeyFrame& kf : contents.keyframes) {
    kf.points.assign(kf.features ? kf.features->size() : 0, kNoMapPoint);
    kf.children.clear();
    const KeyFrameId id = kf.id;
    keyframes.emplace(id, std::move(kf));
  }
  for (auto& [id, kf] : keyframes)
    if (kf.parent) keyframes.at(*kf.parent).children.insert(id);
  std::unordered_map<MapPointId, MapPoint> points;
  points.reserve(contents.points.size());
  for (MapPoint& p : contents.points) {
    for (const auto& [kf_id, keypoint] : p.observations)
      keyframes.at(kf_id).points[keypoint] = p.id;
    const MapPointId id = p.id;
    points.emplace(id, std::move(p));
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  keyframes_ = std::move(keyframes);
  points_ = std::move(points);
  retired_.clear();
  next_keyframe_id_ = contents.next_keyframe_id;
  next_point_id_ = contents.next_point_id;
  active_map_ = contents.active_map;
  next_map_id_ = active_map_ + 1;
  for (const auto& [id, kf] : keyframes_) next_map_id_ = std::max(next_map_id_, kf.map + 1);
  ++epoch_;
}

uint64_t Map::epoch() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return epoch_;
}

uint64_t Map::corrections() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return corrections_;
}

void Map::add_loop_edge(KeyFrameId a, KeyFrameId b) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (a == b) return;
  keyframe_locked(a).loop_edges.insert(b);
  keyframe_locked(b).loop_edges.insert(a);
}

bool Map::has_loop_edges(KeyFrameId kf) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = keyframes_.find(kf);
  return it != keyframes_.end() && !it->second.loop_edges.empty();
}

std::vector<KeyframeNode> Map::pose_graph() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<KeyframeNode> nodes;
  nodes.reserve(keyframes_.size());
  for (const auto& [id, kf] : keyframes_)
    nodes.push_back({id, kf.map, kf.cam_from_world, kf.parent, kf.covisibility, kf.loop_edges,
                     kf.relocalized_against});
  std::sort(nodes.begin(), nodes.end(),
            [](const KeyframeNode& a, const KeyframeNode& b) { return a.id < b.id; });
  return nodes;
}

std::shared_lock<MapUpdateGate> Map::hold_steady() const {
  return std::shared_lock<MapUpdateGate>(update_gate_);
}

std::unique_lock<MapUpdateGate> Map::hold_for_update() const {
  return std::unique_lock<MapUpdateGate>(update_gate_);
}

size_t Map::apply_correction(const MapCorrection& c) {
  const std::lock_guard<std::mutex> lock(mutex_);
  // 1. Every keyframe's move, from the poses as they are now.
  std::unordered_map<KeyFrameId, KeyframeMove> moves;
  for (const auto& [id, move] : c.keyframes)
    if (keyframes_.count(id)) moves.emplace(id, move);
  const auto follow = [&](const KeyFrame& kf, const KeyframeMove& anchor,
                          const cubemap::Rigid3d& anchor_before) {
    // Keep the pose relative to the anchor, its translation scaled as the anchor's frame.
    const cubemap::Rigid3d relative = kf.cam_from_world * anchor_before.inverse();
    return KeyframeMove{kf.cam_from_world, place_relative(relative, anchor.scale, anchor.after),
                        anchor.scale};
  };
  if (c.snapshot_newest != kNoKeyframe) {
    std::vector<KeyFrameId> newer;
    for (const auto& [id, kf] : keyframes_)
      if (id > c.snapshot_newest && !moves.count(id)) newer.push_back(id);
    std::sort(newer.begin(), newer.end());  // parents are older: they resolve first
    for (KeyFrameId id : newer) {
      const KeyFrame& kf = keyframes_.at(id);
      std::optional<KeyFrameId> anchor = kf.parent;
      for (size_t hops = 0; anchor && !moves.count(*anchor) && hops < keyframes_.size(); ++hops)
        anchor = keyframes_.count(*anchor) ? keyframes_.at(*anchor).parent : std::nullopt;
      if (!anchor || !moves.count(*anchor)) {
        std::map<KeyFrameId, int> shared;
        for (MapPointId p : kf.points) {
          if (p == kNoMapPoint) continue;
          for (const auto& [other, keypoint] : points_.at(p).observations)
            if (other != id && moves.count(other)) ++shared[other];
        }
        anchor.reset();
        int best = 0;
        for (const auto& [other, n] : shared)
          if (n > best) best = n, anchor = other;
      }
      if (!anchor) continue;
      // Poses are still as they are now (they are set in step 3).
      moves.emplace(id, follow(kf, moves.at(*anchor), keyframes_.at(*anchor).cam_from_world));
    }
  }
  // 2. Points.
  for (auto& [pid, point] : points_) {
    if (const auto it = c.points.find(pid); it != c.points.end()) {
      point.position = it->second;
      continue;
    }
    if (!c.move_other_points) continue;
    auto move = moves.find(point.reference);
    for (auto o = point.observations.begin(); move == moves.end() && o != point.observations.end();
         ++o)
      move = moves.find(o->first);
    if (move == moves.end()) continue;
    const KeyframeMove& m = move->second;
    point.position = m.after.inverse() * (Eigen::Vector3d(m.before * point.position) / m.scale);
  }
  // 3. Keyframes.
  for (const auto& [id, move] : moves) {
    KeyFrame& kf = keyframes_.at(id);
    kf.cam_from_world = move.after;
    kf.scale *= move.scale;
  }
  ++corrections_;
  return moves.size();
}

std::optional<MapPoint> Map::map_point(MapPointId id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = points_.find(id);
  if (it == points_.end()) return std::nullopt;
  return it->second;
}

std::optional<KeyframePlacement> Map::keyframe_placement_locked(KeyFrameId id) const {
  // The chain of removed keyframes up to a live one (or a removed root).
  std::vector<const RetiredKeyFrame*> chain;
  for (size_t hops = 0; hops <= retired_.size(); ++hops) {
    const auto live = keyframes_.find(id);
    if (live != keyframes_.end())
      return resolve_chain(chain, {live->second.cam_from_world, live->second.scale});
    const auto gone = retired_.find(id);
    if (gone == retired_.end()) return std::nullopt;
    if (!gone->second.parent)  // a removed root: its cam_from_parent is cam_from_world
      return resolve_chain(chain, {gone->second.cam_from_parent, gone->second.scale});
    chain.push_back(&gone->second);
    id = *gone->second.parent;
  }
  return std::nullopt;  // unreachable: parents are older, the chain ends
}

KeyframePlacement Map::resolve_chain(const std::vector<const RetiredKeyFrame*>& chain,
                                     KeyframePlacement placement) {
  // From the end that is placed back to the keyframe asked for: each removed keyframe keeps
  // its pose relative to its parent, the translation shrunk as the parent's frame since.
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const double change = placement.scale / (*it)->parent_scale;
    placement.cam_from_world =
        place_relative((*it)->cam_from_parent, change, placement.cam_from_world);
    placement.scale = (*it)->scale * change;
  }
  return placement;
}

std::optional<cubemap::Rigid3d> Map::keyframe_pose(KeyFrameId id) const {
  const auto placement = keyframe_placement(id);
  if (!placement) return std::nullopt;
  return placement->cam_from_world;
}

std::optional<KeyframePlacement> Map::keyframe_placement(KeyFrameId id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return keyframe_placement_locked(id);
}

KeyFrameId Map::add_keyframe_with_points(uint64_t frame_index, double timestamp,
                                         const cubemap::Rigid3d& cam_from_world,
                                         std::shared_ptr<const FrameFeatures> features,
                                         const std::vector<MapPointId>& points,
                                         std::optional<KeyFrameId> relocalized_against) {
  const KeyFrameId id = add_keyframe(frame_index, timestamp, cam_from_world, std::move(features));
  const std::lock_guard<std::mutex> lock(mutex_);
  KeyFrame& kf = keyframes_.at(id);
  if (relocalized_against && keyframes_.count(*relocalized_against))
    kf.relocalized_against = relocalized_against;
  const size_t n = std::min(points.size(), kf.points.size());
  for (size_t i = 0; i < n; ++i) {
    const auto it = points_.find(points[i]);
    if (it == points_.end() || it->second.observations.count(id)) continue;
    add_observation_locked(points[i], id, i);
  }
  return id;
}

void Map::merge_map_points(MapPointId keep, MapPointId drop) {
  const std::lock_guard<std::mutex> lock(mutex_);
  merge_map_points_locked(keep, drop);
}

bool Map::fuse_observation(MapPointId point, KeyFrameId kf, size_t keypoint) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto frame = keyframes_.find(kf);
  const auto p = points_.find(point);
  if (frame == keyframes_.end() || p == points_.end() || keypoint >= frame->second.points.size())
    return false;
  const MapPointId existing = frame->second.points[keypoint];
  if (existing == point) return false;
  if (existing == kNoMapPoint) {
    if (p->second.observations.count(kf)) return false;
    add_observation_locked(point, kf, keypoint);
    return true;
  }
  if (points_.at(existing).observations.size() >= p->second.observations.size())
    merge_map_points_locked(existing, point);
  else
    merge_map_points_locked(point, existing);
  return true;
}

void Map::merge_map_points_locked(MapPointId keep, MapPointId drop) {
  if (keep == drop) return;
  MapPoint& kept = point_locked(keep);
  const MapPoint dropped = point_locked(drop);
  remove_map_point_locked(drop);
  for (const auto& [kf, keypoint] : dropped.observations) {
    if (!kept.observations.count(kf)) add_observation_locked(keep, kf, keypoint);
  }
  kept.visible += dropped.visible;
  kept.found += dropped.found;
}

void Map::add_tracking_counts(const std::vector<MapPointId>& visible,
                              const std::vector<MapPointId>& found) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (MapPointId id : visible) {
    const auto it = points_.find(id);
    if (it != points_.end()) ++it->second.visible;
  }
  for (MapPointId id : found) {
    const auto it = points_.find(id);
    if (it != points_.end()) ++it->second.found;
  }
}

std::vector<TrackingPointView> Map::tracking_views(const std::vector<MapPointId>& ids) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<TrackingPointView> views;
  views.reserve(ids.size());
  for (MapPointId id : ids) {
    const auto it = points_.find(id);
    if (it == points_.end()) continue;
    views.push_back({id, it->second.position, it->second.descriptor, it->second.level,
                     it->second.level_distance});
  }
  return views;
}

std::vector<char> linked_mask(const std::vector<MapPointId>& per_keypoint) {
  std::vector<char> mask(per_keypoint.size(), 0);
  for (size_t i = 0; i < per_keypoint.size(); ++i) mask[i] = per_keypoint[i] != kNoMapPoint;
  return mask;
}

cubemap::Rigid3d place_relative(cubemap::Rigid3d cam_from_keyframe, double shrink,
                                const cubemap::Rigid3d& keyframe_cam_from_world) {
  cam_from_keyframe.translation /= shrink;
  return cam_from_keyframe * keyframe_cam_from_world;
}

cubemap::Rigid3d KeyframePlacement::place(const cubemap::Rigid3d& cam_from_keyframe,
                                          double scale_then) const {
  return place_relative(cam_from_keyframe, scale / scale_then, cam_from_world);
}

std::vector<MapPointId> linked_points(const std::vector<MapPointId>& per_keypoint) {
  std::vector<MapPointId> ids;
  for (MapPointId p : per_keypoint)
    if (p != kNoMapPoint) ids.push_back(p);
  return ids;
}

std::unordered_map<MapPointId, Eigen::Vector3d> Map::positions(
    const std::vector<MapPointId>& points) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::unordered_map<MapPointId, Eigen::Vector3d> found;
  for (MapPointId id : points) {
    const auto it = points_.find(id);
    if (it != points_.end()) found.emplace(id, it->second.position);
  }
  return found;
}

std::vector<MapPointId> Map::points_of(const std::vector<KeyFrameId>& kfs) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<MapPointId> ids;
  for (KeyFrameId kf : kfs) {
    const auto it = keyframes_.find(kf);
    if (it == keyframes_.end()) continue;
    for (MapPointId p : it->second.points)
      if (p != kNoMapPoint) ids.push_back(p);
  }
  return distinct_ascending(std::move(ids));
}

double Map::share_observed_elsewhere(KeyFrameId id, int min_observers) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end() || !it->second.features) return 0.0;
  const KeyFrame& kf = it->second;
  size_t total = 0, redundant = 0;
  for (size_t i = 0; i < kf.points.size(); ++i) {
    if (kf.points[i] == kNoMapPoint) continue;
    ++total;
    const int level = kf.features->keypoints()[i].level;
    int observers = 0;
    for (const auto& [other, keypoint] : points_.at(kf.points[i]).observations) {
      if (other == id) continue;
      const KeyFrame& o = keyframes_.at(other);
      if (o.features && o.features->keypoints()[keypoint].level <= level + 1) ++observers;
    }
    if (observers >= min_observers) ++redundant;
  }
  return total ? static_cast<double>(redundant) / total : 0.0;
}

size_t Map::num_points_with_observations(KeyFrameId id, size_t min_observations) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end()) return 0;
  size_t n = 0;
  for (MapPointId p : it->second.points)
    if (p != kNoMapPoint && points_.at(p).observations.size() >= min_observations) ++n;
  return n;
}

std::map<KeyFrameId, int> Map::observation_counts(const std::vector<MapPointId>& points) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<KeyFrameId> observers;
  for (MapPointId p : points) {
    const auto it = points_.find(p);
    if (it == points_.end()) continue;
    for (const auto& [kf, keypoint] : it->second.observations) observers.push_back(kf);
  }
  std::sort(observers.begin(), observers.end());
  std::map<KeyFrameId, int> counts;
  for (size_t i = 0; i < observers.size();) {
    size_t j = i;
    while (j < observers.size() && observers[j] == observers[i]) ++j;
    counts.emplace_hint(counts.end(), observers[i], static_cast<int>(j - i));
    i = j;
  }
  return counts;
}

std::vector<KeyFrameId> Map::observers_of(const std::vector<MapPointId>& points,
                                          const std::vector<KeyFrameId>& exclude,
                                          size_t max_count) const {
  const std::map<KeyFrameId, int> counts = observation_counts(points);
  const std::set<KeyFrameId> excluded(exclude.begin(), exclude.end());
  std::vector<std::pair<int, KeyFrameId>> ranked;  // most observing first, then lower ids
  for (const auto& [kf, count] : counts)
    if (!excluded.count(kf)) ranked.emplace_back(-count, kf);
  if (ranked.size() > max_count) {
    std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(max_count),
                      ranked.end());
    ranked.resize(max_count);
  }
  std::vector<KeyFrameId> found;
  for (const auto& [count, kf] : ranked) found.push_back(kf);
  std::sort(found.begin(), found.end());
  return found;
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
