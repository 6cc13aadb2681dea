#pragma once

#include <unordered_map>

#include "cubemap_slam/map/map_elements.h"

namespace cubemap_slam {

/// The tables of a Map: keyframes and map points by id, the observations that link them
/// (kept both ways: a keyframe's `points` and a point's `observations`), and the next ids.
/// A plain value without locking: Map owns one and guards it with its mutex.
///
/// Throwing members throw std::invalid_argument for an unknown id and leave the tables as
/// they were.
class MapStore {
 public:
  using KeyFrames = std::unordered_map<KeyFrameId, KeyFrame>;
  using Points = std::unordered_map<MapPointId, MapPoint>;

  /// Adds `kf` under the next keyframe id (its `points` sized to its features, all empty);
  /// returns that id.
  KeyFrameId add_keyframe(KeyFrame kf);
  /// Adds a point at `position` made by keyframe `reference` (throws if unknown).
  MapPointId add_point(const Eigen::Vector3d& position, KeyFrameId reference);

  /// Links keypoint `keypoint` of `kf` with `point`. Throws for a keypoint out of range or
  /// already linked, or a point kf already observes. The point's first observation sets its
  /// descriptor, level, face and distance.
  void link(MapPointId point, KeyFrameId kf, size_t keypoint);
  /// Whether link() would succeed.
  bool can_link(MapPointId point, KeyFrameId kf, size_t keypoint) const;
  /// Unlinks `point` from `kf` (nothing if not linked); a point left unobserved is removed.
  void unlink(MapPointId point, KeyFrameId kf);
  /// Removes a point and every observation of it.
  void remove_point(MapPointId point);
  /// Fuses `drop` into `keep`: drop's observations go to keep where keep has none in that
  /// keyframe, tracking counts add up, and drop is removed.
  void merge_points(MapPointId keep, MapPointId drop);
  /// Unlinks every point of `kf` (points left unobserved go) and removes it from the table;
  /// its graph links are the caller's (detach_keyframe).
  void remove_keyframe(KeyFrameId kf);
  /// Empties the tables; ids are not reused.
  void clear();
  /// Replaces the tables (restored contents); the next ids as given.
  void replace(KeyFrames keyframes, Points points, KeyFrameId next_keyframe_id,
               MapPointId next_point_id);

  KeyFrame& keyframe(KeyFrameId kf);  ///< throws if unknown
  const KeyFrame& keyframe(KeyFrameId kf) const;
  MapPoint& point(MapPointId point);  ///< throws if unknown
  const MapPoint& point(MapPointId point) const;
  const KeyFrame* find_keyframe(KeyFrameId kf) const;  ///< null if unknown
  const MapPoint* find_point(MapPointId point) const;  ///< null if unknown

  /// The tables, for reading and for members that change keyframes' or points' own values
  /// (poses, positions, maps, edges): links between them change only through the members
  /// above.
  KeyFrames& keyframes() { return keyframes_; }
  const KeyFrames& keyframes() const { return keyframes_; }
  Points& points() { return points_; }
  const Points& points() const { return points_; }
  KeyFrameId next_keyframe_id() const { return next_keyframe_id_; }
  MapPointId next_point_id() const { return next_point_id_; }

 private:
  KeyFrames keyframes_;
  Points points_;
  KeyFrameId next_keyframe_id_ = 0;
  MapPointId next_point_id_ = 0;
};

}  // namespace cubemap_slam
