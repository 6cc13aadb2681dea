#include "cubemap/absolute_pose_estimation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "cubemap/cube_face.h"

namespace cubemap {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

Rigid3d pose(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& centre) {
  const double angle = axis_angle.norm();
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle));
  return Rigid3d(q, -(q * centre));  // cam_from_world of a camera at `centre`
}

/// Points all around the camera (every cube face), their bearings with pixel noise on the
/// face they fall on, and a share of them replaced by random bearings.
std::vector<PointBearing> scene(const Rigid3d& cam_from_world, const FaceViews& faces, size_t n,
                                double noise_px, double outlier_share, std::mt19937& rng,
                                std::vector<char>* is_outlier) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> depth(1.0, 8.0);
  std::vector<PointBearing> data;
  const Rigid3d world_from_cam = cam_from_world.inverse();
  while (data.size() < n) {
    const Eigen::Vector3d direction(gauss(rng), gauss(rng), gauss(rng));
    const Eigen::Vector3d in_cam = direction.normalized() * depth(rng);
    PointBearing d;
    d.point = world_from_cam * in_cam;
    d.measurement = measure_on_cube(in_cam.normalized());
    Eigen::Vector2d pixel;
    faces[d.measurement.face].project(in_cam, &pixel);
    pixel += noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
    d.measurement.bearing = faces[d.measurement.face].unproject(pixel);
    const bool outlier = std::uniform_real_distribution<double>(0, 1)(rng) < outlier_share;
    if (outlier) {
      const Eigen::Vector3d other(gauss(rng), gauss(rng), gauss(rng));
      d.measurement = measure_on_cube(other.normalized());
    }
    is_outlier->push_back(outlier);
    data.push_back(d);
  }
  return data;
}

class AbsolutePoseRansac : public ::testing::TestWithParam<AbsolutePoseSolver> {};

TEST_P(AbsolutePoseRansac, RecoversKnownPosesOnAllFacesWithNoiseAndHalfOutliers) {
  const FaceViews faces = cube_face_views(CubeGeometry(418));
  std::mt19937 rng(7);
  const std::vector<Rigid3d> truths = {
      pose(Eigen::Vector3d(0.1, 0.2, 0.05), Eigen::Vector3d(0.5, -0.2, 1.0)),
      pose(Eigen::Vector3d(0.0, 2.5, 0.0), Eigen::Vector3d(-3.0, 0.5, 2.0)),
      pose(Eigen::Vector3d(1.2, -0.4, 0.9), Eigen::Vector3d(10.0, 4.0, -2.0)),
  };
  for (const Rigid3d& truth : truths) {
    std::vector<char> outlier;
    const auto data = scene(truth, faces, 300, 0.7, 0.5, rng, &outlier);
    AbsolutePoseOptions options;
    options.solver = GetParam();
    options.ransac.seed = 3;
    const AbsolutePoseResult r = estimate_absolute_pose(data, faces, options);
    ASSERT_TRUE(r.success);
    EXPECT_LT(rotation_angle_between(r.cam_from_world.rotation, truth.rotation) * kRadToDeg, 0.2);
    const Eigen::Vector3d centre = r.cam_from_world.inverse().translation;
    EXPECT_LT((centre - truth.inverse().translation).norm(), 0.02);
    // Inliers: the true ones, found (nearly) all, and no outlier among them.
    size_t true_found = 0, wrong = 0, inliers = 0;
    for (size_t i = 0; i < data.size(); ++i) {
      inliers += r.inliers[i];
      if (r.inliers[i] && !outlier[i]) ++true_found;
      if (r.inliers[i] && outlier[i]) ++wrong;
    }
    EXPECT_EQ(inliers, r.num_inliers);
    const size_t true_count = std::count(outlier.begin(), outlier.end(), 0);
    EXPECT_GE(true_found, 0.95 * true_count);
    EXPECT_LE(wrong, 3u);  // a random bearing can fall near its point's projection
    // Faces used: the points surround the camera.
    std::set<int> used;
    for (size_t i = 0; i < data.size(); ++i)
      if (r.inliers[i]) used.insert(data[i].measurement.face);
    EXPECT_EQ(used.size(), 6u);
  }
}

