#include "cubemap_slam/optim/pose_optimization.h"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "cubemap_slam/optim/attached_camera_cost.h"
#include "cubemap_slam/optim/pose_manifold.h"

namespace cubemap_slam {

void PoseOptimizationOptions::validate() const {
  if (rounds < 1 || iterations_per_round < 1 || !(chi2 > 0.0)) {
    throw std::invalid_argument(
        "PoseOptimizationOptions: rounds, iterations and chi2 must be positive");
  }
}

namespace {

// Squared residual of a pose-only cost at the 7 pose parameters; infinite when the cost
// cannot be evaluated (the point behind its face).
double squared_error(const ceres::CostFunction& cost, const double* pose) {
  double residual[3] = {0, 0, 0};
  const double* parameters[1] = {pose};
  if (!cost.Evaluate(parameters, residual, nullptr)) return std::numeric_limits<double>::infinity();
  return residual[0] * residual[0] + residual[1] * residual[1] + residual[2] * residual[2];
}

}  // namespace

double whitened_squared_error(ResidualMetric metric, const cubemap::Rigid3d& cam_from_world,
                              const PointObservation& o) {
  double pose[7];
  pose_to_parameters(o.camera_from_pose ? *o.camera_from_pose * cam_from_world : cam_from_world,
                     pose);
  if (metric == ResidualMetric::kReprojection)  // on the stack: map culling calls this per point
    return squared_error(FaceReprojectionPoseCost(o.observation, o.point_world), pose);
  const std::unique_ptr<ceres::CostFunction> cost(
      make_face_pose_cost(metric, o.observation, o.point_world));
  return squared_error(*cost, pose);
}

PoseOptimizationResult optimize_pose(const cubemap::Rigid3d& initial,
                                     const std::vector<PointObservation>& observations,
                                     const PoseOptimizationOptions& options) {
  options.validate();
  PoseOptimizationResult result;
  result.cam_from_world = initial;
  double pose[7];
  pose_to_parameters(initial, pose);
  // One cost per observation, shared by every round's problem and by the inlier decisions.
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  for (const PointObservation& o : observations) {
    costs.emplace_back(o.camera_from_pose
                           ? make_attached_face_pose_cost(options.metric, o.observation,
                                                          o.point_world, *o.camera_from_pose)
                           : make_face_pose_cost(options.metric, o.observation, o.point_world));
  }
  // Points behind their face at the start cannot be evaluated: outliers until re-decided.
  result.inliers.resize(observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    result.inliers[i] = std::isfinite(squared_error(*costs[i], pose));
  }
  ceres::HuberLoss huber(std::sqrt(options.chi2));  // shared by the robust rounds' residuals
  for (int round = 0; round < options.rounds; ++round) {
    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddParameterBlock(pose, 7, make_pose_manifold(options.metric));
    int used = 0;
    const bool robust = round < options.rounds - 1;
    for (size_t i = 0; i < observations.size(); ++i) {
      if (!result.inliers[i]) continue;
      problem.AddResidualBlock(costs[i].get(), robust ? &huber : nullptr, pose);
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
    for (size_t i = 0; i < observations.size(); ++i) {
      result.inliers[i] = squared_error(*costs[i], pose) <= options.chi2;
    }
  }
  result.cam_from_world = pose_from_parameters(pose);
  result.num_inliers = 0;
  for (char inlier : result.inliers) result.num_inliers += inlier;
  result.success = result.num_inliers >= 3;
  return result;
}

}  // namespace cubemap_slam
