#include "cubemap_slam/map/map.h"

#include <algorithm>
#include <cstddef>
#include <set>
#include <string>

#include "cubemap_slam/map/covisibility_graph.h"

namespace cubemap_slam {
namespace {

using Lock = std::lock_guard<std::mutex>;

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

template <typename Table>
std::vector<uint64_t> ascending_ids(const Table& table) {
  std::vector<uint64_t> ids;
  ids.reserve(table.size());
  for (const auto& entry : table) ids.push_back(entry.first);
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace

// --- Elements ---------------------------------------------------------------------------

KeyFrameId Map::add_keyframe(uint64_t frame_index, double timestamp,
                             const cubemap::Rigid3d& cam_from_world,
                             std::shared_ptr<const FrameFeatures> features) {
  const Lock lock(mutex_);
  KeyFrame kf;
  kf.map = active_map_;
  kf.frame_index = frame_index;
  kf.timestamp = timestamp;
  kf.cam_from_world = cam_from_world;
  kf.features = std::move(features);
  return store_.add_keyframe(std::move(kf));
}

KeyFrameId Map::add_partner_keyframe(KeyFrameId base, uint32_t camera,
                                     const cubemap::Rigid3d& cam_from_base,
                                     std::shared_ptr<const FrameFeatures> features) {
  const Lock lock(mutex_);
  const KeyFrame* b = store_.find_keyframe(base);
  const auto has_camera = [&](const KeyFrame& base_kf) {
    for (KeyFrameId p : base_kf.rig_partners)
      if (const KeyFrame* partner = store_.find_keyframe(p); partner && partner->camera == camera)
        return true;
    return false;
  };
  if (camera == 0 || !b || b->camera != 0 || has_camera(*b))
    throw std::invalid_argument("add_partner_keyframe: keyframe " + std::to_string(base) +
                                " is not a camera-0 keyframe without a partner of camera " +
                                std::to_string(camera));
  KeyFrame kf;
  kf.map = b->map;
  kf.camera = camera;
  kf.rig_base = base;
  kf.cam_from_base = cam_from_base;
  kf.frame_index = b->frame_index;
  kf.timestamp = b->timestamp;
  kf.cam_from_world = cam_from_base * b->cam_from_world;
  kf.features = std::move(features);
  const KeyFrameId id = store_.add_keyframe(std::move(kf));
  store_.keyframe(base).rig_partners.push_back(id);
  return id;
}

KeyFrameId Map::add_keyframe_with_points(uint64_t frame_index, double timestamp,
                                         const cubemap::Rigid3d& cam_from_world,
                                         std::shared_ptr<const FrameFeatures> features,
                                         const std::vector<MapPointId>& points,
                                         std::optional<KeyFrameId> relocalized_against) {
  const KeyFrameId id = add_keyframe(frame_index, timestamp, cam_from_world, std::move(features));
  const Lock lock(mutex_);
  KeyFrame& kf = store_.keyframe(id);
  if (relocalized_against && store_.find_keyframe(*relocalized_against))
    kf.relocalized_against = relocalized_against;
  const size_t n = std::min(points.size(), kf.points.size());
  for (size_t i = 0; i < n; ++i) {
    const MapPoint* p = store_.find_point(points[i]);
    if (p && !p->observations.count(id)) store_.link(points[i], id, i);
  }
  return id;
}

MapPointId Map::add_map_point(const Eigen::Vector3d& position, KeyFrameId reference) {
  const Lock lock(mutex_);
  return store_.add_point(position, reference);
}

void Map::add_observation(MapPointId point, KeyFrameId kf, size_t keypoint) {
  const Lock lock(mutex_);
  store_.link(point, kf, keypoint);
}

bool Map::try_add_observation(MapPointId point, KeyFrameId kf, size_t keypoint) {
  const Lock lock(mutex_);
  if (!store_.can_link(point, kf, keypoint)) return false;
  store_.link(point, kf, keypoint);
  return true;
}

void Map::erase_observation(MapPointId point, KeyFrameId kf) {
  const Lock lock(mutex_);
  store_.unlink(point, kf);
}

void Map::remove_map_point(MapPointId point) {
  const Lock lock(mutex_);
  store_.remove_point(point);
}

void Map::remove_keyframe(KeyFrameId id) {
  const Lock lock(mutex_);
  const KeyFrame& kf = store_.keyframe(id);  // throws before anything changes
  const std::vector<KeyFrameId> partners = kf.rig_partners;
  const std::optional<KeyFrameId> base = kf.rig_base;
  detach_keyframe(store_, id);
  log_.retire(store_, store_.keyframe(id));
  store_.remove_keyframe(id);
  // Partners go with their base; a base loses its partner's link.
  for (KeyFrameId partner : partners)
    if (store_.find_keyframe(partner)) {
      detach_keyframe(store_, partner);
      log_.retire(store_, store_.keyframe(partner));
      store_.remove_keyframe(partner);
    }
  if (base)
    if (const auto it = store_.keyframes().find(*base); it != store_.keyframes().end()) {
      std::vector<KeyFrameId>& links = it->second.rig_partners;
      links.erase(std::remove(links.begin(), links.end(), id), links.end());
    }
}

bool Map::fuse_observation(MapPointId point, KeyFrameId kf, size_t keypoint) {
  const Lock lock(mutex_);
  const KeyFrame* frame = store_.find_keyframe(kf);
  const MapPoint* p = store_.find_point(point);
  if (!frame || !p || keypoint >= frame->points.size()) return false;
  const MapPointId existing = frame->points[keypoint];
  if (existing == point) return false;
  if (existing == kNoMapPoint) {
    if (p->observations.count(kf)) return false;
    store_.link(point, kf, keypoint);
    return true;
  }
  if (store_.point(existing).observations.size() >= p->observations.size())
    store_.merge_points(existing, point);
  else
    store_.merge_points(point, existing);
  return true;
}

void Map::add_tracking_counts(const std::vector<MapPointId>& visible,
                              const std::vector<MapPointId>& found) {
  const Lock lock(mutex_);
  auto& points = store_.points();
  for (MapPointId id : visible)
    if (const auto it = points.find(id); it != points.end()) ++it->second.visible;
  for (MapPointId id : found)
    if (const auto it = points.find(id); it != points.end()) ++it->second.found;
}

void Map::set_keyframe_pose(KeyFrameId id, const cubemap::Rigid3d& cam_from_world) {
  const Lock lock(mutex_);
  KeyFrame& kf = store_.keyframe(id);
  kf.cam_from_world = cam_from_world;
  for (KeyFrameId partner : kf.rig_partners)
    if (const auto it = store_.keyframes().find(partner); it != store_.keyframes().end())
      it->second.cam_from_world = it->second.cam_from_base * cam_from_world;
}

void Map::set_map_point_position(MapPointId id, const Eigen::Vector3d& position) {
  const Lock lock(mutex_);
  store_.point(id).position = position;
}

// --- The whole map ------------------------------------------------------------------------

void Map::clear() {
  const Lock lock(mutex_);
  store_.clear();
  log_.forget_all();
  active_map_ = next_map_id_++;  // a map cleared is gone: what comes next is a new one
  ++epoch_;
}

MapContents Map::contents() const {
  const Lock lock(mutex_);
  MapContents out;
  out.next_keyframe_id = store_.next_keyframe_id();
  out.next_point_id = store_.next_point_id();
  out.active_map = active_map_;
  for (uint64_t id : ascending_ids(store_.keyframes()))
    out.keyframes.push_back(store_.keyframe(id));
  for (uint64_t id : ascending_ids(store_.points())) out.points.push_back(store_.point(id));
  return out;
}

void Map::restore(MapContents contents) {
  check_map_contents(contents);
  MapStore::KeyFrames keyframes;
  keyframes.reserve(contents.keyframes.size());
  for (KeyFrame& kf : contents.keyframes) {
    kf.points.assign(kf.features ? kf.features->size() : 0, kNoMapPoint);
    kf.children.clear();
    const KeyFrameId id = kf.id;
    keyframes.emplace(id, std::move(kf));
  }
  for (auto& [id, kf] : keyframes)
    if (kf.parent) keyframes.at(*kf.parent).children.insert(id);
  MapStore::Points points;
  points.reserve(contents.points.size());
  for (MapPoint& p : contents.points) {
    for (const auto& [kf_id, keypoint] : p.observations)
      keyframes.at(kf_id).points[keypoint] = p.id;
    const MapPointId id = p.id;
    points.emplace(id, std::move(p));
  }
  const Lock lock(mutex_);
  MapId next_map = contents.active_map + 1;
  for (const auto& [id, kf] : keyframes) next_map = std::max(next_map, kf.map + 1);
  store_.replace(std::move(keyframes), std::move(points), contents.next_keyframe_id,
                 contents.next_point_id);
  log_.forget_all();
  active_map_ = contents.active_map;
  next_map_id_ = std::max(next_map_id_, next_map);
  ++epoch_;
}

uint64_t Map::epoch() const {
  const Lock lock(mutex_);
  return epoch_;
}

size_t Map::apply_correction(const MapCorrection& c) {
  const Lock lock(mutex_);
  return log_.apply(store_, c);
}

uint64_t Map::corrections() const {
  const Lock lock(mutex_);
  return log_.count();
}

std::shared_lock<MapUpdateGate> Map::hold_steady() const {
  return std::shared_lock<MapUpdateGate>(update_gate_);
}

std::unique_lock<MapUpdateGate> Map::hold_for_update() const {
  return std::unique_lock<MapUpdateGate>(update_gate_);
}

// --- The graph ----------------------------------------------------------------------------

void Map::update_connections(KeyFrameId kf, int min_shared) {
  const Lock lock(mutex_);
  cubemap_slam::update_connections(store_, kf, min_shared);
}

std::vector<KeyFrameId> Map::best_covisible(KeyFrameId id, size_t n) const {
  return best_covisible_of({id}, n);
}

std::vector<KeyFrameId> Map::best_covisible_of(const std::vector<KeyFrameId>& kfs, size_t n) const {
  const Lock lock(mutex_);
  return cubemap_slam::best_covisible_of(store_, kfs, n);
}

void Map::add_loop_edge(KeyFrameId a, KeyFrameId b) {
  const Lock lock(mutex_);
  cubemap_slam::add_loop_edge(store_, a, b);
}

bool Map::has_loop_edges(KeyFrameId kf) const {
  const Lock lock(mutex_);
  const KeyFrame* k = store_.find_keyframe(kf);
  return k && !k->loop_edges.empty();
}

std::vector<KeyframeNode> Map::pose_graph() const {
  const Lock lock(mutex_);
  return pose_graph_nodes(store_);
}

// --- Queries ------------------------------------------------------------------------------

std::optional<KeyFrame> Map::keyframe(KeyFrameId id) const {
  const Lock lock(mutex_);
  const KeyFrame* kf = store_.find_keyframe(id);
  if (!kf) return std::nullopt;
  return *kf;
}

bool Map::has_keyframe(KeyFrameId id) const {
  const Lock lock(mutex_);
  return store_.find_keyframe(id) != nullptr;
}

std::optional<MapPoint> Map::map_point(MapPointId id) const {
  const Lock lock(mutex_);
  const MapPoint* p = store_.find_point(id);
  if (!p) return std::nullopt;
  return *p;
}

std::optional<cubemap::Rigid3d> Map::keyframe_pose(KeyFrameId id) const {
  const auto placement = keyframe_placement(id);
  if (!placement) return std::nullopt;
  return placement->cam_from_world;
}

std::optional<KeyframePlacement> Map::keyframe_placement(KeyFrameId id) const {
  const Lock lock(mutex_);
  return log_.placement(store_, id);
}

std::vector<TrackingPointView> Map::tracking_views(const std::vector<MapPointId>& ids) const {
  const Lock lock(mutex_);
  std::vector<TrackingPointView> views;
  views.reserve(ids.size());
  for (MapPointId id : ids)
    if (const MapPoint* p = store_.find_point(id))
      views.push_back({id, p->position, p->descriptor, p->level, p->level_distance});
  return views;
}

std::vector<PointTrack> Map::point_tracks(const std::vector<MapPointId>& ids) const {
  const Lock lock(mutex_);
  std::vector<PointTrack> tracks;
  tracks.reserve(ids.size());
  for (MapPointId id : ids) {
    const MapPoint* p = store_.find_point(id);
    if (!p) continue;
    PointTrack& t = tracks.emplace_back();
    t.id = id;
    t.position = p->position;
    t.observations.assign(p->observations.begin(), p->observations.end());
  }
  return tracks;
}

std::unordered_map<MapPointId, Eigen::Vector3d> Map::positions(
    const std::vector<MapPointId>& points) const {
  const Lock lock(mutex_);
  std::unordered_map<MapPointId, Eigen::Vector3d> found;
  for (MapPointId id : points)
    if (const MapPoint* p = store_.find_point(id)) found.emplace(id, p->position);
  return found;
}

std::vector<MapPointId> Map::points_of(const std::vector<KeyFrameId>& kfs) const {
  const Lock lock(mutex_);
  std::vector<MapPointId> ids;
  for (KeyFrameId id : kfs)
    if (const KeyFrame* kf = store_.find_keyframe(id))
      for (MapPointId p : kf->points)
        if (p != kNoMapPoint) ids.push_back(p);
  return distinct_ascending(std::move(ids));
}

double Map::share_observed_elsewhere(KeyFrameId id, int min_observers) const {
  const Lock lock(mutex_);
  const KeyFrame* kf = store_.find_keyframe(id);
  if (!kf || !kf->features) return 0.0;
  size_t total = 0, redundant = 0;
  for (size_t i = 0; i < kf->points.size(); ++i) {
    if (kf->points[i] == kNoMapPoint) continue;
    ++total;
    const int level = kf->features->keypoints()[i].level;
    int observers = 0;
    for (const auto& [other, keypoint] : store_.point(kf->points[i]).observations) {
      if (other == id) continue;
      const KeyFrame& o = store_.keyframe(other);
      if (o.features && o.features->keypoints()[keypoint].level <= level + 1) ++observers;
    }
    if (observers >= min_observers) ++redundant;
  }
  return total ? static_cast<double>(redundant) / total : 0.0;
}

size_t Map::num_points_with_observations(KeyFrameId id, size_t min_observations) const {
  const Lock lock(mutex_);
  const KeyFrame* kf = store_.find_keyframe(id);
  if (!kf) return 0;
  size_t n = 0;
  for (MapPointId p : kf->points)
    n += p != kNoMapPoint && store_.point(p).observations.size() >= min_observations;
  return n;
}

std::map<KeyFrameId, int> Map::observation_counts(const std::vector<MapPointId>& points) const {
  const Lock lock(mutex_);
  std::vector<KeyFrameId> observers;
  for (MapPointId id : points)
    if (const MapPoint* p = store_.find_point(id))
      for (const auto& [kf, keypoint] : p->observations) observers.push_back(kf);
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

std::vector<KeyFrameId> Map::keyframe_ids() const {
  const Lock lock(mutex_);
  return ascending_ids(store_.keyframes());
}

std::vector<MapPointId> Map::map_point_ids() const {
  const Lock lock(mutex_);
  return ascending_ids(store_.points());
}

size_t Map::num_keyframes() const {
  const Lock lock(mutex_);
  return store_.keyframes().size();
}

size_t Map::num_map_points() const {
  const Lock lock(mutex_);
  return store_.points().size();
}

}  // namespace cubemap_slam
