#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "cubemap_slam/map/map_elements.h"

namespace cubemap_slam {

/// How far the camera can have gone in a time, from its top speed: factor x top speed x
/// (time + slack_s). What relocalization (CameraReach) and map merging (check_merge_reach)
/// hold a pose to; the figures were chosen on the random population (docs/results.md).
struct ReachModel {
  double factor = 1.5;
  double slack_s = 0.25;
  double distance(double top_speed, double seconds) const {
    return factor * top_speed * (seconds + slack_s);
  }
};

/// The highest speed between consecutive samples (time, camera centre) in time order: the
/// top speed a ReachModel takes.
template <typename Samples>
double top_speed(const Samples& samples) {
  double top = 0.0;
  for (size_t i = 1; i < samples.size(); ++i) {
    const double dt = samples[i].first - samples[i - 1].first;
    if (dt > 0) top = std::max(top, (samples[i].second - samples[i - 1].second).norm() / dt);
  }
  return top;
}

/// When a relocalized pose is a jump, and what support a jump needs.
struct CameraReachOptions {
  /// A relocalization farther from the last tracked pose than the camera could have gone
  /// (the reach of its recent top speed over the time lost) is a jump: it is accepted only
  /// on decisive evidence, since repeated structure elsewhere in the map can verify on its
  /// own (a kidnapped camera still relocalizes, on strong support).
  ReachModel reach;
  size_t jump_min_inliers = 150;  ///< of the relocalized pose, for a jump
  /// A relocalization within reach (as above) of one refused as a jump less than this long
  /// before is the same jump: a look-alike place verifies frame after frame as the camera
  /// moves on, and the reach from the last tracked pose grows until it takes the place in
  /// (a wrong pose 13 m off was accepted so, 1.4 s after the loss, where the look-alike had
  /// been refused on each of the 27 frames before).
  double refused_jump_memory_s = 1.0;
  double jump_min_inlier_ratio = 0.12;  ///< of the local map's points in view, for a jump
};

/// A relocalized pose to weigh: where it puts the camera, when, in which map, on what support.
struct RelocalizedPose {
  double timestamp = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  /// The map it landed in when that is not the active one (the camera was tracked there
  /// before, or never was).
  std::optional<MapId> other_map;
  size_t inliers = 0;            ///< of the relocalized pose
  double local_map_ratio = 0.0;  ///< inliers / points in view of the local map's check
};

/// Where the camera was seen last, per map of the atlas, and whether a relocalized pose lies
/// within its reach from there (the relocalization state of the tracker). The centres of the
/// last frames tracked in the active map give the camera's top speed; those of the other maps
/// are kept as tracking left them, and a map the camera was never in is out of reach.
class CameraReach {
 public:
  explicit CameraReach(const CameraReachOptions& options = {}) : options_(options) {}

  /// A frame tracked (or confirmed) in the active map at this time and camera centre.
  void remember(double timestamp, const Eigen::Vector3d& centre);
  /// Tracking leaves the active map `left` for another (a new map, a relocalization there):
  /// its centres are kept for a later return.
  void leave(MapId left);
  /// Tracking goes on in `entered`, whose centres it takes up (none: the frames to come).
  void enter(MapId entered);
  /// The maps moved under the camera (a correction, a merge): every centre is in an old frame.
  void forget_all();
  /// Forgets the active map's centres (a reset of the tracker in it).
  void forget_active() {
    recent_.clear();
    refused_.reset();
  }
  /// A recovery confirmed: the jump refused before it is no longer the same one.
  void recovery_confirmed() { refused_.reset(); }

  /// Empty when `pose` may be accepted; otherwise why not (a jump without decisive support).
  /// A jump refused in the active map is remembered (a place that keeps verifying near it is
  /// the same jump).
  std::optional<std::string> refuse(const RelocalizedPose& pose);

 private:
  using Centres = std::deque<std::pair<double, Eigen::Vector3d>>;
  CameraReachOptions options_;
  Centres recent_;                                             ///< of the active map, oldest first
  std::map<MapId, Centres> other_maps_;                        ///< as tracking left them
  std::optional<std::pair<double, Eigen::Vector3d>> refused_;  ///< time and centre
};

}  // namespace cubemap_slam
