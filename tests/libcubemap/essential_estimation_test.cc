#include "cubemap/essential_estimation.h"

#include <gtest/gtest.h>

#include <limits>

#include "cubemap/pose_recovery.h"
#include "cubemap/ransac.h"
#include "test_support/two_view_scene.h"

namespace cubemap {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct Motion {
  std::string name;
  Rigid3d cam2_from_cam1;
};

Rigid3d motion(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& center2_in_cam1) {
  const double angle = axis_angle.norm();
  const Eigen::Quaterniond q =
      angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle))
                : Eigen::Quaterniond::Identity();
  // x2 = R (x1 - c2)
  return Rigid3d(q, -(q * center2_in_cam1));
}

std::vector<Motion> motions() {
  return {
      {"sideways", motion(Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d(0.5, 0, 0))},
      {"forward", motion(Eigen::Vector3d(0.02, -0.03, 0), Eigen::Vector3d(0, 0, 0.6))},
      {"general", motion(Eigen::Vector3d(0.1, 0.3, -0.05), Eigen::Vector3d(0.3, -0.1, 0.4))},
      {"backward_turn", motion(Eigen::Vector3d(0, 0.6, 0), Eigen::Vector3d(-0.2, 0.05, -0.5))},
  };
}

class EssentialRansac : public ::testing::TestWithParam<EssentialSolver> {};

