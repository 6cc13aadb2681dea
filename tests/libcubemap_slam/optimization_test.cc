#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "cubemap/cube_face.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/optim/pose_optimization.h"

namespace cubemap_slam {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Points all around the camera (every face, rays past 90 degrees within a 190-degree cone).
std::vector<Eigen::Vector3d> scene_points(int n, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> depth(2.0, 8.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < n) {
    const Eigen::Vector3d d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    if (std::acos(d.z()) > 95 * kDeg) continue;
    points.push_back(depth(rng) * d);
  }
  return points;
}

// The observation of a world point in a pose: on the face its bearing falls on, with noise.
std::optional<FaceObservation> observe(const cubemap::Rigid3d& cam_from_world,
                                       const Eigen::Vector3d& p, double noise_px,
                                       std::mt19937& rng) {
  const cubemap::CubeGeometry cube(650);
  const Eigen::Vector3d in_cam = cam_from_world * p;
  if (std::acos(in_cam.normalized().z()) > 95 * kDeg) return std::nullopt;
  std::normal_distribution<double> noise(0.0, noise_px);
  cubemap::FacePoint fp = cube.to_face(in_cam.normalized());
  fp.pixel += Eigen::Vector2d(noise(rng), noise(rng));
  FaceObservation o;
  o.face = cube.face_view(fp.face);
  o.pixel = fp.pixel;
  o.bearing = cube.to_bearing(fp);
  o.sigma_px = 1.0;
  return o;
}

cubemap::Rigid3d perturbed(const cubemap::Rigid3d& pose, double angle, double shift,
                           std::mt19937& rng) {
  std::normal_distribution<double> normal;
  const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  return cubemap::Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)) * pose.rotation,
      pose.translation +
          shift * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized());
}

// `poses` poses along a curve (each turned `yaw_step` rad further about y and moved by
// (0.3, 0.05, 0.1) m), the first `fixed` of them fixed; `points` points all around, each
// observed in every pose that sees it with `noise_px` of pixel noise.
BundleProblem curve_problem(int poses, double yaw_step, int fixed, int points, double noise_px,
                            std::mt19937& rng) {
  BundleProblem truth;
  for (int k = 0; k < poses; ++k) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_step * k, Eigen::Vector3d::UnitY()));
    truth.poses.push_back(cubemap::Rigid3d(q, -(q * Eigen::Vector3d(0.3 * k, 0.05 * k, 0.1 * k))));
    truth.pose_fixed.push_back(k < fixed);
  }
  truth.points = scene_points(points, rng);
  for (size_t j = 0; j < truth.points.size(); ++j)
    for (size_t k = 0; k < truth.poses.size(); ++k)
      if (auto o = observe(truth.poses[k], truth.points[j], noise_px, rng))
        truth.observations.push_back({static_cast<int>(k), static_cast<int>(j), *o, std::nullopt});
  return truth;
}

// Where a solve starts from `truth`: the free poses 1.5 degrees and 5 cm off, every point
// moved by 5 cm of noise per coordinate.
BundleProblem perturbed_start(const BundleProblem& truth, std::mt19937& rng) {
  BundleProblem start = truth;
  for (size_t k = 0; k < start.poses.size(); ++k)
    if (!start.pose_fixed[k]) start.poses[k] = perturbed(start.poses[k], 1.5 * kDeg, 0.05, rng);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (Eigen::Vector3d& p : start.points) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  return start;
}

