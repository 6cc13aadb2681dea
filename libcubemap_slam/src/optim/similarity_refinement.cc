#include "cubemap_slam/optim/similarity_refinement.h"

#include "cubemap_slam/optim/pose_manifold.h"

#include <cmath>

namespace cubemap_slam {
namespace {

// Whitened squared errors of a match under (q, t, log s) in both keyframes; false behind a face.
bool match_errors(const double* sim3, const double* log_scale, const SimilarityMatch& m, double* e1,
                  double* e2) {
  double r[2];
  if (!FaceReprojectionInverseSim3Functor(m.observation1, m.point2)(sim3, log_scale, r))
    return false;
  *e1 = r[0] * r[0] + r[1] * r[1];
  if (!FaceReprojectionSim3Functor(m.observation2, m.point1)(sim3, log_scale, r)) return false;
  *e2 = r[0] * r[0] + r[1] * r[1];
  return true;
}

}  // namespace

SimilarityRefinementResult refine_similarity(const cubemap::Similarity3d& initial,
                                             const std::vector<SimilarityMatch>& matches,
                                             const SimilarityRefinementOptions& options) {
  SimilarityRefinementResult result;
  result.cam2_from_cam1 = initial;
  result.inliers.assign(matches.size(), 1);
  if (matches.size() < 3 || !(initial.scale > 0.0)) return result;
  const Eigen::Quaterniond q0 = initial.rotation.normalized();
  double sim3[7] = {q0.x(),
                    q0.y(),
                    q0.z(),
                    q0.w(),
                    initial.translation.x(),
                    initial.translation.y(),
                    initial.translation.z()};
  double log_scale[1] = {options.fix_scale ? 0.0 : std::log(initial.scale)};
  const auto current = [&]() {
    return cubemap::Similarity3d(std::exp(log_scale[0]),
                                 Eigen::Quaterniond(sim3[3], sim3[0], sim3[1], sim3[2]),
                                 Eigen::Vector3d(sim3[4], sim3[5], sim3[6]));
  };
  const auto classify = [&]() {
    result.num_inliers = 0;
    const cubemap::Similarity3d s = current();
    for (size_t i = 0; i < matches.size(); ++i) {
      double e1 = 0, e2 = 0;
      const double carried = (s * matches[i].point1).norm(), own = matches[i].point2.norm();
      result.inliers[i] = match_errors(sim3, log_scale, matches[i], &e1, &e2) &&
                          e1 < options.chi2 && e2 < options.chi2 &&
                          carried < options.max_depth_ratio * own &&
                          own < options.max_depth_ratio * carried;
      result.num_inliers += result.inliers[i];
    }
  };
  for (int round = 0; round < options.rounds; ++round) {
    ceres::Problem problem;
    // (q, t) laid out as a pose: PoseManifold's left perturbation moves it.
    problem.AddParameterBlock(sim3, 7, new PoseManifold());
    problem.AddParameterBlock(log_scale, 1);
    if (options.fix_scale) problem.SetParameterBlockConstant(log_scale);
    size_t used = 0;
    for (size_t i = 0; i < matches.size(); ++i) {
      if (!result.inliers[i]) continue;
      double e1 = 0, e2 = 0;
      if (!match_errors(sim3, log_scale, matches[i], &e1, &e2) || e1 > options.max_start_chi2 ||
          e2 > options.max_start_chi2)
        continue;
      problem.AddResidualBlock(
          FaceReprojectionInverseSim3Functor::Create(matches[i].observation1, matches[i].point2),
          new ceres::HuberLoss(std::sqrt(options.chi2)), sim3, log_scale);
      problem.AddResidualBlock(
          FaceReprojectionSim3Functor::Create(matches[i].observation2, matches[i].point1),
          new ceres::HuberLoss(std::sqrt(options.chi2)), sim3, log_scale);
      if (options.depth_sigma > 0.0 && !options.fix_scale)
        problem.AddResidualBlock(
            SimilarityDepthFunctor::Create(matches[i].point1, matches[i].point2,
                                           options.depth_sigma),
            new ceres::HuberLoss(std::sqrt(options.chi2)), sim3, log_scale);
      ++used;
    }
    if (used < 3) break;
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = options.max_iterations;
    solver.num_threads = 1;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    if (!summary.IsSolutionUsable()) return result;
    classify();
  }
  classify();
  result.cam2_from_cam1 = current();
  result.success = result.num_inliers >= 3;
  return result;
}

}  // namespace cubemap_slam
