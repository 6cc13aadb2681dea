#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <unordered_map>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/map/correction_log.h"
#include "cubemap_slam/map/map_contents.h"
#include "cubemap_slam/map/map_correction.h"
#include "cubemap_slam/map/map_elements.h"
#include "cubemap_slam/map/map_store.h"
#include "cubemap_slam/map/map_update_gate.h"

namespace cubemap_slam {

/// The map shared by tracking, local mapping and loop closing: it owns every keyframe
/// and map point, as tables indexed by ids that are never reused.
///
/// Atlas: the keyframes are parted into maps (KeyFrame::map), each with its own world frame
/// and scale, sharing no point and no covisibility edge; a point belongs to its observers'
/// map. New keyframes go to the active map. Units that work around a keyframe (tracking's
/// local map, local mapping) stay in its map by following covisibility; units that take a
/// whole map (global BA, the essential graph) name it (keyframe_ids(MapId), pose_graph(MapId)).
///
/// Its parts, each a unit of its own without locking: the tables of keyframes and points and
/// their observations (MapStore), the covisibility graph and spanning tree over them
/// (covisibility_graph.h), the log of corrections with the removed keyframes' poses
/// (CorrectionLog), and the checks of saved contents (check_map_contents).
///
/// Locking: one mutex guards everything; every public member holds it for its whole call
/// and returns copies, so no reference into the map outlives the lock. Members never call
/// back into user code while locked. Removal is explicit (remove_*), and removes every link
/// to the removed element: no "bad" element stays behind.
class Map {
 public:
  /// A keyframe of the active map, camera 0's (a partner's: add_partner_keyframe).
  KeyFrameId add_keyframe(uint64_t frame_index, double timestamp,
                          const cubemap::Rigid3d& cam_from_world,
                          std::shared_ptr<const FrameFeatures> features);
  MapPointId add_map_point(const Eigen::Vector3d& position, KeyFrameId reference);
  /// A partner camera's keyframe (`camera` > 0) of keyframe `base`, at the same instant, at
  /// cam_from_base * base's pose and attached to it (KeyFrame::rig_base): set_keyframe_pose of
  /// the base moves it too, and removing the base removes it. Throws std::invalid_argument for
  /// camera 0, an unknown base, a base of another camera or one with this camera's partner.
  KeyFrameId add_partner_keyframe(KeyFrameId base, uint32_t camera,
                                  const cubemap::Rigid3d& cam_from_base,
                                  std::shared_ptr<const FrameFeatures> features);

  /// Links keypoint `keypoint` of keyframe `kf` with `point` (both ways). Throws
  /// std::invalid_argument for unknown ids, a keypoint out of range or already linked.
  void add_observation(MapPointId point, KeyFrameId kf, size_t keypoint);
  /// As add_observation, but returns false instead of throwing when an id is gone or either
  /// side is already linked (for units racing other threads' removals).
  bool try_add_observation(MapPointId point, KeyFrameId kf, size_t keypoint);
  /// Unlinks `point` from `kf`; a point left with no observation is removed.
  void erase_observation(MapPointId point, KeyFrameId kf);
  /// Removes a point and all its observations.
  void remove_map_point(MapPointId point);
  /// Removes a keyframe: its observations (points left unobserved go too), its covisibility
  /// edges, and its place in the spanning tree (its children move to its parent).
  void remove_keyframe(KeyFrameId kf);
  /// Removes everything, retired keyframes' poses included (a reset); ids are not reused (the
  /// active map gets a new one too).
  void clear();
  /// A copy of everything in the map, ascending ids (culled keyframes' poses are not part
  /// of it).
  MapContents contents() const;
  /// Replaces everything by `contents` (a cleared map that holds them; the epoch moves on).
  /// Each keyframe's per-keypoint points and children are rebuilt from the points'
  /// observations and the parents. Throws std::invalid_argument, leaving the map as it was,
  /// when the contents do not hang together: an observation of an unknown keyframe or a
  /// keypoint out of range or taken twice, a parent, neighbour or loop edge that is not in
  /// the map, a point's reference that is not, or ids at or past the next ids.
  void restore(MapContents contents);
  /// How many times clear() ran: work computed on an older map must not be applied.
  uint64_t epoch() const;

