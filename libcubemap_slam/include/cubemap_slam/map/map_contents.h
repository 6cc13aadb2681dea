#pragma once

#include <vector>

#include "cubemap_slam/map/map_elements.h"

namespace cubemap_slam {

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

/// Whether `contents` hang together (what Map::restore and a map file's reader check first):
/// throws std::invalid_argument naming the first problem: an observation of an unknown
/// keyframe or a keypoint out of range or taken twice, a parent, neighbour or loop edge that
/// is not in the keyframe's map, a point's reference that is not in the map, a point observed
/// across maps, or ids at or past the next ids.
void check_map_contents(const MapContents& contents);

}  // namespace cubemap_slam
