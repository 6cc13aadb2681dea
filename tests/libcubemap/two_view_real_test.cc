// Two-view geometry on real fisheye photographs: the Ladybug checkerboard corners seen in two
// images are correspondences, and board poses fitted through the model give the true
// relative pose.
#include <gtest/gtest.h>

#include <algorithm>

#include "cubemap/essential_estimation.h"
#include "cubemap/ocam_io.h"
#include "cubemap/triangulation.h"
#include "test_support/board_pose.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

struct LadybugPair {
  int i, j;
  Rigid3d cam_j_from_cam_i;
  std::vector<BearingCorrespondence> correspondences;
  std::vector<Eigen::Vector3d> points_in_cam_i;  ///< the board corners, truth
  double baseline_mm;
};

std::vector<LadybugPair> ladybug_pairs(const std::string& data) {
  const OcamModel camera = read_ocam_model(data + "/calib/ladybug_fisheye.txt");
  const auto images = cubemap_test::read_ladybug_corners(data + "/real/ladybug/corners.csv");
  std::vector<Rigid3d> cam_from_board(9);
  for (int i = 1; i <= 8; ++i) {
    const auto pose = cubemap_test::fit_board_pose(camera, images[i]);
    cam_from_board[i] = Rigid3d(pose.rotation, pose.translation);
  }
  std::vector<LadybugPair> pairs;
  for (int i = 1; i <= 8; ++i) {
    for (int j = i + 1; j <= 8; ++j) {
      LadybugPair pair{i, j, cam_from_board[j] * cam_from_board[i].inverse(), {}, {}, 0.0};
      pair.baseline_mm = pair.cam_j_from_cam_i.inverse().translation.norm();
      for (size_t k = 0; k < images[i].size(); ++k) {
        pair.correspondences.push_back({measure_on_cube(camera.unproject(images[i][k].pixel)),
                                        measure_on_cube(camera.unproject(images[j][k].pixel))});
        pair.points_in_cam_i.push_back(cam_from_board[i] * images[i][k].board_point);
      }
      pairs.push_back(std::move(pair));
    }
  }
  return pairs;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * (v.size() - 1))];
}

TEST(LadybugTwoView, RealCorrespondencesPassTheSinThetaTestAtOnePixel) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const FaceViews faces = cube_face_views(CubeGeometry(650));
  InlierThreshold one_pixel;  // th = sqrt(chi2) * sigma = 1 px
  one_pixel.sigma_px = 1.0;
  one_pixel.chi2 = 1.0;
  const SinThetaMetric sin_theta(faces, one_pixel);
  const FacePixelDistanceMetric pixel_distance(faces, one_pixel);
  int passed = 0, total = 0;
  std::vector<double> residuals_px;
  for (const LadybugPair& pair : ladybug_pairs(data)) {
    const EpipolarModel model = epipolar_model_from_pose(pair.cam_j_from_cam_i);
    for (const auto& c : pair.correspondences) {
      passed += sin_theta.is_inlier(model, c);
      ++total;
      const EpipolarErrors e = pixel_distance.errors(model, c);
      residuals_px.push_back(std::sqrt(e.view1));
      residuals_px.push_back(std::sqrt(e.view2));
    }
  }
  EXPECT_EQ(total, 28 * 40);
  EXPECT_GE(passed, 0.95 * total);
  const double median = percentile(residuals_px, 0.5), p95 = percentile(residuals_px, 0.95);
  EXPECT_LT(median, 0.3);
  EXPECT_LT(p95, 1.0);
  RecordProperty("sin_theta_pass_rate", std::to_string(static_cast<double>(passed) / total));
  RecordProperty("residual_px_median_p95", std::to_string(median) + " " + std::to_string(p95));
}

TEST(LadybugTwoView, TriangulatedCornersLandOnTheBoard) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const FaceViews faces = cube_face_views(CubeGeometry(650));
  std::vector<double> errors_mm;
  int pairs_used = 0;
  for (const LadybugPair& pair : ladybug_pairs(data)) {
    if (pair.baseline_mm < 60.0) continue;
    ++pairs_used;
    for (size_t k = 0; k < pair.correspondences.size(); ++k) {
      for (TriangulationMethod method :
           {TriangulationMethod::kMidpoint, TriangulationMethod::kLinear}) {
        const TwoViewTriangulation t =
            triangulate_two_view(pair.cam_j_from_cam_i, pair.correspondences[k], faces, method);
        EXPECT_TRUE(t.in_front());
        errors_mm.push_back((t.point - pair.points_in_cam_i[k]).norm());
      }
    }
  }
  EXPECT_GT(pairs_used, 10);
  const double median = percentile(errors_mm, 0.5);
  const double worst = *std::max_element(errors_mm.begin(), errors_mm.end());
  EXPECT_LT(median, 0.5);
  EXPECT_LT(worst, 3.0);
  RecordProperty("triangulation_mm_median_max",
                 std::to_string(median) + " " + std::to_string(worst));
}

// The board is planar: a plane admits more than one essential matrix that explains every
// correspondence, so E-RANSAC's rotation may be another than the board poses give. What holds:
// the estimate explains the data, and so does the true pose (the ambiguity is the scene's, not
// a failure of the metric); how many pairs come out with another rotation is a figure the
// test keeps from growing.
TEST(LadybugTwoView, EssentialRansacExplainsTheDataButPlanarScenesAreAmbiguous) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const FaceViews faces = cube_face_views(CubeGeometry(650));
  const auto metric = make_inlier_metric(InlierMetricKind::kSinTheta, faces);
  int pairs = 0, wrong_rotation = 0;
  double worst_rotation_deg = 0.0;
  for (const LadybugPair& pair : ladybug_pairs(data)) {
    EssentialRansacOptions options;
    options.ransac.seed = 3;
    const EssentialResult result = estimate_essential(pair.correspondences, *metric, options);
    ASSERT_TRUE(result.success);
    EXPECT_GE(result.stats.inlier_ratio, 0.9) << pair.i << "-" << pair.j;
    const EpipolarModel truth = epipolar_model_from_pose(pair.cam_j_from_cam_i);
    size_t true_inliers = 0;
    for (const BearingCorrespondence& c : pair.correspondences)
      true_inliers += metric->is_inlier(truth, c);
    EXPECT_GE(true_inliers, 0.9 * pair.correspondences.size()) << pair.i << "-" << pair.j;
    double best = 180.0;
    for (const Rigid3d& pose : decompose_essential(result.model.essential)) {
      best = std::min(best, rotation_angle_between(pose.rotation, pair.cam_j_from_cam_i.rotation));
    }
    best *= 180.0 / M_PI;
    ++pairs;
    wrong_rotation += best > 5.0;
    worst_rotation_deg = std::max(worst_rotation_deg, best);
  }
  RecordProperty("pairs", pairs);
  RecordProperty("pairs_with_rotation_off_by_more_than_5_deg", wrong_rotation);
  RecordProperty("worst_rotation_error_deg", std::to_string(worst_rotation_deg));
  EXPECT_EQ(pairs, 28);           // images 1-8, every pair
  EXPECT_LE(wrong_rotation, 23);  // measured: 23 of 28 (worst 82.8 deg), seed 3
}

}  // namespace
}  // namespace cubemap
