#pragma once

#include <Eigen/Core>
#include <unordered_map>

#include "cubemap/rigid3.h"
#include "cubemap_slam/map/map_elements.h"

namespace cubemap_slam {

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

}  // namespace cubemap_slam