  /// Applies a correction in one locked step (see MapCorrection); ids no longer in the map
  /// are skipped. Returns the number of keyframes moved.
  size_t apply_correction(const MapCorrection& correction);
  /// How many corrections were applied: a frame tracked against poses older than this
  /// re-anchors on its reference keyframe.
  uint64_t corrections() const;
  /// The map's update gate (MapUpdateGate), apart from the per-call mutex: tracking holds it
  /// shared for a whole frame, the units that move many poses and points at once hold it
  /// exclusively for the whole move. Whoever holds it must not wait for another thread.
  std::shared_lock<MapUpdateGate> hold_steady() const;
  std::unique_lock<MapUpdateGate> hold_for_update() const;
  /// Links two keyframes by a loop edge (both ways; kept by the pose graph, and keyframes
  /// with one are not culled).
  void add_loop_edge(KeyFrameId a, KeyFrameId b);
  bool has_loop_edges(KeyFrameId kf) const;
  /// The pose graph of every keyframe, ascending ids.
  std::vector<KeyframeNode> pose_graph() const;
  /// The pose graph of one map's keyframes, ascending ids.
  std::vector<KeyframeNode> pose_graph(MapId map) const;

  /// The map new keyframes go to.
  MapId active_map() const;
  /// Makes `map` active (a relocalization landed in it). Throws std::invalid_argument for a
  /// map without keyframes, unless it is the active one already.
  void set_active_map(MapId map);
  /// Opens a new, empty map and makes it active (tracking lost in new ground); the others stay
  /// as they are. Returns its id (ids are never reused).
  MapId start_new_map();
  /// The map of a keyframe, also of one removed since (it stays in its parent's map).
  std::optional<MapId> map_of(KeyFrameId kf) const;
  /// The maps that hold keyframes, ascending.
  std::vector<MapId> map_ids() const;
  std::vector<KeyFrameId> keyframe_ids(MapId map) const;  ///< ascending
  size_t num_keyframes(MapId map) const;
  /// Camera 0's keyframes of a map: the instants a rig's keyframes were taken at.
  size_t num_base_keyframes(MapId map) const;
  /// Whether the rig fixes the map's scale: it holds a partner camera's keyframe (a stereo
  /// start, or a monocular start made metric), whose fixed pose on its base holds every BA
  /// in the rig's unit.
  bool is_metric(MapId map) const;
  size_t num_map_points(MapId map) const;  ///< points observed by the map's keyframes
  std::vector<MapPointId> map_point_ids(MapId map) const;  ///< ascending
  /// Removes a map: its keyframes (removed ones' poses included) and their points. A map
  /// removed is gone, as if cleared; the active map is left as it is.
  void remove_map(MapId map);
  /// Moves every keyframe of `from` (removed ones included) into `into`, as they are: the
  /// caller has brought them into `into`'s frame first (a map merge). `into` stays or becomes
  /// active when `from` was.
  void move_to_map(MapId from, MapId into);

  /// Adds a keyframe and links keypoint i with points[i] wherever it names a point that still
  /// exists and is not yet observed by the keyframe (one lock). Returns the keyframe's id.
  KeyFrameId add_keyframe_with_points(uint64_t frame_index, double timestamp,
                                      const cubemap::Rigid3d& cam_from_world,
                                      std::shared_ptr<const FrameFeatures> features,
                                      const std::vector<MapPointId>& points,
                                      std::optional<KeyFrameId> relocalized_against = std::nullopt);
  /// Fusion of `point` with keypoint `keypoint` of `kf`, in one step: a free keypoint gets
  /// the point (unless kf already observes it elsewhere); a keypoint holding another point
  /// merges the two into the one with more observations. Returns false when nothing changed.
  bool fuse_observation(MapPointId point, KeyFrameId kf, size_t keypoint);
  /// Adds tracking statistics: every id in `visible` was in view, those in `found` matched.
  void add_tracking_counts(const std::vector<MapPointId>& visible,
                           const std::vector<MapPointId>& found);

