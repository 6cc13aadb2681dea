#pragma once

#include <unordered_map>
#include <vector>

#include "cubemap_slam/map/map.h"

namespace cubemap_slam {

/// A revisit that tracking or mapping linked to the first visit before a loop closed it
/// shows as covisible keyframes far apart along the way: this many times (or more) the
/// straight distance between them. Links within one pass measured 1.0-1.4 on the city
/// blocks and up to 3.4 in the rooms of the random population (48 seeds, ground truth); the
/// first links across a revisit, where tracking joined it to the first visit, 17-34.
inline constexpr double kJoinedWayRatio = 5.0;

/// The way drift can have built up over from one keyframe to every other: the shortest
/// along the trajectory (the keyframes in the order they were made, id by id, except that
/// the first keyframe after a relocalization follows the keyframe it was relocalized
/// against) and across the loops closed (loop edges), each step as long as the distance
/// between the keyframes' centres, map units. Covisibility does not shorten it: a revisit
/// joined to the first visit shares points with it and still holds the drift of the way
/// round.
class WayFrom {
 public:
  WayFrom(const std::vector<KeyframeNode>& nodes, KeyFrameId origin);

  /// The way to `other`; infinity when either is not in the nodes.
  double to(KeyFrameId other) const;
  /// Whether `other` is at least `ratio` times farther along the way than straight from the
  /// origin (or than the median step between consecutive keyframes, if that is larger), on
  /// a way along the trajectory only: two keyframes that see the same points are then a
  /// revisit not yet closed, not neighbours on the way. (Where the way crosses a loop
  /// closed, the revisit goes on in the map the loop corrected.)
  bool joins_a_revisit(KeyFrameId other, double ratio = kJoinedWayRatio) const;

 private:
  struct Stop {
    Eigen::Vector3d centre;
    double way = 0.0;
    bool across_loop = false;  ///< reached through a loop edge
  };
  std::unordered_map<KeyFrameId, size_t> index_;  ///< keyframe -> its stop
  std::vector<Stop> stops_;                       ///< in id order
  KeyFrameId origin_;
  double median_step_ = 0.0;
};

}  // namespace cubemap_slam
