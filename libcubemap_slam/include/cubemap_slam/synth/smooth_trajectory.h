#pragma once

#include <Eigen/Core>
#include <vector>

#include "cubemap/rigid3.h"

namespace cubemap_slam::synth {

/// A uniform cubic B-spline through (near) its control vectors: C2 everywhere. A closed
/// spline wraps around its control polygon; an open one runs from the second to the
/// second-last control vector.
class CubicBSpline {
 public:
  CubicBSpline(std::vector<Eigen::VectorXd> control, bool closed);
  /// The curve at parameter s in [0, segments()] (clamped for an open spline, wrapped for a
  /// closed one).
  Eigen::VectorXd evaluate(double s) const;
  double segments() const;

 private:
  std::vector<Eigen::VectorXd> control_;
  bool closed_;
};

/// Camera pose in a z-up world from a position and heading (yaw about +z, 0 looking along
/// +x), then pitch (about the camera's x, positive looks up) and roll (about its z). The
/// camera frame is x right, y down, z forward.
cubemap::Rigid3d camera_pose(const Eigen::Vector3d& position, double yaw, double pitch,
                             double roll);

/// A camera path over time: a B-spline of (x, y, z, cos yaw, sin yaw, pitch, roll) with one
/// segment every `segment_duration` seconds (the heading as a vector keeps closed loops that
/// turn through 2 pi periodic).
class CameraPath {
 public:
  CameraPath(CubicBSpline spline, double segment_duration)
      : spline_(std::move(spline)), segment_duration_(segment_duration) {}
  cubemap::Rigid3d world_from_cam(double time) const;
  /// The time the path takes to run once through its segments.
  double duration() const { return spline_.segments() * segment_duration_; }

 private:
  CubicBSpline spline_;
  double segment_duration_;
};

/// A turn in place before a path: for `seconds` the camera stands at the path's start and
/// turns about the world's vertical through its centre at `rate` (radians per second,
/// positive: counter-clockwise seen from above), arriving at the path's start pose at time
/// `seconds`; then it follows the path, delayed by `seconds`. A pure rotation (no parallax for
/// a central camera) to start a sequence from.
struct SpinStart {
  double seconds = 0.0;
  double rate = 0.0;
  cubemap::Rigid3d world_from_cam(const CameraPath& path, double time) const;
};

}  // namespace cubemap_slam::synth
