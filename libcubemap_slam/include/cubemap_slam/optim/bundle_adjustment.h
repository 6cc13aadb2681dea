#pragma once

#include <atomic>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/optim/face_cost_functions.h"

namespace cubemap_slam {

/// Observation `observation` of point `point` in pose `pose` (indices into the problem).
struct BundleObservation {
  int pose = 0;
  int point = 0;
  FaceObservation observation;
};

/// Poses (cam_from_world), points (world) and observations; poses marked fixed do not move
/// (the gauge: fix at least one pose, two for monocular scale).
struct BundleProblem {
  std::vector<cubemap::Rigid3d> poses;
  std::vector<char> pose_fixed;
  std::vector<Eigen::Vector3d> points;
  std::vector<BundleObservation> observations;
};

struct BundleOptions {
  ResidualMetric metric = ResidualMetric::kReprojection;
  int max_iterations = 20;
  /// Stop when an iteration lowers the cost by less than this share (Ceres' default 1e-6).
  double function_tolerance = 1e-6;
  double huber_chi2 = 5.991;  ///< Huber threshold on the whitened squared error
  /// When set and true, the solver stops after the current iteration (the result so far is
  /// kept): tracking interrupts local BA this way when it has a keyframe waiting.
  const std::atomic<bool>* stop = nullptr;
  void validate() const;
};

struct BundleResult {
  bool success = false;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
};

/// Bundle adjustment of `problem` in place with per-face costs, Ceres' Schur solvers (dense
/// for up to 60 poses, sparse beyond).
BundleResult bundle_adjust(BundleProblem& problem, const BundleOptions& options = {});

}  // namespace cubemap_slam