INSTANTIATE_TEST_SUITE_P(Solvers, AbsolutePoseRansac,
                         ::testing::Values(AbsolutePoseSolver::kP3PKneip,
                                           AbsolutePoseSolver::kP3PGao, AbsolutePoseSolver::kEPnP));

TEST(AbsolutePose, DegenerateInputsFailCleanly) {
  const FaceViews faces = cube_face_views(CubeGeometry(418));
  AbsolutePoseOptions options;
  // Too few correspondences.
  std::vector<PointBearing> two(2);
  two[0].point = Eigen::Vector3d(0, 0, 2);
  two[1].point = Eigen::Vector3d(1, 0, 2);
  EXPECT_FALSE(estimate_absolute_pose({}, faces, options).success);
  EXPECT_FALSE(estimate_absolute_pose(two, faces, options).success);
  // All points at one place, and all on one line through the camera.
  std::vector<PointBearing> same(20), line(20);
  for (size_t i = 0; i < 20; ++i) {
    same[i].point = Eigen::Vector3d(0, 0, 3);
    same[i].measurement = measure_on_cube(Eigen::Vector3d::UnitZ());
    line[i].point = Eigen::Vector3d(0, 0, 1.0 + i);
    line[i].measurement = measure_on_cube(Eigen::Vector3d::UnitZ());
  }
  EXPECT_FALSE(estimate_absolute_pose(same, faces, options).success);
  EXPECT_FALSE(estimate_absolute_pose(line, faces, options).success);
  // Pure outliers: random bearings for random points give no supported pose.
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 1);
  std::vector<PointBearing> noise(200);
  for (auto& d : noise) {
    d.point = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 4.0;
    d.measurement = measure_on_cube(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
  }
  EXPECT_FALSE(estimate_absolute_pose(noise, faces, options, 30).success);
  // A face index out of range is an outlier, not a crash.
  PointBearing bad;
  bad.measurement.face = 17;
  EXPECT_TRUE(std::isinf(face_reprojection_error_squared(Rigid3d(), bad, faces)));
}

TEST(AbsolutePose, CentreCovarianceExposesPointsAllFarAhead) {
  const FaceViews faces = cube_face_views(CubeGeometry(418));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Rigid3d cam_from_world;  // at the origin, looking along +z
  const auto bearings_of = [&](const std::vector<Eigen::Vector3d>& points) {
    std::vector<PointBearing> data;
    for (const auto& p : points) {
      PointBearing d;
      d.point = p;
      d.measurement = measure_on_cube(p.normalized());
      data.push_back(d);
    }
    return data;
  };
  std::vector<Eigen::Vector3d> around, ahead;
  for (int i = 0; i < 100; ++i) {
    around.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * 5.0);
    ahead.push_back(Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 50.0 + 5 * u(rng)));
  }
  Eigen::Matrix3d around_cov, ahead_cov;
  ASSERT_TRUE(
      camera_centre_covariance(cam_from_world, bearings_of(around), faces, 1.0, 1.2, &around_cov));
  ASSERT_TRUE(
      camera_centre_covariance(cam_from_world, bearings_of(ahead), faces, 1.0, 1.2, &ahead_cov));
  // Around: a few millimetres in every direction at 5 m. Far ahead in a narrow cone: the
  // distance along the view is open (metres), across it much less.
  EXPECT_LT(std::sqrt(around_cov.diagonal().maxCoeff()), 0.01);
  EXPECT_GT(std::sqrt(ahead_cov(2, 2)), 1.0);
  EXPECT_LT(std::sqrt(ahead_cov(0, 0)), 0.3 * std::sqrt(ahead_cov(2, 2)));
}

}  // namespace
}  // namespace cubemap