TEST_P(EssentialRansac, RecoversKnownPosesWithNoiseAndOutliers) {
  const auto faces = cube_face_views(CubeGeometry(650));
  const auto metric = make_inlier_metric(InlierMetricKind::kSinTheta, faces);
  for (const Motion& m : motions()) {
    SCOPED_TRACE(m.name);
    cubemap_test::TwoViewSceneOptions scene_options;  // 500 matches, 1 px, 30 % outliers
    const auto scene = cubemap_test::make_two_view_scene(m.cam2_from_cam1, scene_options);
    // All five faces are used, with rays beyond 90 degrees.
    std::array<int, 6> per_face{};
    int beyond_90 = 0;
    for (const auto& c : scene.correspondences) {
      ++per_face[c.view1.face];
      beyond_90 += c.view1.bearing.z() < 0.0 || c.view2.bearing.z() < 0.0;
    }
    for (int f = 0; f < 5; ++f) EXPECT_GT(per_face[f], 10) << "face " << f;
    EXPECT_GT(beyond_90, 5);

    EssentialRansacOptions options;
    options.solver = GetParam();
    options.ransac.seed = 7;
    const EssentialResult result = estimate_essential(scene.correspondences, *metric, options);
    ASSERT_TRUE(result.success);
    const PoseRecoveryResult pose =
        recover_pose(result.model.essential, scene.correspondences, result.inliers, faces);
    ASSERT_TRUE(pose.success()) << pose.reason;
    const double rotation_error =
        rotation_angle_between(pose.cam2_from_cam1.rotation, m.cam2_from_cam1.rotation) * kRadToDeg;
    const double translation_error =
        angle_between(pose.cam2_from_cam1.translation, m.cam2_from_cam1.translation) * kRadToDeg;
    EXPECT_LT(rotation_error, 0.25);
    EXPECT_LT(translation_error, 2.0);
    // Inlier classification against the truth. Noise on both faces makes the epipolar
    // distance's sigma about sqrt(2) px, so even the true E keeps only ~80 % of the true
    // inliers at 1.96 sigma per direction: compare with what the true E keeps.
    const EpipolarModel true_model = epipolar_model_from_pose(m.cam2_from_cam1);
    int true_positive = 0, false_positive = 0, positives = 0, ideal = 0;
    for (size_t i = 0; i < scene.is_inlier.size(); ++i) {
      positives += scene.is_inlier[i];
      ideal += scene.is_inlier[i] && metric->is_inlier(true_model, scene.correspondences[i]);
      true_positive += result.inliers[i] && scene.is_inlier[i];
      false_positive += result.inliers[i] && !scene.is_inlier[i];
    }
    EXPECT_GT(ideal, 0.7 * positives);
    EXPECT_GT(true_positive, 0.9 * ideal);
    EXPECT_LT(false_positive, 0.05 * positives);
    EXPECT_GT(result.stats.iterations, 0);
    EXPECT_GT(result.stats.time_ms, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Solvers, EssentialRansac,
                         ::testing::Values(EssentialSolver::kNister5pt,
                                           EssentialSolver::kStewenius5pt,
                                           EssentialSolver::kEightPoint));

TEST(EssentialRansacDeterminism, SameSeedSameResult) {
  const auto faces = cube_face_views(CubeGeometry(650));
  const auto metric = make_inlier_metric(InlierMetricKind::kSinTheta, faces);
  const auto scene = cubemap_test::make_two_view_scene(motions()[2].cam2_from_cam1);
  EssentialRansacOptions options;
  options.ransac.seed = 11;
  const EssentialResult a = estimate_essential(scene.correspondences, *metric, options);
  const EssentialResult b = estimate_essential(scene.correspondences, *metric, options);
  EXPECT_EQ(a.stats.iterations, b.stats.iterations);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ((a.model.essential - b.model.essential).norm(), 0.0);
}

TEST(RansacIterations, StandardFormulaAndItsLimits) {
  // log(1 - 0.99) / log(1 - 0.5^5) = 145.05: 146 samples of five at half inliers.
  EXPECT_EQ(ransac_iterations_needed(0.5, 5, 0.99), 146);
  EXPECT_EQ(ransac_iterations_needed(1.0, 5, 0.99), 0);
  const int most = std::numeric_limits<int>::max();
  EXPECT_EQ(ransac_iterations_needed(0.0, 5, 0.99), most);
  // An all-inlier probability of 1e-45 (1 - p rounds to 1) and a confidence of 1: no end,
  // and no float-to-int overflow on the way (a UBSan finding).
  EXPECT_EQ(ransac_iterations_needed(1e-9, 5, 0.99), most);
  EXPECT_EQ(ransac_iterations_needed(0.5, 5, 1.0), most);
  EXPECT_EQ(ransac_iterations_needed(0.5, 5, 0.0), 0);
}

TEST(EssentialRansacDegenerate, FewOrIdenticalMatchesFailCleanly) {
  const auto faces = cube_face_views(CubeGeometry(650));
  const auto metric = make_inlier_metric(InlierMetricKind::kSinTheta, faces);
  const auto scene = cubemap_test::make_two_view_scene(motions()[0].cam2_from_cam1);
  for (size_t n : {0u, 4u, 7u}) {
    std::vector<BearingCorrespondence> few(scene.correspondences.begin(),
                                           scene.correspondences.begin() + n);
    for (EssentialSolver solver : {EssentialSolver::kNister5pt, EssentialSolver::kEightPoint}) {
      EssentialRansacOptions options;
      options.solver = solver;
      options.ransac.max_iterations = 200;
      const EssentialResult result = estimate_essential(few, *metric, options);
      if (n < 5 || (n < 8 && solver == EssentialSolver::kEightPoint)) {
        EXPECT_FALSE(result.success);
      }
      EXPECT_TRUE(result.model.essential.allFinite());
      const PoseRecoveryResult pose =
          recover_pose(result.model.essential, few, result.inliers, faces);
      EXPECT_FALSE(pose.success());
      EXPECT_FALSE(pose.reason.empty());
    }
  }
  const std::vector<BearingCorrespondence> identical(100, scene.correspondences[0]);
  EssentialRansacOptions options;
  options.ransac.max_iterations = 200;
  const EssentialResult result = estimate_essential(identical, *metric, options);
  EXPECT_TRUE(result.model.essential.allFinite());
  const PoseRecoveryResult pose =
      recover_pose(result.model.essential, identical, result.inliers, faces);
  EXPECT_FALSE(pose.success());
}

TEST(PoseRecovery, PureRotationFailsForLowParallax) {
  const auto faces = cube_face_views(CubeGeometry(650));
  const Rigid3d rotation_only = motion(Eigen::Vector3d(0.0, 0.2, 0.05), Eigen::Vector3d::Zero());
  cubemap_test::TwoViewSceneOptions scene_options;
  scene_options.outlier_ratio = 0.0;
  const auto scene = cubemap_test::make_two_view_scene(rotation_only, scene_options);
  // Any unit translation is consistent with the data: give recovery the exact rotation with a
  // made-up translation, then RANSAC's own answer; neither may succeed.
  Rigid3d guess = rotation_only;
  guess.translation = Eigen::Vector3d(1, 0, 0);
  std::vector<char> all(scene.correspondences.size(), 1);
  PoseRecoveryResult pose =
      recover_pose(essential_from_pose(guess), scene.correspondences, all, faces);
  EXPECT_FALSE(pose.success());
  const auto metric = make_inlier_metric(InlierMetricKind::kSinTheta, faces);
  const EssentialResult result = estimate_essential(scene.correspondences, *metric);
  pose = recover_pose(result.model.essential, scene.correspondences, result.inliers, faces);
  EXPECT_FALSE(pose.success());
  EXPECT_NE(pose.status, PoseRecoveryStatus::kSuccess);
}

TEST(PoseRecovery, ChoosesTheHypothesisInFrontAlongTheBearings) {
  const auto faces = cube_face_views(CubeGeometry(650));
  const Rigid3d truth = motions()[3].cam2_from_cam1;  // rotation and backward motion
  cubemap_test::TwoViewSceneOptions scene_options;
  scene_options.outlier_ratio = 0.0;
  scene_options.noise_px = 0.5;
  const auto scene = cubemap_test::make_two_view_scene(truth, scene_options);
  std::vector<char> all(scene.correspondences.size(), 1);
  const PoseRecoveryResult pose =
      recover_pose(essential_from_pose(truth), scene.correspondences, all, faces);
  ASSERT_TRUE(pose.success()) << pose.reason;
  EXPECT_LT(rotation_angle_between(pose.cam2_from_cam1.rotation, truth.rotation), 1e-9);
  EXPECT_LT(angle_between(pose.cam2_from_cam1.translation, truth.translation), 1e-9);
  // Points behind the camera's z = 0 plane are counted: the lens sees past 90 degrees.
  int behind_z = 0;
  for (size_t i = 0; i < pose.points.size(); ++i)
    behind_z += pose.good[i] && pose.points[i].z() < 0;
  EXPECT_GT(behind_z, 5);
}

}  // namespace
}  // namespace cubemap
