#include "cubemap_slam/synth/smooth_trajectory.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cubemap_slam::synth {

CubicBSpline::CubicBSpline(std::vector<Eigen::VectorXd> control, bool closed)
    : control_(std::move(control)), closed_(closed) {
  if (control_.size() < 4) throw std::invalid_argument("a cubic B-spline needs 4 control vectors");
}

double CubicBSpline::segments() const {
  return closed_ ? static_cast<double>(control_.size()) : static_cast<double>(control_.size() - 3);
}

Eigen::VectorXd CubicBSpline::evaluate(double s) const {
  const int n = static_cast<int>(control_.size());
  int segment;
  double u;
  if (closed_) {
    const double wrapped = s - std::floor(s / n) * n;
    segment = std::min(static_cast<int>(wrapped), n - 1);
    u = wrapped - segment;
  } else {
    const double clamped = std::clamp(s, 0.0, segments());
    segment = std::min(static_cast<int>(clamped), n - 4);
    u = clamped - segment;
  }
  auto at = [&](int i) -> const Eigen::VectorXd& {
    return control_[closed_ ? ((i % n) + n) % n : i];
  };
  const double u2 = u * u, u3 = u2 * u;
  const double b0 = (1 - 3 * u + 3 * u2 - u3) / 6.0;
  const double b1 = (4 - 6 * u2 + 3 * u3) / 6.0;
  const double b2 = (1 + 3 * u + 3 * u2 - 3 * u3) / 6.0;
  const double b3 = u3 / 6.0;
  return b0 * at(segment) + b1 * at(segment + 1) + b2 * at(segment + 2) + b3 * at(segment + 3);
}

cubemap::Rigid3d camera_pose(const Eigen::Vector3d& position, double yaw, double pitch,
                             double roll) {
  Eigen::Matrix3d base;
  // Columns: camera x (right), y (down), z (forward) in the world.
  base.col(0) = Eigen::Vector3d(std::sin(yaw), -std::cos(yaw), 0.0);
  base.col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);
  base.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Matrix3d r = base *
                            Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return cubemap::Rigid3d(r, position);
}

cubemap::Rigid3d CameraPath::world_from_cam(double time) const {
  const Eigen::VectorXd v = spline_.evaluate(time / segment_duration_);
  return camera_pose(v.head<3>(), std::atan2(v(4), v(3)), v(5), v(6));
}

cubemap::Rigid3d SpinStart::world_from_cam(const CameraPath& path, double time) const {
  if (!(time < seconds)) return path.world_from_cam(time - seconds);
  const cubemap::Rigid3d start = path.world_from_cam(0.0);
  const Eigen::AngleAxisd turn(rate * (time - seconds), Eigen::Vector3d::UnitZ());
  return cubemap::Rigid3d(Eigen::Quaterniond(turn) * start.rotation, start.translation);
}

}  // namespace cubemap_slam::synth
