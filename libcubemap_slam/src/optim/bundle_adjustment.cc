#include "cubemap_slam/optim/bundle_adjustment.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "cubemap_slam/optim/attached_camera_cost.h"
#include "cubemap_slam/optim/pose_manifold.h"

namespace cubemap_slam {
namespace {

/// Ends the solve once *stop turns true.
class StopFlagCallback final : public ceres::IterationCallback {
 public:
  explicit StopFlagCallback(const std::atomic<bool>* stop) : stop_(stop) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return stop_->load() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* stop_;
};

/// Ends the solve once a successful iteration lowers the cost by less than `min_decrease`.
class SmallDecreaseCallback final : public ceres::IterationCallback {
 public:
  explicit SmallDecreaseCallback(double min_decrease) : min_decrease_(min_decrease) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const bool small = s.iteration > 0 && s.step_is_successful && s.cost_change < min_decrease_;
    return small ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double min_decrease_;
};

/// The free cameras' RMS distance from the centre of the one fixed pose, or nullopt when not
/// exactly one pose is fixed or no free camera is away from it.
std::optional<double> spread_from_fixed(const std::vector<cubemap::Rigid3d>& poses,
                                        const std::vector<char>& pose_fixed,
                                        Eigen::Vector3d* fixed_centre) {
  if (std::count(pose_fixed.begin(), pose_fixed.end(), 1) != 1) return std::nullopt;
  const size_t fixed = std::find(pose_fixed.begin(), pose_fixed.end(), 1) - pose_fixed.begin();
  *fixed_centre = poses[fixed].inverse().translation;
  double sum = 0.0;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!pose_fixed[i]) sum += (poses[i].inverse().translation - *fixed_centre).squaredNorm();
  }
  if (!(sum > 0.0)) return std::nullopt;
  return std::sqrt(sum);
}

/// Scales the free camera centres and every point about `centre` by `factor`.
void scale_about(const Eigen::Vector3d& centre, double factor, BundleProblem& problem) {
  for (size_t i = 0; i < problem.poses.size(); ++i) {
    if (problem.pose_fixed[i]) continue;
    cubemap::Rigid3d& pose = problem.poses[i];
    const Eigen::Vector3d camera_centre = centre + factor * (pose.inverse().translation - centre);
    pose.translation = -(pose.rotation * camera_centre);
  }
  for (Eigen::Vector3d& point : problem.points) point = centre + factor * (point - centre);
}

}  // namespace

void BundleOptions::validate() const {
  if (max_iterations < 1 || !(huber_chi2 > 0.0) || !(function_tolerance > 0.0)) {
    throw std::invalid_argument(
        "BundleOptions: max_iterations, huber_chi2 and function_tolerance must be positive");
  }
  if (!(min_cost_decrease >= 0.0))
    throw std::invalid_argument("BundleOptions: min_cost_decrease must be zero or positive");
}

BundleResult bundle_adjust(BundleProblem& problem, const BundleOptions& options) {
  options.validate();
  if (problem.pose_fixed.size() != problem.poses.size()) {
    throw std::invalid_argument("bundle_adjust: pose_fixed must have one entry per pose");
  }
  std::vector<double> poses(7 * problem.poses.size());
  for (size_t i = 0; i < problem.poses.size(); ++i)
    pose_to_parameters(problem.poses[i], &poses[7 * i]);
  std::vector<double> points(3 * problem.points.size());
  for (size_t i = 0; i < problem.points.size(); ++i) {
    Eigen::Map<Eigen::Vector3d> point(&points[3 * i]);
    point = problem.points[i];
  }
  // One robust loss for every residual (outlives the problem, which does not own it).
  ceres::HuberLoss huber(std::sqrt(options.huber_chi2));
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  for (size_t i = 0; i < problem.poses.size(); ++i) {
    ceres_problem.AddParameterBlock(&poses[7 * i], 7, make_pose_manifold(options.metric));
  }
  ceres::ParameterBlockOrdering* ordering = new ceres::ParameterBlockOrdering;
  for (const BundleObservation& o : problem.observations) {
    if (o.pose < 0 || o.pose >= static_cast<int>(problem.poses.size()) || o.point < 0 ||
        o.point >= static_cast<int>(problem.points.size())) {
      throw std::invalid_argument(
          "bundle_adjust: an observation refers to a missing pose or point");
    }
    double* pose = &poses[7 * o.pose];
    double* point = &points[3 * o.point];
    // Skip what cannot be evaluated at the start (a point behind its face).
    double residual[3];
    const double* parameters[2] = {pose, point};
    ceres::CostFunction* cost =
        o.camera_from_pose
            ? make_attached_face_cost(options.metric, o.observation, *o.camera_from_pose)
            : make_face_cost(options.metric, o.observation);
    if (!cost->Evaluate(parameters, residual, nullptr)) {
      delete cost;
      continue;
    }
    ceres_problem.AddResidualBlock(cost, &huber, pose, point);
    ordering->AddElementToGroup(point, 0);
  }
  for (size_t i = 0; i < problem.poses.size(); ++i) {
    if (!ceres_problem.HasParameterBlock(&poses[7 * i])) continue;
    ordering->AddElementToGroup(&poses[7 * i], 1);
    if (problem.pose_fixed[i]) ceres_problem.SetParameterBlockConstant(&poses[7 * i]);
  }
  Eigen::Vector3d fixed_centre;
  const std::optional<double> spread_before =
      spread_from_fixed(problem.poses, problem.pose_fixed, &fixed_centre);
  BundleResult result;
  if (ceres_problem.NumResidualBlocks() == 0) {
    delete ordering;
    return result;
  }
  ceres::Solver::Options solver;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  // The reduced camera system of a local BA is small: dense Cholesky beats sparse there.
  constexpr size_t kDenseSchurMaxPoses = 60;
  solver.linear_solver_type =
      problem.poses.size() <= kDenseSchurMaxPoses ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  solver.linear_solver_ordering.reset(ordering);
  solver.num_threads = 1;
  StopFlagCallback stop_callback(options.stop);
  if (options.stop) solver.callbacks.push_back(&stop_callback);
  SmallDecreaseCallback small_decrease_callback(options.min_cost_decrease);
  if (options.min_cost_decrease > 0.0) solver.callbacks.push_back(&small_decrease_callback);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &ceres_problem, &summary);
  result.success = summary.IsSolutionUsable();
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  if (!result.success) return result;
  for (size_t i = 0; i < problem.poses.size(); ++i)
    problem.poses[i] = pose_from_parameters(&poses[7 * i]);
  for (size_t i = 0; i < problem.points.size(); ++i) {
    problem.points[i] = Eigen::Map<const Eigen::Vector3d>(&points[3 * i]);
  }
  if (spread_before) {
    Eigen::Vector3d unused;
    const std::optional<double> spread_after =
        spread_from_fixed(problem.poses, problem.pose_fixed, &unused);
    if (spread_after) {
      result.scale_change = *spread_after / *spread_before;
      if (options.keep_scale) scale_about(fixed_centre, 1.0 / result.scale_change, problem);
    }
  }
  return result;
}

}  // namespace cubemap_slam
