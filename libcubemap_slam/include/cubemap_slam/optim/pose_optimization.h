#pragma once

#include <optional>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/optim/face_cost_functions.h"

namespace cubemap_slam {

/// A map point seen in the frame being tracked: by the camera whose pose is optimised, or
/// by a rig's camera attached to it at camera_from_pose.
struct PointObservation {
  Eigen::Vector3d point_world;
  FaceObservation observation;
  std::optional<cubemap::Rigid3d> camera_from_pose;
};

/// After ORB-SLAM's Optimizer::PoseOptimization: rounds of Levenberg-Marquardt, re-deciding
/// inliers by chi2 after each, with the Huber loss dropped in the last round.
struct PoseOptimizationOptions {
  ResidualMetric metric = ResidualMetric::kReprojection;
  int rounds = 4;
  int iterations_per_round = 10;
  double chi2 = 5.991;  ///< 95 % of chi2 with 2 degrees of freedom (whitened r_u)
  void validate() const;
};

struct PoseOptimizationResult {
  cubemap::Rigid3d cam_from_world;
  std::vector<char> inliers;  ///< per observation
  size_t num_inliers = 0;
  bool success = false;  ///< false: too few inliers (fewer than 3) or the solver failed
};

/// Optimises cam_from_world alone against fixed points (the tracking step).
PoseOptimizationResult optimize_pose(const cubemap::Rigid3d& initial_cam_from_world,
                                     const std::vector<PointObservation>& observations,
                                     const PoseOptimizationOptions& options = {});

/// The whitened squared error of an observation for a pose (infinite when the point is behind
/// the measured face), in the metric's units.
double whitened_squared_error(ResidualMetric metric, const cubemap::Rigid3d& cam_from_world,
                              const PointObservation& observation);

}  // namespace cubemap_slam