TEST(PoseOptimization, RecoversAPerturbedPoseAndFlagsOutliers) {
  for (ResidualMetric metric : {ResidualMetric::kReprojection, ResidualMetric::kTangent,
                                ResidualMetric::kVectorDifference, ResidualMetric::kAngle}) {
    SCOPED_TRACE(std::string(residual_metric_name(metric)));
    std::mt19937 rng(3);
    const cubemap::Rigid3d truth(
        Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.3, 1, 0.2).normalized())),
        Eigen::Vector3d(0.4, -0.2, 1.0));
    const auto points = scene_points(400, rng);
    std::vector<PointObservation> observations;
    std::vector<char> is_outlier;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::array<int, 6> per_face{};
    for (const Eigen::Vector3d& p_cam : points) {
      const Eigen::Vector3d world = truth.inverse() * p_cam;
      auto o = observe(truth, world, 1.0, rng);
      if (!o) continue;
      const bool outlier = unit(rng) < 0.1;
      if (outlier) o->pixel += Eigen::Vector2d(25.0, -18.0);
      ++per_face[cubemap::index_of(cubemap::face_of_bearing(o->bearing))];
      observations.push_back({world, *o, std::nullopt});
      is_outlier.push_back(outlier);
    }
    for (int f = 0; f < 5; ++f) EXPECT_GT(per_face[f], 10);
    PoseOptimizationOptions options;
    options.metric = metric;
    const PoseOptimizationResult result =
        optimize_pose(perturbed(truth, 4 * kDeg, 0.15, rng), observations, options);
    ASSERT_TRUE(result.success);
    EXPECT_LT(cubemap::rotation_angle_between(result.cam_from_world.rotation, truth.rotation),
              0.05 * kDeg);
    EXPECT_LT((result.cam_from_world.translation - truth.translation).norm(), 0.005);
    if (metric == ResidualMetric::kReprojection) {
      int caught = 0, outliers = 0, lost = 0;
      for (size_t i = 0; i < observations.size(); ++i) {
        outliers += is_outlier[i];
        caught += is_outlier[i] && !result.inliers[i];
        lost += !is_outlier[i] && !result.inliers[i];
      }
      EXPECT_EQ(caught, outliers);
      EXPECT_LT(lost, 0.1 * observations.size());  // chi2 at 95 %: ~5 % of good ones
    }
  }
}

TEST(PoseOptimization, TooFewObservationsFail) {
  std::mt19937 rng(1);
  std::vector<PointObservation> two;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d p(0.5 * i, 0.1, 3.0);
    two.push_back({p, *observe(cubemap::Rigid3d(), p, 0.0, rng), std::nullopt});
  }
  EXPECT_FALSE(optimize_pose(cubemap::Rigid3d(), two).success);
}

// Five poses along a curve, points all around; poses 0 and 1 fixed (gauge and scale).
TEST(BundleAdjustment, RecoversPerturbedPosesAndPointsSeenOnAllFaces) {
  std::mt19937 rng(7);
  const BundleProblem truth = curve_problem(5, 0.25, 2, 300, 0.5, rng);
  BundleProblem problem = perturbed_start(truth, rng);
  const BundleResult result = bundle_adjust(problem);
  ASSERT_TRUE(result.success);
  EXPECT_LT(result.final_cost, 0.05 * result.initial_cost);
  for (size_t k = 0; k < problem.poses.size(); ++k) {
    EXPECT_LT(cubemap::rotation_angle_between(problem.poses[k].rotation, truth.poses[k].rotation),
              0.05 * kDeg)
        << k;
    EXPECT_LT((problem.poses[k].translation - truth.poses[k].translation).norm(), 0.005) << k;
  }
  EXPECT_EQ((problem.poses[0].translation - truth.poses[0].translation).norm(), 0.0);  // fixed
  // With noise the truth is not the optimum: BA must end at or below the cost of the truth.
  BundleProblem at_truth = truth;
  BundleOptions one_step;
  one_step.max_iterations = 1;
  const double truth_cost = bundle_adjust(at_truth, one_step).initial_cost;
  EXPECT_LE(result.final_cost, 1.001 * truth_cost);
  // Points: at the noise floor (0.5 px, baselines 0.3-1.2 m, depths 2-8 m); points near the
  // direction of motion have almost no depth information, so judge the median.
  std::vector<double> errors;
  for (size_t j = 0; j < problem.points.size(); ++j) {
    errors.push_back((problem.points[j] - truth.points[j]).norm() / truth.points[j].norm());
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.01);
}

