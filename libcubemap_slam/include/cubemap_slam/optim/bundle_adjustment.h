#pragma once

#include <atomic>
#include <optional>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/optim/face_cost_functions.h"

namespace cubemap_slam {

/// Observation `observation` of point `point` in pose `pose` (indices into the problem).
struct BundleObservation {
  int pose = 0;
  int point = 0;
  FaceObservation observation;
  /// Set: the measurement is of a camera rigidly attached to the pose's (a rig's other
  /// camera), at camera_from_pose (AttachedCameraCost).
  std::optional<cubemap::Rigid3d> camera_from_pose;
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
  /// Stop when a successful iteration lowers the cost (half the sum of the robustified
  /// whitened squared errors) by less than this, in absolute terms (0: no such stop). Beside
  /// the relative function_tolerance: what one iteration still gains of a converged solve is
  /// a small absolute amount whatever the problem's size.
  double min_cost_decrease = 0.0;
  double huber_chi2 = 5.991;  ///< Huber threshold on the whitened squared error
  /// When set and true, the solver stops after the current iteration (the result so far is
  /// kept): tracking interrupts local BA this way when it has a keyframe waiting.
  const std::atomic<bool>* stop = nullptr;
  /// With exactly one pose fixed the map's scale is free: scaling every point and free camera
  /// centre about the fixed camera's centre leaves every residual as it was. The solver's
  /// damping shrinks as it converges and the scale can then wander (a global BA of a 121-keyframe
  /// map shrank it to 0.18 in one of eight runs of one sequence). When true, the result is
  /// scaled back about the fixed camera's centre so that the free cameras' RMS distance from it
  /// is what it was: the same residuals, the scale kept. The global BA sets it; local BAs (their
  /// first windows have one fixed keyframe, and changed the scale by at most 2.5 % on the fault
  /// test's room) and the initializer's leave it off.
  bool keep_scale = false;
  void validate() const;
};

struct BundleResult {
  bool success = false;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  /// The free cameras' RMS distance from the one fixed camera after the solve over before it
  /// (1 when not measured: no or several fixed poses). With keep_scale it was undone.
  double scale_change = 1.0;
};

/// Bundle adjustment of `problem` in place with per-face costs, Ceres' Schur solvers (dense
/// for up to 60 poses, sparse beyond). The faces share one centre (a central camera), so with
/// one fixed pose the scale is a gauge of the problem (see BundleOptions::keep_scale).
BundleResult bundle_adjust(BundleProblem& problem, const BundleOptions& options = {});

}  // namespace cubemap_slam