  /// Recomputes kf's covisibility edges (both ways) from shared points: edges with at least
  /// `min_shared` points, or the single best when none reaches it; a keyframe without parent
  /// gets the best neighbour created before it as parent.
  void update_connections(KeyFrameId kf, int min_shared = 15);
  /// Up to n neighbours with the largest weights, best first.
  std::vector<KeyFrameId> best_covisible(KeyFrameId kf, size_t n) const;
  /// best_covisible of each listed keyframe in turn, concatenated (duplicates kept).
  std::vector<KeyFrameId> best_covisible_of(const std::vector<KeyFrameId>& kfs, size_t n) const;

  std::optional<KeyFrame> keyframe(KeyFrameId kf) const;
  /// Whether kf is in the map now (not removed, never cleared).
  bool has_keyframe(KeyFrameId kf) const;
  std::optional<MapPoint> map_point(MapPointId point) const;
  /// The current pose of a keyframe; for a removed one, its pose relative to the parent it
  /// had when removed, composed with that parent's current pose (ORB-SLAM's way of keeping
  /// culled keyframes' frames on the trajectory). Empty for ids never used.
  std::optional<cubemap::Rigid3d> keyframe_pose(KeyFrameId kf) const;
  /// The same with the keyframe's correction scale (a removed keyframe's follows its parent's).
  std::optional<KeyframePlacement> keyframe_placement(KeyFrameId kf) const;
  /// The views of the listed points that still exist, in the order given.
  std::vector<TrackingPointView> tracking_views(const std::vector<MapPointId>& points) const;
  /// The tracks of the listed points that still exist, in the order given (one lock, no
  /// copies of whole points).
  std::vector<PointTrack> point_tracks(const std::vector<MapPointId>& points) const;
  /// The positions of the listed points that still exist.
  std::unordered_map<MapPointId, Eigen::Vector3d> positions(
      const std::vector<MapPointId>& points) const;
  /// The distinct points observed by the listed keyframes (ascending ids).
  std::vector<MapPointId> points_of(const std::vector<KeyFrameId>& kfs) const;
  /// The share of kf's points that at least `min_observers` other keyframes observe at the
  /// same, a coarser-by-one or any finer pyramid level (ORB-SLAM's redundancy test); 0 for
  /// a keyframe without points.
  double share_observed_elsewhere(KeyFrameId kf, int min_observers) const;
  /// How many of kf's points at least `min_observations` keyframes observe.
  size_t num_points_with_observations(KeyFrameId kf, size_t min_observations) const;
  /// Per keyframe, how many of the listed points it observes.
  std::map<KeyFrameId, int> observation_counts(const std::vector<MapPointId>& points) const;
  /// The keyframes (not in `exclude`) that observe any of the listed points, ascending; of
  /// more than max_count, the max_count observing most of them (ties to the lower id).
  std::vector<KeyFrameId> observers_of(const std::vector<MapPointId>& points,
                                       const std::vector<KeyFrameId>& exclude,
                                       size_t max_count = std::numeric_limits<size_t>::max()) const;
  void set_keyframe_pose(KeyFrameId kf, const cubemap::Rigid3d& cam_from_world);
  void set_map_point_position(MapPointId point, const Eigen::Vector3d& position);
  std::vector<KeyFrameId> keyframe_ids() const;   ///< ascending
  std::vector<MapPointId> map_point_ids() const;  ///< ascending
  size_t num_keyframes() const;
  size_t num_map_points() const;

 private:
  /// Whether a point belongs to map `map` of the atlas (its reference keyframe's).
  bool point_in_map_locked(const MapPoint& point, MapId map) const;

  // The parts (each unlocked; every member takes mutex_ before it touches one).
  mutable std::mutex mutex_;
  mutable MapUpdateGate update_gate_;
  MapStore store_;     ///< keyframes, points and their observations
  CorrectionLog log_;  ///< corrections applied, removed keyframes' poses
  MapId active_map_ = 0;
  MapId next_map_id_ = 1;
  uint64_t epoch_ = 0;
};

}  // namespace cubemap_slam
