#include "cubemap_slam/tracking/motion_model.h"

#include <Eigen/Geometry>

namespace cubemap_slam {
namespace {

/// The motion `m` scaled by f: rotation angle times f about the same axis, translation times f.
cubemap::Rigid3d scaled(const cubemap::Rigid3d& m, double f) {
  const Eigen::AngleAxisd aa(m.rotation);
  return cubemap::Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(aa.angle() * f, aa.axis())),
                          m.translation * f);
}

}  // namespace

void MotionModel::update(const std::optional<cubemap::Rigid3d>& pose) {
  if (!pose) {
    last_.reset();
    velocity_.reset();
    last_time_.reset();
    return;
  }
  if (last_) velocity_ = *pose * last_->inverse();
  last_ = pose;
  last_time_.reset();
  interval_ = 0.0;
}

void MotionModel::update(const std::optional<cubemap::Rigid3d>& pose, double timestamp) {
  if (!pose) {
    update(std::nullopt);
    return;
  }
  const std::optional<double> previous = last_time_;
  const bool had_last = last_.has_value();
  update(pose);
  if (had_last && previous && timestamp > *previous) {
    interval_ = timestamp - *previous;
  } else if (had_last) {
    velocity_.reset();  // no usable interval: the velocity is unknown
  }
  last_time_ = timestamp;
}

double MotionModel::intervals_until(double timestamp) const {
  if (!last_time_ || interval_ <= 0.0) return 1.0;
  return (timestamp - *last_time_) / interval_;
}

std::optional<cubemap::Rigid3d> MotionModel::predict() const {
  if (!last_ || !velocity_) return std::nullopt;
  return *velocity_ * *last_;
}

std::optional<cubemap::Rigid3d> MotionModel::predict(double timestamp) const {
  if (!last_ || !velocity_) return std::nullopt;
  if (!last_time_ || interval_ <= 0.0) return predict();
  const double f = intervals_until(timestamp);
  if (!(f > 0.0)) return *last_;
  return scaled(*velocity_, f) * *last_;
}

}  // namespace cubemap_slam
