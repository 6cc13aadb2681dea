#include "cubemap_slam/map/correction_log.h"

#include <algorithm>
#include <map>

namespace cubemap_slam {
namespace {

/// The move of a keyframe that keeps its pose relative to an anchor (whose pose was
/// `anchor_before`), the translation scaled as the anchor's frame.
KeyframeMove follow(const KeyFrame& kf, const KeyframeMove& anchor,
                    const cubemap::Rigid3d& anchor_before) {
  const cubemap::Rigid3d relative = kf.cam_from_world * anchor_before.inverse();
  return KeyframeMove{kf.cam_from_world, place_relative(relative, anchor.scale, anchor.after),
                      anchor.scale};
}

/// The keyframe a keyframe made after the snapshot follows: its nearest ancestor that moves,
/// else the moving keyframe it shares most points with.
std::optional<KeyFrameId> anchor_of(const MapStore& store, const KeyFrame& kf,
                                    const std::unordered_map<KeyFrameId, KeyframeMove>& moves) {
  std::optional<KeyFrameId> anchor = kf.parent;
  for (size_t hops = 0; anchor && !moves.count(*anchor) && hops < store.keyframes().size();
       ++hops) {
    const KeyFrame* up = store.find_keyframe(*anchor);
    anchor = up ? up->parent : std::nullopt;
  }
  if (anchor && moves.count(*anchor)) return anchor;
  std::map<KeyFrameId, int> shared;
  for (MapPointId p : kf.points) {
    if (p == kNoMapPoint) continue;
    for (const auto& [other, keypoint] : store.point(p).observations)
      if (other != kf.id && moves.count(other)) ++shared[other];
  }
  anchor.reset();
  int best = 0;
  for (const auto& [other, n] : shared)
    if (n > best) best = n, anchor = other;
  return anchor;
}

}  // namespace

void CorrectionLog::retire(const MapStore& store, const KeyFrame& kf) {
  Retired r;
  r.map = kf.map;
  r.parent = kf.parent;
  const KeyFrame* parent = kf.parent ? &store.keyframe(*kf.parent) : nullptr;
  r.cam_from_parent =
      parent ? kf.cam_from_world * parent->cam_from_world.inverse() : kf.cam_from_world;
  r.scale = kf.scale;
  r.parent_scale = parent ? parent->scale : 1.0;
  retired_[kf.id] = r;
}

size_t CorrectionLog::apply(MapStore& store, const MapCorrection& c) {
  // 1. Every keyframe's move, from the poses as they are now.
  std::unordered_map<KeyFrameId, KeyframeMove> moves;
  for (const auto& [id, move] : c.keyframes)
    if (store.find_keyframe(id)) moves.emplace(id, move);
  if (c.snapshot_newest != kNoKeyframe) {
    std::vector<KeyFrameId> newer;
    for (const auto& [id, kf] : store.keyframes())
      if (id > c.snapshot_newest && !moves.count(id)) newer.push_back(id);
    std::sort(newer.begin(), newer.end());  // parents are older: they resolve first
    for (KeyFrameId id : newer) {
      const KeyFrame& kf = store.keyframe(id);
      const std::optional<KeyFrameId> anchor = anchor_of(store, kf, moves);
      // Poses are still as they are now (they are set in step 3).
      if (anchor)
        moves.emplace(id, follow(kf, moves.at(*anchor), store.keyframe(*anchor).cam_from_world));
    }
  }
  // 2. Points.
  for (auto& [pid, point] : store.points()) {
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
    KeyFrame& kf = store.keyframe(id);
    kf.cam_from_world = move.after;
    kf.scale *= move.scale;
  }
  ++count_;
  return moves.size();
}

std::optional<KeyframePlacement> CorrectionLog::placement(const MapStore& store,
                                                          KeyFrameId id) const {
  // The chain of removed keyframes up to a live one (or a removed root).
  std::vector<const Retired*> chain;
  for (size_t hops = 0; hops <= retired_.size(); ++hops) {
    if (const KeyFrame* live = store.find_keyframe(id))
      return resolve_chain(chain, {live->cam_from_world, live->scale});
    const auto gone = retired_.find(id);
    if (gone == retired_.end()) return std::nullopt;
    if (!gone->second.parent)  // a removed root: its cam_from_parent is cam_from_world
      return resolve_chain(chain, {gone->second.cam_from_parent, gone->second.scale});
    chain.push_back(&gone->second);
    id = *gone->second.parent;
  }
  return std::nullopt;  // unreachable: parents are older, the chain ends
}

KeyframePlacement CorrectionLog::resolve_chain(const std::vector<const Retired*>& chain,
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

std::optional<MapId> CorrectionLog::retired_map(KeyFrameId kf) const {
  const auto it = retired_.find(kf);
  if (it == retired_.end()) return std::nullopt;
  return it->second.map;
}

void CorrectionLog::forget_map(MapId map) {
  for (auto it = retired_.begin(); it != retired_.end();)
    it = it->second.map == map ? retired_.erase(it) : std::next(it);
}

void CorrectionLog::move_map(MapId from, MapId into) {
  for (auto& [id, r] : retired_)
    if (r.map == from) r.map = into;
}

}  // namespace cubemap_slam
