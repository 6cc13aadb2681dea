#pragma once

#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "cubemap_slam/map/map_correction.h"
#include "cubemap_slam/map/map_store.h"

namespace cubemap_slam {

/// What a Map keeps of its corrections: how many were applied, and for every removed
/// (culled) keyframe its pose relative to the parent it had, so that it follows that parent
/// through every later correction (ORB-SLAM's way of keeping culled keyframes' frames on the
/// trajectory). Unlocked: Map calls it under its mutex.
class CorrectionLog {
 public:
  /// Keeps kf's pose relative to its parent (or its pose, without one) before the store
  /// removes it.
  void retire(const MapStore& store, const KeyFrame& kf);
  /// Applies `correction` to the store (see MapCorrection); ids no longer there are skipped.
  /// Returns the number of keyframes moved.
  size_t apply(MapStore& store, const MapCorrection& correction);
  /// How many corrections were applied.
  uint64_t count() const { return count_; }
  /// Where a keyframe is: a live one's pose and scale, a removed one's composed along its
  /// chain of removed parents. Empty for ids never used.
  std::optional<KeyframePlacement> placement(const MapStore& store, KeyFrameId kf) const;
  /// The map a removed keyframe belonged to.
  std::optional<MapId> retired_map(KeyFrameId kf) const;
  /// Forgets the removed keyframes of `map`, or moves them to `into`.
  void forget_map(MapId map);
  void move_map(MapId from, MapId into);
  /// Forgets every removed keyframe (a reset or a restore); the count goes on.
  void forget_all() { retired_.clear(); }

 private:
  struct Retired {
    MapId map = 0;
    std::optional<KeyFrameId> parent;
    cubemap::Rigid3d cam_from_parent;  ///< or cam_from_world without a parent
    double scale = 1.0;                ///< its KeyFrame::scale when removed
    double parent_scale = 1.0;         ///< the parent's then
  };
  /// Places the removed keyframes of `chain` (child first) from where its last one's parent is.
  static KeyframePlacement resolve_chain(const std::vector<const Retired*>& chain,
                                         KeyframePlacement placement);

  std::unordered_map<KeyFrameId, Retired> retired_;
  uint64_t count_ = 0;
};

}  // namespace cubemap_slam
