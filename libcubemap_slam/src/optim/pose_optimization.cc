#include "cubemap_slam/optim/pose_optimization.h"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "cubemap_slam/optim/pose_manifold.h"

namespace cubemap_slam {

void PoseOptimizationOptions::validate() const {
  if (rounds < 1 || iterations_per_round < 1 || !(chi2 > 0.0)) {
    throw std::invalid_argument(
        "PoseOptimizationOptions: rounds, iterations and chi2 must be positive");
  }
}

double whitened_squared_error(ResidualMetric metric, const cubemap::Rigid3d& cam_from_world,
                              const PointObservation& o) {
  double pose[7];
  pose_to_parameters(cam_from_world, pose);
  const std::unique_ptr<ceres::CostFunction> cost(
      make_face_pose_cost(metric, o.observation, o.point_world));
  double residual[3] = {0, 0, 0};
  const double* parameters[1] = {pose};
  if (!cost->Evaluate(parameters, residual, nullptr))
    return std::numeric_limits<double>::infinity();
  return residual[0] * residual[0] + residual[1] * residual[1] + residual[2] * residual[2];
}

PoseOptimizationResult optimize_pose(const cubemap::Rigid3d& initial,
                                     const std::vector<PointObservation>& observations,
                                     const PoseOptimizationOptions& options) {
  options.validate();
  PoseOptimizationResult result;
  result.cam_from_world = initial;
  result.inliers.assign(observations.size(), 1);
  double pose[7];
  pose_to_parameters(initial, pose);
  for (int round = 0; round < options.rounds; ++round) {
    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddParameterBlock(pose, 7, new PoseManifold);
    int used = 0;
    const bool robust = round < options.rounds - 1;
    for (size_t i = 0; i < observations.size(); ++i) {
      if (!result.inliers[i]) continue;
      // Points behind their face cannot be evaluated: they are outliers for this round.
      if (!std::isfinite(whitened_squared_error(options.metric, pose_from_parameters(pose),
                                                observations[i]))) {
        result.inliers[i] = 0;
        continue;
      }
      problem.AddResidualBlock(make_face_pose_cost(options.metric, observations[i].observation,
                                                   observations[i].point_world),
                               robust ? new ceres::HuberLoss(std::sqrt(options.chi2)) : nullptr,
                               pose);
      ++used;
    }
    if (used < 3) {
      result.success = false;
      return result;
    }
    ceres::Solver::Options solver;
    solver.max_num_iterations = options.iterations_per_round;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    if (!summary.IsSolutionUsable()) return result;
    // Re-decide every observation, the rejected ones included (they may come back).
    const cubemap::Rigid3d current = pose_from_parameters(pose);
    for (size_t i = 0; i < observations.size(); ++i) {
      result.inliers[i] =
          whitened_squared_error(options.metric, current, observations[i]) <= options.chi2;
    }
  }
  result.cam_from_world = pose_from_parameters(pose);
  result.num_inliers = 0;
  for (char inlier : result.inliers) result.num_inliers += inlier;
  result.success = result.num_inliers >= 3;
  return result;
}

}  // namespace cubemap_slam
