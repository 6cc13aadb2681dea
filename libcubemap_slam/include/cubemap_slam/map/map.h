#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <unordered_map>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/features/orb_extractor.h"

namespace cubemap_slam {

using KeyFrameId = uint64_t;
using MapPointId = uint64_t;
inline constexpr MapPointId kNoMapPoint = std::numeric_limits<MapPointId>::max();

/// A keyframe: its pose, its (immutable) features, and per keypoint the map point it
/// observes. Covisibility weights count shared map points; the spanning tree links each
/// keyframe to the one it shares most with when it was connected.
struct KeyFrame {
  KeyFrameId id = 0;
  uint64_t frame_index = 0;
  double timestamp = 0.0;
  cubemap::Rigid3d cam_from_world;
  std::shared_ptr<const FrameFeatures> features;
  std::vector<MapPointId> points;          ///< per keypoint; kNoMapPoint where none
  std::map<KeyFrameId, int> covisibility;  ///< neighbour -> shared points
  std::optional<KeyFrameId> parent;
  std::set<KeyFrameId> children;
};

/// A map point: its world position and the keyframes (keypoint index) that observe it.
struct MapPoint {
  MapPointId id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  KeyFrameId reference = 0;  ///< the keyframe that created it
  std::map<KeyFrameId, size_t> observations;
  std::array<uint8_t, 32> descriptor{};  ///< the reference observation's descriptor
};

/// The map shared by tracking, local mapping and (later) loop closing: it owns every keyframe
/// and map point, as tables indexed by ids that are never reused.
///
/// Locking: one mutex guards everything; every public member holds it for its whole call
/// and returns copies, so no reference into the map outlives the lock. Members never call
/// back into user code while locked. Removal is explicit (remove_*), and removes every link
/// to the removed element: no "bad" element stays behind.
class Map {
 public:
  KeyFrameId add_keyframe(uint64_t frame_index, double timestamp,
                          const cubemap::Rigid3d& cam_from_world,
                          std::shared_ptr<const FrameFeatures> features);
  MapPointId add_map_point(const Eigen::Vector3d& position, KeyFrameId reference);

  /// Links keypoint `keypoint` of keyframe `kf` with `point` (both ways). Throws
  /// std::invalid_argument for unknown ids, a keypoint out of range or already linked.
  void add_observation(MapPointId point, KeyFrameId kf, size_t keypoint);
  /// Unlinks `point` from `kf`; a point left with no observation is removed.
  void erase_observation(MapPointId point, KeyFrameId kf);
  /// Removes a point and all its observations.
  void remove_map_point(MapPointId point);
  /// Removes a keyframe: its observations (points left unobserved go too), its covisibility
  /// edges, and its place in the spanning tree (its children move to its parent).
  void remove_keyframe(KeyFrameId kf);

  /// Recomputes kf's covisibility edges (both ways) from shared points: edges with at least
  /// `min_shared` points, or the single best when none reaches it; a keyframe without parent
  /// gets the best neighbour created before it as parent.
  void update_connections(KeyFrameId kf, int min_shared = 15);
  /// Up to n neighbours with the largest weights, best first.
  std::vector<KeyFrameId> best_covisible(KeyFrameId kf, size_t n) const;

  std::optional<KeyFrame> keyframe(KeyFrameId kf) const;
  std::optional<MapPoint> map_point(MapPointId point) const;
  void set_keyframe_pose(KeyFrameId kf, const cubemap::Rigid3d& cam_from_world);
  void set_map_point_position(MapPointId point, const Eigen::Vector3d& position);
  std::vector<KeyFrameId> keyframe_ids() const;   ///< ascending
  std::vector<MapPointId> map_point_ids() const;  ///< ascending
  size_t num_keyframes() const;
  size_t num_map_points() const;

 private:
  KeyFrame& keyframe_locked(KeyFrameId kf);
  MapPoint& point_locked(MapPointId point);
  void erase_observation_locked(MapPointId point, KeyFrameId kf);
  void remove_map_point_locked(MapPointId point);

  mutable std::mutex mutex_;
  std::unordered_map<KeyFrameId, KeyFrame> keyframes_;
  std::unordered_map<MapPointId, MapPoint> points_;
  KeyFrameId next_keyframe_id_ = 0;
  MapPointId next_point_id_ = 0;
};

}  // namespace cubemap_slam
