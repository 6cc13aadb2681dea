#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cubemap/similarity3.h"
#include "cubemap_slam/io/tum_trajectory.h"

namespace cubemap_slam {

/// The alignment between trajectories (groundtruth_from_estimate).
using Sim3 = cubemap::Similarity3d;
using cubemap::umeyama_alignment;

/// Index pairs (estimate, ground truth) whose timestamps differ by at most max_difference,
/// each pose used once, nearest first (as evo and the TUM tools associate).
std::vector<std::pair<size_t, size_t>> associate_by_time(const Trajectory& estimate,
                                                         const Trajectory& groundtruth,
                                                         double max_difference);

struct EvaluationOptions {
  double max_time_difference = 0.01;  ///< seconds
  bool with_scale = true;             ///< 7-DoF alignment (monocular); false: 6-DoF
  double rpe_distance = 1.0;          ///< metres of ground-truth path per RPE pair
  /// groundtruth_from_estimate given instead of fitted (an estimate in the frame of an
  /// earlier run's map, placed by that run's alignment).
  std::optional<Sim3> fixed_alignment;
  void validate() const;
};

/// The paper's numbers and a few more.
struct TrajectoryEvaluation {
  size_t estimate_poses = 0, groundtruth_poses = 0, matched = 0;
  Sim3 alignment;                                                  ///< groundtruth_from_estimate
  double ate_rmse = 0, ate_mean = 0, ate_median = 0, ate_max = 0;  ///< metres
  double path_length = 0;  ///< ground truth over the matched span, metres
  double ate_rmse_percent_of_path = 0;
  size_t rpe_pairs = 0;
  double rpe_translation_percent = 0;  ///< mean translational drift per metre, %
  double rpe_rotation_deg_per_m = 0;   ///< mean rotational drift per metre
  /// The estimate's size against the truth, 100 (1 / s - 1) with s the scale of a Sim(3) fit
  /// of the matched positions (fitted also for a 6-DoF evaluation): +10 when the estimate is
  /// 10 % too large. Meaningful where the scale was measured (a rig), not for monocular runs.
  double scale_error_percent = 0;
  std::vector<double> errors;          ///< per matched pose, metres
  std::vector<std::pair<size_t, size_t>> matches;
};

/// Associates, aligns and measures. Throws std::invalid_argument when fewer than 3 poses
/// match ("no poses within max_time_difference", naming the counts).
TrajectoryEvaluation evaluate_trajectory(const Trajectory& estimate, const Trajectory& groundtruth,
                                         const EvaluationOptions& options = {});

/// The evaluation as JSON (machine readable, stable keys).
std::string evaluation_to_json(const TrajectoryEvaluation& evaluation);
/// A short human-readable table.
std::string evaluation_to_table(const TrajectoryEvaluation& evaluation);

}  // namespace cubemap_slam
