#pragma once

#include <optional>

#include "cubemap/rigid3.h"

namespace cubemap_slam {

/// Constant-velocity prediction of the next camera pose from the last two tracked ones:
/// velocity = last * previous^-1 (both cam_from_world), next = velocity * last. With
/// timestamps, the velocity is per time: a prediction dt after the last pose applies the
/// motion of the last interval scaled to dt (rotation angle and translation alike), so frames
/// that arrive late, after a gap or after frames that could not be tracked, are predicted
/// where the camera went meanwhile at the same speed.
class MotionModel {
 public:
  /// Records a tracked pose; forgets the velocity when `pose` is empty (tracking lost).
  void update(const std::optional<cubemap::Rigid3d>& cam_from_world);
  void update(const std::optional<cubemap::Rigid3d>& cam_from_world, double timestamp);
  /// The predicted pose of the next frame; empty without two consecutive tracked poses.
  std::optional<cubemap::Rigid3d> predict() const;
  /// The predicted pose at `timestamp` (as predict() when the poses had no timestamps).
  std::optional<cubemap::Rigid3d> predict(double timestamp) const;
  /// The last pose moved (the map under it was corrected); the velocity, relative to the
  /// camera, stays.
  void move_last(const cubemap::Rigid3d& cam_from_world) {
    if (last_) last_ = cam_from_world;
  }
  bool has_velocity() const { return velocity_.has_value(); }
  /// Time from the last pose to `timestamp` over the velocity's interval (1 without times).
  double intervals_until(double timestamp) const;

 private:
  std::optional<cubemap::Rigid3d> last_;
  std::optional<cubemap::Rigid3d> velocity_;
  std::optional<double> last_time_;
  double interval_ = 0.0;  ///< of the velocity, seconds; 0 without timestamps
};

}  // namespace cubemap_slam