// An absolute stop on the cost decrease ends a converging solve sooner and where a full solve
// ends: the local BA benchmark's kind of problem (poses 1.5 deg and 5 cm off, points 5 cm).
TEST(BundleAdjustment, StopsOnASmallCostDecreaseNearTheFullSolution) {
  std::mt19937 rng(19);
  const BundleProblem truth = curve_problem(8, 0.1, 2, 400, 1.0, rng);
  const BundleProblem start = perturbed_start(truth, rng);
  BundleOptions full;
  full.max_iterations = 50;
  full.function_tolerance = 1e-12;
  BundleOptions early = full;
  early.min_cost_decrease = 0.1;
  BundleProblem a = start, b = start;
  const BundleResult full_result = bundle_adjust(a, full);
  const BundleResult early_result = bundle_adjust(b, early);
  ASSERT_TRUE(full_result.success && early_result.success);
  // Measured: 11 iterations against 5; the cost 0.0104 above the full solve's (2307.23).
  EXPECT_LE(early_result.iterations + 3, full_result.iterations);
  EXPECT_LT(early_result.final_cost - full_result.final_cost, 0.03);
  double largest_move = 0.0;
  for (size_t k = 0; k < a.poses.size(); ++k)
    largest_move = std::max(
        largest_move, (a.poses[k].inverse().translation - b.poses[k].inverse().translation).norm());
  EXPECT_LT(largest_move, 7.5e-5);  // measured: 2.5e-5 m (the cameras' centres)
  BundleOptions negative;
  negative.min_cost_decrease = -1.0;
  EXPECT_THROW(negative.validate(), std::invalid_argument);
}

// RMS distance of the free cameras' centres from the centre of pose 0.
double spread_from_first(const BundleProblem& problem) {
  const Eigen::Vector3d c0 = problem.poses[0].inverse().translation;
  double sum = 0.0;
  for (size_t k = 1; k < problem.poses.size(); ++k)
    sum += (problem.poses[k].inverse().translation - c0).squaredNorm();
  return std::sqrt(sum);
}

TEST(BundleAdjustment, WithOneFixedPoseKeepsTheScaleAndTheResiduals) {
  std::mt19937 rng(11);
  // One pose fixed: monocular, the scale is a gauge of this problem.
  const BundleProblem truth = curve_problem(6, 0.2, 1, 300, 0.5, rng);
  // The free cameras start 10 % farther from the fixed one than the points say: the solve has
  // to change their spread (on its own, its walk along the scale is numerical and differs
  // between builds: 0.968 in Release, 1.0036 under ASan with the same start unscaled).
  BundleProblem start = truth;
  const Eigen::Vector3d c0 = truth.poses[0].inverse().translation;
  for (size_t k = 1; k < start.poses.size(); ++k) {
    cubemap::Rigid3d& pose = start.poses[k];
    const Eigen::Vector3d centre = c0 + 1.1 * (pose.inverse().translation - c0);
    pose.translation = -(pose.rotation * centre);
    pose = perturbed(pose, 1.0 * kDeg, 0.02, rng);
  }
  std::normal_distribution<double> noise(0.0, 0.08);
  for (Eigen::Vector3d& p : start.points) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));

  BundleProblem wandered = start;
  const BundleResult w = bundle_adjust(wandered);
  BundleOptions keep_scale;
  keep_scale.keep_scale = true;
  BundleProblem kept = start;
  const BundleResult k = bundle_adjust(kept, keep_scale);
  ASSERT_TRUE(w.success && k.success);
  // The solver moves the scale (measured 0.910 in Release, 0.918 under ASan); the result
  // reports it and undoes it.
  EXPECT_GT(std::abs(w.scale_change - 1.0), 0.03) << w.scale_change;
  EXPECT_NEAR(w.scale_change, spread_from_first(wandered) / spread_from_first(start), 1e-12);
  EXPECT_DOUBLE_EQ(k.scale_change, w.scale_change);
  EXPECT_NEAR(spread_from_first(kept) / spread_from_first(start), 1.0, 1e-12);
  // Scaled about the fixed camera, the result has the same residuals (one iteration's initial
  // cost evaluates them).
  BundleOptions evaluate;
  evaluate.max_iterations = 1;
  BundleProblem a = wandered, b = kept;
  EXPECT_NEAR(bundle_adjust(a, evaluate).initial_cost, bundle_adjust(b, evaluate).initial_cost,
              1e-9 * w.final_cost);
  EXPECT_EQ((kept.poses[0].translation - truth.poses[0].translation).norm(), 0.0);
}

}  // namespace
}  // namespace cubemap_slam
