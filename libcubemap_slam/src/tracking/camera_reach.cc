#include "cubemap_slam/tracking/camera_reach.h"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace cubemap_slam {

void CameraReach::remember(double timestamp, const Eigen::Vector3d& centre) {
  recent_.emplace_back(timestamp, centre);
  while (recent_.size() > 30) recent_.pop_front();
}

void CameraReach::leave(MapId left) {
  if (!recent_.empty()) other_maps_[left] = recent_;
  recent_.clear();
  refused_.reset();
}

void CameraReach::enter(MapId entered) {
  other_maps_.erase(entered);
  recent_.clear();  // the left map's centres are in another frame
}

void CameraReach::forget_all() {
  recent_.clear();
  other_maps_.clear();
  refused_.reset();
}

std::optional<std::string> CameraReach::refuse(const RelocalizedPose& pose) {
  static const Centres kNone;
  const Centres* centres = &recent_;
  if (pose.other_map) {
    const auto it = other_maps_.find(*pose.other_map);
    centres = it != other_maps_.end() ? &it->second : &kNone;
  }
  const bool never_there = pose.other_map && centres->empty();
  if (centres->empty() && !never_there) return std::nullopt;  // nothing to weigh it against
  double moved = std::numeric_limits<double>::infinity(), reach = 0.0;
  bool follows_refused = false;
  if (!never_there) {
    // How far could the camera have gone since it was last tracked (there)?
    const Centres& c = *centres;
    const double speed = top_speed(c);
    const auto reach_after = [&](double since) {
      return options_.reach.distance(speed, std::max(0.0, pose.timestamp - since));
    };
    reach = reach_after(c.back().first);
    moved = (pose.centre - c.back().second).norm();
    // A place refused as a jump that keeps verifying is where the camera seems to go on from
    // it, and the reach from the last pose grows until it takes the place in: still the jump.
    follows_refused = !pose.other_map && refused_ &&
                      pose.timestamp - refused_->first <= options_.refused_jump_memory_s &&
                      (pose.centre - refused_->second).norm() <= reach_after(refused_->first);
  }
  const bool jump = never_there || moved > reach || follows_refused;
  if (!jump || (pose.inliers >= options_.jump_min_inliers &&
                pose.local_map_ratio >= options_.jump_min_inlier_ratio))
    return std::nullopt;
  char note[256];
  if (never_there)
    std::snprintf(note, sizeof(note),
                  "relocalized in a map the camera was never in without decisive support "
                  "(%zu inliers, %.0f %% of the local map)",
                  pose.inliers, 100.0 * pose.local_map_ratio);
  else
    std::snprintf(note, sizeof(note),
                  "relocalized %.1f m from the last pose (reach %.1f m)%s without decisive "
                  "support (%zu inliers, %.0f %% of the local map) at (%.2f %.2f %.2f)",
                  moved, reach, follows_refused ? ", on from a refused jump," : "", pose.inliers,
                  100.0 * pose.local_map_ratio, pose.centre.x(), pose.centre.y(), pose.centre.z());
  if (!pose.other_map) refused_.emplace(pose.timestamp, pose.centre);
  return std::string(note);
}

}  // namespace cubemap_slam
