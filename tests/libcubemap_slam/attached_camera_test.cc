// A rig's second camera in a BA: the attached camera's cost and its Jacobians carried back to
// the first camera's pose, and the baseline fixing a bundle's scale.
#include "cubemap_slam/optim/attached_camera_cost.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <random>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/cube_face.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/optim/pose_optimization.h"

namespace cubemap_slam {
namespace {

const cubemap::FaceViews& faces() {
  static const cubemap::FaceViews views = cubemap::cube_face_views(cubemap::CubeGeometry(400));
  return views;
}

/// Three normal draws in order (a constructor's arguments are evaluated in no fixed order).
Eigen::Vector3d normal3(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  const double x = normal(rng), y = normal(rng), z = normal(rng);
  return Eigen::Vector3d(x, y, z);
}

cubemap::Rigid3d random_pose(std::mt19937& rng, double translation) {
  std::normal_distribution<double> normal;
  const double w = normal(rng);
  const Eigen::Vector3d v = normal3(rng);
  const Eigen::Quaterniond q = Eigen::Quaterniond(w, v.x(), v.y(), v.z()).normalized();
  return cubemap::Rigid3d(q, translation * normal3(rng));
}

/// The measurement of a point (camera frame) on the cube face it falls on, `noise_px` off.
FaceObservation observe(const Eigen::Vector3d& in_cam, double noise_px, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  const cubemap::BearingMeasurement m = cubemap::measure_on_cube(in_cam.normalized());
  FaceObservation o;
  o.face = faces()[static_cast<size_t>(m.face)];
  o.face.project(in_cam, &o.pixel);
  const double du = normal(rng), dv = normal(rng);
  o.pixel += noise_px * Eigen::Vector2d(du, dv);
  o.bearing = o.face.unproject(o.pixel);
  o.sigma_px = 1.0;
  return o;
}

/// The residual's derivative along PoseManifold's tangent and by the point, by central
/// differences.
void numeric_jacobians(const ceres::CostFunction& cost, const double* pose, const double* point,
                       Eigen::MatrixXd* j_pose, Eigen::MatrixXd* j_point) {
  const int n = cost.num_residuals();
  const double h = 1e-6;
  const PoseManifold manifold;
  const auto residual = [&](const double* x, const double* p) {
    Eigen::VectorXd r(n);
    const double* parameters[2] = {x, p};
    EXPECT_TRUE(cost.Evaluate(parameters, r.data(), nullptr));
    return r;
  };
  *j_pose = Eigen::MatrixXd(n, 6);
  *j_point = Eigen::MatrixXd(n, 3);
  for (int k = 0; k < 6; ++k) {
    double delta[6] = {0, 0, 0, 0, 0, 0}, plus[7], minus[7];
    delta[k] = h;
    manifold.Plus(pose, delta, plus);
    delta[k] = -h;
    manifold.Plus(pose, delta, minus);
    j_pose->col(k) = (residual(plus, point) - residual(minus, point)) / (2 * h);
  }
  for (int k = 0; k < 3; ++k) {
    double plus[3] = {point[0], point[1], point[2]}, minus[3] = {point[0], point[1], point[2]};
    plus[k] += h;
    minus[k] -= h;
    j_point->col(k) = (residual(pose, plus) - residual(pose, minus)) / (2 * h);
  }
}

class AttachedCamera : public ::testing::TestWithParam<ResidualMetric> {};

TEST_P(AttachedCamera, CostIsTheAttachedCamerasAndItsJacobiansMatchCentralDifferences) {
  const ResidualMetric metric = GetParam();
  std::mt19937 rng(31);
  std::normal_distribution<double> normal;
  double worst_pose = 0.0, worst_point = 0.0, worst_residual = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const cubemap::Rigid3d cam_from_world = random_pose(rng, 1.0);
    const cubemap::Rigid3d attached_from_cam = random_pose(rng, 0.1);
    const cubemap::Rigid3d attached_from_world = attached_from_cam * cam_from_world;
    const double depth = 1.0 + 4.0 * std::abs(normal(rng));
    const Eigen::Vector3d in_attached = depth * normal3(rng).normalized();
    const FaceObservation o = observe(in_attached, 1.0, rng);
    double pose[7], attached_pose[7], point[3];
    pose_to_parameters(cam_from_world, pose);
    pose_to_parameters(attached_from_world, attached_pose);
    Eigen::Map<Eigen::Vector3d> point_in_world(point);
    point_in_world = attached_from_world.inverse() * in_attached;
    const std::unique_ptr<ceres::CostFunction> cost(
        make_attached_face_cost(metric, o, attached_from_cam));
    const std::unique_ptr<ceres::CostFunction> direct(make_face_cost(metric, o));
    const int n = cost->num_residuals();
    ASSERT_EQ(n, direct->num_residuals());
    // The residual is the attached camera's own cost at its pose.
    Eigen::VectorXd r(n), r_direct(n);
    const double* parameters[2] = {pose, point};
    const double* direct_parameters[2] = {attached_pose, point};
    Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> j_pose(n, 7);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> j_point(n, 3);
    double* jacobians[2] = {j_pose.data(), j_point.data()};
    ASSERT_TRUE(cost->Evaluate(parameters, r.data(), jacobians));
    ASSERT_TRUE(direct->Evaluate(direct_parameters, r_direct.data(), nullptr));
    worst_residual = std::max(worst_residual, (r - r_direct).norm());
    // In the manifold's tangent: the tangent layout's first six columns, or the ambient
    // Jacobian through the Plus Jacobian.
    const std::unique_ptr<ceres::Manifold> manifold(make_pose_manifold(metric));
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
    manifold->PlusJacobian(pose, plus.data());
    const Eigen::MatrixXd analytic = j_pose * plus;
    Eigen::MatrixXd numeric_pose, numeric_point;
    numeric_jacobians(*cost, pose, point, &numeric_pose, &numeric_point);
    worst_pose =
        std::max(worst_pose, (analytic - numeric_pose).norm() / std::max(1.0, numeric_pose.norm()));
    worst_point = std::max(worst_point, (Eigen::MatrixXd(j_point) - numeric_point).norm() /
                                            std::max(1.0, numeric_point.norm()));
  }
  // Measured (worst of the three metrics): residuals 3.5e-13 apart, the pose's Jacobian
  // 1.6e-7 and the point's 9.5e-8 from the differences (relative).
  EXPECT_LT(worst_residual, 1e-12);
  EXPECT_LT(worst_pose, 5e-7);
  EXPECT_LT(worst_point, 3e-7);
}

// Tracking's pose-only form (the point fixed): the same residual and pose Jacobian as the
// (pose, point) cost's.
TEST_P(AttachedCamera, PoseOnlyCostIsThePoseAndPointCostsWithThePointFixed) {
  const ResidualMetric metric = GetParam();
  std::mt19937 rng(32);
  double worst_residual = 0.0, worst_jacobian = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const cubemap::Rigid3d cam_from_world = random_pose(rng, 1.0);
    const cubemap::Rigid3d attached_from_cam = random_pose(rng, 0.1);
    const cubemap::Rigid3d attached_from_world = attached_from_cam * cam_from_world;
    const Eigen::Vector3d in_attached = 3.0 * normal3(rng).normalized();
    const FaceObservation o = observe(in_attached, 1.0, rng);
    const Eigen::Vector3d point_world = attached_from_world.inverse() * in_attached;
    double pose[7];
    pose_to_parameters(cam_from_world, pose);
    const std::unique_ptr<ceres::CostFunction> pose_only(
        make_attached_face_pose_cost(metric, o, point_world, attached_from_cam));
    const std::unique_ptr<ceres::CostFunction> full(
        make_attached_face_cost(metric, o, attached_from_cam));
    ASSERT_EQ(pose_only->parameter_block_sizes(), std::vector<int32_t>{7});
    const int n = full->num_residuals();
    ASSERT_EQ(pose_only->num_residuals(), n);
    Eigen::VectorXd r(n), r_full(n);
    Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> j(n, 7), j_full(n, 7);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> j_point(n, 3);
    const double* parameters[1] = {pose};
    const double* full_parameters[2] = {pose, point_world.data()};
    double* jacobians[1] = {j.data()};
    double* full_jacobians[2] = {j_full.data(), j_point.data()};
    ASSERT_TRUE(pose_only->Evaluate(parameters, r.data(), jacobians));
    ASSERT_TRUE(full->Evaluate(full_parameters, r_full.data(), full_jacobians));
    worst_residual = std::max(worst_residual, (r - r_full).norm());
    worst_jacobian = std::max(worst_jacobian,
                              (j - j_full).norm() / std::max(1.0, Eigen::MatrixXd(j_full).norm()));
  }
  // Measured: residuals 0 apart, Jacobians 0 (relative).
  EXPECT_LT(worst_residual, 1e-12);
  EXPECT_LT(worst_jacobian, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Metrics, AttachedCamera,
                         ::testing::Values(ResidualMetric::kReprojection, ResidualMetric::kAngle,
                                           ResidualMetric::kTangent),
                         [](const auto& test_info) {
                           return std::string(residual_metric_name(test_info.param));
                         });

/// A stereo pair 10 cm apart walked past points around it, its bundle started 15 % too large
/// (the first pose fixed): the partner's measurements, attached to each frame's pose, bring
/// the scale back; without them it stays where it started.
double scale_after_bundle(bool with_partner) {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  const cubemap::Rigid3d partner_from_cam(Eigen::Quaterniond::Identity(),
                                          Eigen::Vector3d(-0.1, 0.0, 0.0));
  BundleProblem problem;
  std::vector<cubemap::Rigid3d> truth;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d centre(0.3 * i, 0.02 * i, 0.1 * i);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()));
    truth.push_back(cubemap::Rigid3d(q, -(q * centre)));
  }
  std::vector<Eigen::Vector3d> points;
  for (int j = 0; j < 300; ++j) {
    const double distance = 2.0 + 3.0 * std::abs(normal(rng));
    points.push_back(Eigen::Vector3d(0.75, 0.0, 0.25) + distance * normal3(rng).normalized());
  }
  const double start_scale = 1.15;
  const Eigen::Vector3d origin = truth[0].inverse().translation;
  for (size_t i = 0; i < truth.size(); ++i) {
    cubemap::Rigid3d start = truth[i];
    const Eigen::Vector3d centre = origin + start_scale * (truth[i].inverse().translation - origin);
    start.translation = -(start.rotation * centre);
    problem.poses.push_back(start);
    problem.pose_fixed.push_back(i == 0);
  }
  for (size_t j = 0; j < points.size(); ++j) {
    problem.points.push_back(origin + start_scale * (points[j] - origin) + 0.01 * normal3(rng));
    for (size_t i = 0; i < truth.size(); ++i) {
      problem.observations.push_back({static_cast<int>(i), static_cast<int>(j),
                                      observe(truth[i] * points[j], 0.5, rng), std::nullopt});
      if (with_partner)
        problem.observations.push_back(
            {static_cast<int>(i), static_cast<int>(j),
             observe(partner_from_cam * (truth[i] * points[j]), 0.5, rng), partner_from_cam});
    }
  }
  // Converged tightly, so that what is measured is the estimate's error, not where a build's
  // floating point made the solver stop.
  BundleOptions options;
  options.max_iterations = 200;
  options.function_tolerance = 1e-14;
  EXPECT_TRUE(bundle_adjust(problem, options).success);
  const double walked = (truth.back().inverse().translation - origin).norm();
  return (problem.poses.back().inverse().translation - origin).norm() / walked;
}

