#pragma once

#include <optional>

#include "cubemap/rigid3.h"

namespace cubemap_slam {

/// Constant-velocity prediction of the next camera pose from the last two tracked ones:
/// velocity = last * previous^-1 (both cam_from_world), next = velocity * last.
class MotionModel {
 public:
  /// Records a tracked pose; forgets the velocity when `pose` is empty (tracking lost).
  void update(const std::optional<cubemap::Rigid3d>& cam_from_world);
  /// The predicted pose of the next frame; empty without two consecutive tracked poses.
  std::optional<cubemap::Rigid3d> predict() const;
  bool has_velocity() const { return velocity_.has_value(); }

 private:
  std::optional<cubemap::Rigid3d> last_;
  std::optional<cubemap::Rigid3d> velocity_;
};

}  // namespace cubemap_slam
