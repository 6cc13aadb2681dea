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
#include <shared_mutex>
#include <unordered_map>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/map/map_update_gate.h"

namespace cubemap_slam {

using KeyFrameId = uint64_t;
using MapPointId = uint64_t;
/// One map of the atlas: keyframes of different maps share no point and no covisibility, and
/// each map has its own world frame and scale.
using MapId = uint32_t;
inline constexpr MapPointId kNoMapPoint = std::numeric_limits<MapPointId>::max();
inline constexpr KeyFrameId kNoKeyframe = std::numeric_limits<KeyFrameId>::max();

/// A keyframe: its pose, its (immutable) features, and per keypoint the map point it
/// observes. Covisibility weights count shared map points; the spanning tree links each
/// keyframe to the one it shares most with when it was connected.
struct KeyFrame {
  KeyFrameId id = 0;
  MapId map = 0;  ///< the atlas map it belongs to (its world frame)
  uint64_t frame_index = 0;
  double timestamp = 0.0;
  cubemap::Rigid3d cam_from_world;
  std::shared_ptr<const FrameFeatures> features;
  std::vector<MapPointId> points;          ///< per keypoint; kNoMapPoint where none
  std::map<KeyFrameId, int> covisibility;  ///< neighbour -> shared points
  std::optional<KeyFrameId> parent;
  std::set<KeyFrameId> children;
  std::set<KeyFrameId> loop_edges;  ///< keyframes a closed loop linked this one to
  /// For the first keyframe after a relocalization: the keyframe tracking relocalized
  /// against. Its pose came from that keyframe's place, not from the keyframe made before
  /// it, so the trajectory goes on from there (WayFrom).
  std::optional<KeyFrameId> relocalized_against;
  /// How much distances in this keyframe's frame shrank through corrections since it was
  /// made (the product of the KeyframeMove scales it took): a pose recorded relative to it
  /// has its translation divided by the change of this factor.
  double scale = 1.0;
};

/// Where a keyframe is now: its pose, and its correction scale (KeyFrame::scale).
struct KeyframePlacement {
  cubemap::Rigid3d cam_from_world;
  double scale = 1.0;
  /// The pose of a camera recorded relative to this keyframe (cam_from_keyframe) when the
  /// keyframe's scale was `scale_then`, placed where the keyframe is now.
  cubemap::Rigid3d place(const cubemap::Rigid3d& cam_from_keyframe, double scale_then) const;
};

/// A pose held relative to a keyframe (cam_from_keyframe), placed where the keyframe is now
/// (keyframe_cam_from_world) after the keyframe's frame shrank by `shrink` (distances in it
/// divided by it): the offset's translation shrinks with it. Returns cam_from_world.
cubemap::Rigid3d place_relative(cubemap::Rigid3d cam_from_keyframe, double shrink,
                                const cubemap::Rigid3d& keyframe_cam_from_world);

/// A map point: its world position and the keyframes (keypoint index) that observe it.
struct MapPoint {
  MapPointId id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  KeyFrameId reference = 0;  ///< the keyframe that created it
  std::map<KeyFrameId, size_t> observations;
  std::array<uint8_t, 32> descriptor{};  ///< the reference observation's descriptor
  int level = 0;                         ///< pyramid level of the first observation
  int face = 0;                          ///< rig face of the first observation
  double level_distance = 0.0;           ///< distance from the first observer's centre at `level`
  /// Tracking statistics (ORB-SLAM's found ratio): frames whose view the point fell in, and
  /// frames that matched it.
  uint64_t visible = 1, found = 1;
};

/// What tracking needs of a map point to search for it in a frame.
struct TrackingPointView {
  MapPointId id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::array<uint8_t, 32> descriptor{};
  int level = 0;
  double level_distance = 0.0;