TEST(AttachedCamera, APartnersMeasurementsFixABundlesScale) {
  const double stereo = scale_after_bundle(true);
  const double mono = scale_after_bundle(false);
  RecordProperty("stereo_scale", std::to_string(stereo));
  RecordProperty("mono_scale", std::to_string(mono));
  // Measured: 0.998835 with the partner (0.5 px noise), 1.149674 without (where it started).
  EXPECT_NEAR(stereo, 1.0, 0.0035);
  EXPECT_NEAR(mono, 1.15, 0.001);
}

// Tracking with a rig's partner: a frame's pose from the points its partner sees alone, and
// from both cameras' measurements together, each recovered from a perturbed start.
TEST(AttachedCamera, APartnersMeasurementsTrackTheFramesPose) {
  std::mt19937 rng(33);
  std::normal_distribution<double> normal;
  const cubemap::Rigid3d cam_from_world = random_pose(rng, 1.0);
  // Camera 1 of a lafida3-like rig: 90 deg round, 6.4 cm off.
  const cubemap::Rigid3d partner_from_cam(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(0.045, 0, -0.045));
  const cubemap::Rigid3d partner_from_world = partner_from_cam * cam_from_world;
  const auto observations = [&](const cubemap::Rigid3d& camera_from_world, int n,
                                std::optional<cubemap::Rigid3d> attached) {
    std::vector<PointObservation> out;
    for (int i = 0; i < n; ++i) {
      const double depth = 2.0 + 6.0 * std::abs(normal(rng));
      const Eigen::Vector3d in_camera = depth * normal3(rng).normalized();
      out.push_back(
          {camera_from_world.inverse() * in_camera, observe(in_camera, 0.5, rng), attached});
    }
    return out;
  };
  const cubemap::Rigid3d start =
      cubemap::Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(0.05, -0.03, 0.04)) *
      cam_from_world;
  const auto error = [&](const PoseOptimizationResult& r) {
    const double centre =
        (r.cam_from_world.inverse().translation - cam_from_world.inverse().translation).norm();
    const double angle = r.cam_from_world.rotation.angularDistance(cam_from_world.rotation);
    return std::pair{centre, angle * 180 / M_PI};
  };
  const std::vector<PointObservation> partner_only =
      observations(partner_from_world, 150, partner_from_cam);
  const PoseOptimizationResult from_partner = optimize_pose(start, partner_only);
  ASSERT_TRUE(from_partner.success);
  EXPECT_EQ(from_partner.num_inliers, 150u);
  const auto [partner_centre, partner_angle] = error(from_partner);
  // Both cameras, the partner's measurements among camera 0's.
  std::vector<PointObservation> both = observations(cam_from_world, 150, std::nullopt);
  both.insert(both.end(), partner_only.begin(), partner_only.end());
  const PoseOptimizationResult from_both = optimize_pose(start, both);
  ASSERT_TRUE(from_both.success);
  const auto [both_centre, both_angle] = error(from_both);
  // The partner's measurements taken as camera 0's: the pose off by the rig's transform.
  std::vector<PointObservation> unattached = partner_only;
  for (PointObservation& o : unattached) o.camera_from_pose.reset();
  const auto [wrong_centre, wrong_angle] = error(optimize_pose(start, unattached));
  RecordProperty("partner_only_centre_mm", std::to_string(partner_centre * 1e3));
  RecordProperty("both_centre_mm", std::to_string(both_centre * 1e3));
  // Measured: partner only 1.86 mm, 0.0181 deg; both cameras 0.64 mm, 0.0111 deg; the
  // partner's measurements as camera 0's 62 mm, 90.0 deg.
  EXPECT_LT(partner_centre, 5.6e-3);
  EXPECT_LT(partner_angle, 0.054);
  EXPECT_LT(both_centre, 1.9e-3);
  EXPECT_LT(both_angle, 0.033);
  EXPECT_GT(wrong_angle, 45.0);
  EXPECT_GT(wrong_centre, 0.03);
}

}  // namespace
}  // namespace cubemap_slam
