#include "cubemap_slam/tracking/motion_model.h"

namespace cubemap_slam {

void MotionModel::update(const std::optional<cubemap::Rigid3d>& pose) {
  if (!pose) {
    last_.reset();
    velocity_.reset();
    return;
  }
  if (last_) velocity_ = *pose * last_->inverse();
  last_ = pose;
}

std::optional<cubemap::Rigid3d> MotionModel::predict() const {
  if (!last_ || !velocity_) return std::nullopt;
  return *velocity_ * *last_;
}

}  // namespace cubemap_slam