  /// The pyramid level the point should appear at from a camera `distance` away: the first
  /// observation's level, shifted by how much nearer or farther the camera is (ORB-SLAM's
  /// PredictScale), clamped to [0, num_levels).
  int predicted_level(double distance, double scale_factor, int num_levels) const;
};

/// A keyframe's node in the pose graph: its pose and its edges, without features or points.
struct KeyframeNode {
  KeyFrameId id = 0;
  MapId map = 0;
  cubemap::Rigid3d cam_from_world;
  std::optional<KeyFrameId> parent;
  std::map<KeyFrameId, int> covisibility;
  std::set<KeyFrameId> loop_edges;
  std::optional<KeyFrameId> relocalized_against;  ///< KeyFrame::relocalized_against
};

/// How a keyframe moves in a correction of the map (loop closing, global BA): from `before`
/// to `after` (both cam_from_world), with distances in its camera frame shrinking by
/// 1 / scale (a similarity correction of a monocular map). A world point that moves with the
/// keyframe goes to p' = after^-1((before * p) / scale).
struct KeyframeMove {
  cubemap::Rigid3d before;
  cubemap::Rigid3d after;
  double scale = 1.0;
};

/// A correction computed on a snapshot of the map, applied in one step by
/// Map::apply_correction while the other threads went on.
struct MapCorrection {
  std::unordered_map<KeyFrameId, KeyframeMove> keyframes;  ///< moved to `after`
  std::unordered_map<MapPointId, Eigen::Vector3d> points;  ///< set to these positions
  /// Keyframes with a larger id were added after the snapshot: each follows the nearest of
  /// its ancestors in `keyframes` (its parent's parent...), or without one the listed
  /// keyframe it shares most points with, keeping its pose relative to it.
  KeyFrameId snapshot_newest = kNoKeyframe;
  /// Points not in `points` move with their reference keyframe (or, when it did not move,
  /// with the first observer that did).
  bool move_other_points = true;
};

/// The map points named in a per-keypoint list (a keyframe's or frame's `points`), in
/// keypoint order, without the kNoMapPoint entries.
std::vector<MapPointId> linked_points(const std::vector<MapPointId>& per_keypoint);
/// Per keypoint of such a list, whether it names a map point (for matching that only uses
/// keypoints with points).
std::vector<char> linked_mask(const std::vector<MapPointId>& per_keypoint);

/// Everything a Map holds, as plain values (for saving and loading a map): keyframes and
/// points in ascending ids, and the next ids to hand out. A keyframe's `points` and
/// `children` follow from the points' observations and the parents, and are rebuilt from
/// them by Map::restore.
struct MapContents {
  std::vector<KeyFrame> keyframes;
  std::vector<MapPoint> points;
  KeyFrameId next_keyframe_id = 0;
  MapPointId next_point_id = 0;
  MapId active_map = 0;  ///< the map new keyframes go to
};

/// The map shared by tracking, local mapping and loop closing: it owns every keyframe
/// and map point, as tables indexed by ids that are never reused.
///
/// Atlas: the keyframes are parted into maps (KeyFrame::map), each with its own world frame
/// and scale, sharing no point and no covisibility edge; a point belongs to its observers'
/// map. New keyframes go to the active map. Units that work around a keyframe (tracking's
/// local map, local mapping) stay in its map by following covisibility; units that take a
/// whole map (global BA, the essential graph) name it (keyframe_ids(MapId), pose_graph(MapId)).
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
  /// The checks of restore alone (what a map file's reader runs before handing it over).
  static void check_contents(const MapContents& contents);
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
  /// Fuses `drop` into `keep`: drop's observations move to keep where keep has none in that
  /// keyframe (the others are unlinked), tracking counts add up, and drop is removed.
  void merge_map_points(MapPointId keep, MapPointId drop);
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
  KeyFrame& keyframe_locked(KeyFrameId kf);
  MapPoint& point_locked(MapPointId point);
  void erase_observation_locked(MapPointId point, KeyFrameId kf);
  void remove_map_point_locked(MapPointId point);
  void add_observation_locked(MapPointId point, KeyFrameId kf, size_t keypoint);
  void merge_map_points_locked(MapPointId keep, MapPointId drop);
  std::optional<KeyframePlacement> keyframe_placement_locked(KeyFrameId kf) const;
  /// Whether a point belongs to map `map` of the atlas (its reference keyframe's).
  bool point_in_map_locked(const MapPoint& point, MapId map) const;

  mutable std::mutex mutex_;
  mutable MapUpdateGate update_gate_;
  std::unordered_map<KeyFrameId, KeyFrame> keyframes_;
  std::unordered_map<MapPointId, MapPoint> points_;
  struct RetiredKeyFrame {
    MapId map = 0;
    std::optional<KeyFrameId> parent;
    cubemap::Rigid3d cam_from_parent;  ///< or cam_from_world without a parent
    double scale = 1.0;                ///< its KeyFrame::scale when removed
    double parent_scale = 1.0;         ///< the parent's then
  };
  std::unordered_map<KeyFrameId, RetiredKeyFrame> retired_;
  /// Places the removed keyframes of `chain` (child first) from where its last one's parent is.
  static KeyframePlacement resolve_chain(const std::vector<const RetiredKeyFrame*>& chain,
                                         KeyframePlacement placement);
  KeyFrameId next_keyframe_id_ = 0;
  MapPointId next_point_id_ = 0;
  MapId active_map_ = 0;
  MapId next_map_id_ = 1;
  uint64_t epoch_ = 0;
  uint64_t corrections_ = 0;
};

}  // namespace cubemap_slam
