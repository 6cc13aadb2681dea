#pragma once

#include <optional>
#include <vector>

#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"

namespace cubemap_slam {

/// The part of the map a frame is tracked against (ORB-SLAM's local map): the keyframes
/// that observe its matched points, their best covisible neighbours, and their points.
struct LocalMap {
  std::vector<KeyFrameId> keyframes;
  std::vector<MapPointId> points;
  std::optional<KeyFrameId> reference;  ///< the keyframe sharing most points with the frame
};

struct LocalMapOptions {
  size_t max_keyframes = 60;
  size_t neighbours_per_keyframe = 10;
};

/// The local map of `frame` from its current matches; `fallback` joins (and is the reference
/// when nothing is shared) so that a frame that lost its matches still has a map to search.
LocalMap build_local_map(const Map& map, const Frame& frame, std::optional<KeyFrameId> fallback,
                         const LocalMapOptions& options = {});

}  // namespace cubemap_slam
