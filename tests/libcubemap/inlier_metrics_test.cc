#include "cubemap/inlier_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_support/two_view_scene.h"

namespace cubemap {
namespace {

constexpr double kFaceSize = 650.0;
constexpr double kFocal = kFaceSize / 2;

// The plane through the camera centre that meets the face of `face_view` in the line at
// pixel distance `d` from face pixel `p`, in direction `m` (unit, perpendicular to the line).
Eigen::Vector3d plane_at_distance(const VirtualPinhole& face_view, const Eigen::Vector2d& p,
                                  const Eigen::Vector2d& m, double d) {
  const Eigen::Vector2d on_line = p + d * m - face_view.principal_point;
  const Eigen::Vector3d point(on_line.x(), on_line.y(), face_view.focal);
  const Eigen::Vector3d direction(-m.y(), m.x(), 0.0);
  return face_view.face_from_cam.transpose() * point.cross(direction);
}

// Pixel distance from p at which "sin(angle to plane) <= bound" stops holding.
template <typename Bound>
double flip_distance(const VirtualPinhole& face, const Eigen::Vector2d& p, const Eigen::Vector2d& m,
                     Bound bound) {
  const Eigen::Vector3d ray = face.unproject(p);
  auto passes = [&](double d) {
    const Eigen::Vector3d n = plane_at_distance(face, p, m, d);
    return std::abs(ray.dot(n)) / n.norm() <= bound(ray, n);
  };
  double lo = 0.0, hi = 10.0;
  EXPECT_TRUE(passes(lo));
  EXPECT_FALSE(passes(hi));
  for (int i = 0; i < 60; ++i) (passes(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

TEST(SinThetaBound, EqualsThresholdOverFocalAtTheFaceCentre) {
  const CubeGeometry cube(650);
  for (CubeFace face : kAllCubeFaces) {
    const VirtualPinhole view = cube.face_view(face);
    const Eigen::Vector3d centre = view.unproject(view.principal_point);
    for (double angle = 0.0; angle < M_PI; angle += 0.4) {
      const Eigen::Vector2d m(std::cos(angle), std::sin(angle));
      const Eigen::Vector3d n = plane_at_distance(view, view.principal_point, m, 3.0);
      // Exactly sin(atan(th / f)), which is th / f to first order.
      EXPECT_NEAR(sin_theta_bound(view, centre, n, 1.0), std::sin(std::atan(1.0 / kFocal)), 1e-12);
      EXPECT_NEAR(sin_theta_bound(view, centre, n, 1.0), 1.0 / kFocal, 1e-7);
      EXPECT_NEAR(sin_theta_bound(view, centre, n, 2.0), std::sin(std::atan(2.0 / kFocal)), 1e-12);
    }
  }
}

// The paper's claim: the sin-theta bound keeps the pixel threshold on the whole face, while
// a constant angle does not.
TEST(SinThetaBound, FlipsNearThePixelThresholdOverTheWholeFace) {
  const CubeGeometry cube(650);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pixel(0.0, kFaceSize);
  std::uniform_real_distribution<double> angle(0.0, 2 * M_PI);
  const double th = 1.0;
  double sin_min = 1e9, sin_max = 0, const_min = 1e9, const_max = 0;
  for (CubeFace face : {CubeFace::kFront, CubeFace::kLeft, CubeFace::kTop}) {
    const VirtualPinhole view = cube.face_view(face);
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector2d p(pixel(rng), pixel(rng));
      const double a = angle(rng);
      const Eigen::Vector2d m(std::cos(a), std::sin(a));
      const double d_sin =
          flip_distance(view, p, m, [&](const Eigen::Vector3d& r, const Eigen::Vector3d& n) {
            return sin_theta_bound(view, r, n, th);
          });
      const double d_const =
          flip_distance(view, p, m, [&](const Eigen::Vector3d&, const Eigen::Vector3d&) {
            return std::sin(std::atan(th / kFocal));
          });
      sin_min = std::min(sin_min, d_sin), sin_max = std::max(sin_max, d_sin);
      const_min = std::min(const_min, d_const), const_max = std::max(const_max, d_const);
    }
  }
  EXPECT_GT(sin_min, 0.99 * th);
  EXPECT_LT(sin_max, 1.15 * th);
  EXPECT_GT(const_min, 0.99 * th);
  EXPECT_GT(const_max, 2.0 * th);  // up to ~3 th towards the face corners
  EXPECT_LT(const_max, 3.2 * th);
  RecordProperty("sin_theta_flip_band", std::to_string(sin_min) + " .. " + std::to_string(sin_max));
  RecordProperty("constant_angle_flip_band",
                 std::to_string(const_min) + " .. " + std::to_string(const_max));
}

class AllMetrics : public ::testing::TestWithParam<InlierMetricKind> {
 protected:
  FaceViews faces_ = cube_face_views(CubeGeometry(650));
};

TEST_P(AllMetrics, SeparateExactFromDisplacedCorrespondences) {
  const auto metric = make_inlier_metric(GetParam(), faces_);
  const Rigid3d pose(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, 0.1).normalized())),
      Eigen::Vector3d(0.5, 0.1, 0.2));
  cubemap_test::TwoViewSceneOptions options;
  options.noise_px = 0.0;
  options.outlier_ratio = 0.0;
  options.num_points = 200;
  const auto scene = cubemap_test::make_two_view_scene(pose, options);
  const EpipolarModel model = [&] {
    Rigid3d p = pose;
    p.translation.normalize();
    return EpipolarModel{essential_from_pose(p), p};
  }();
  const CubeGeometry cube(650);
  int displaced_outliers = 0;
  for (const auto& c : scene.correspondences) {
    const EpipolarErrors e = metric->errors(model, c);
    EXPECT_LT(e.view1, 1e-6) << metric->name();
    EXPECT_LT(e.view2, 1e-6) << metric->name();
    // Move view 2's measurement 6 px across its face: an outlier for every metric unless the
    // shift runs along the epipolar line.
    FacePoint fp = cube.to_face(c.view2.bearing);
    const Eigen::Vector3d n = model.essential * c.view1.bearing;
    const Eigen::Vector3d n_face = face_from_cam(fp.face) * n;
    fp.pixel += 6.0 * Eigen::Vector2d(n_face.x(), n_face.y()).normalized();
    BearingCorrespondence moved = c;
    moved.view2.bearing = cube.to_bearing(fp);
    displaced_outliers += !metric->is_inlier(model, moved);
  }
  // The metrics that measure the distance to the epipolar plane flag (nearly) all; the
  // algebraic residual shrinks near the epipole and the reprojection angle splits the error
  // over both views, so they let more through.
  const bool plane_distance = GetParam() == InlierMetricKind::kSinTheta ||
                              GetParam() == InlierMetricKind::kPixelDistance ||
                              GetParam() == InlierMetricKind::kConstantAngle;
  EXPECT_GE(displaced_outliers, plane_distance ? 195 : 170) << metric->name();
}

TEST_P(AllMetrics, DegenerateInputsGiveNoNaN) {
  const auto metric = make_inlier_metric(GetParam(), faces_);
  const Rigid3d pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1));
  const EpipolarModel model{essential_from_pose(pose), pose};
  // View 1's bearing along the translation: E r1 = 0.
  BearingCorrespondence at_epipole{measure_on_cube(Eigen::Vector3d(0, 0, 1)),
                                   measure_on_cube(Eigen::Vector3d(0, 0, 1))};
  // An epipolar plane parallel to a face: translation along x, point along y (top face).
  const Rigid3d sideways(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  const EpipolarModel sideways_model{essential_from_pose(sideways), sideways};
  BearingCorrespondence parallel{measure_on_cube(Eigen::Vector3d(0.01, -1, 0)),
                                 measure_on_cube(Eigen::Vector3d(0.02, -1, 0))};
  for (const auto& [m, c] : {std::pair{model, at_epipole}, std::pair{sideways_model, parallel},
                             std::pair{EpipolarModel{}, parallel}}) {
    const EpipolarErrors e = metric->errors(m, c);
    EXPECT_FALSE(std::isnan(e.view1)) << metric->name();
    EXPECT_FALSE(std::isnan(e.view2)) << metric->name();
  }
}

INSTANTIATE_TEST_SUITE_P(Metrics, AllMetrics,
                         ::testing::Values(InlierMetricKind::kSinTheta,
                                           InlierMetricKind::kConstantAngle,
                                           InlierMetricKind::kReprojectionAngle,
                                           InlierMetricKind::kAlgebraic,
                                           InlierMetricKind::kPixelDistance),
                         [](const auto& info) {
                           std::string name(metric_name(info.param));
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

// The metric's squared, division-light form of the bound against sin_theta_bound itself:
// chi2 (sin / bound)^2 wherever the measurement is within the largest bound.
TEST(SinThetaMetric, ErrorIsTheRatioToSinThetaBound) {
  const FaceViews faces = cube_face_views(CubeGeometry(static_cast<int>(kFaceSize)));
  const InlierThreshold threshold;
  SinThetaMetric metric(faces, threshold);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> pixel(5.0, kFaceSize - 5.0), offset(-3.0, 3.0),
      direction(0.0, 2.0 * M_PI);
  int compared = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int face = static_cast<int>(random() % 6);
    const int level = static_cast<int>(random() % 8);
    const VirtualPinhole& view = faces[face];
    const Eigen::Vector2d p(pixel(random), pixel(random));
    const double a = direction(random);
    const Eigen::Vector3d n =
        plane_at_distance(view, p, {std::cos(a), std::sin(a)}, offset(random));
    // A model whose plane in view 1 is n for this bearing: E^T r2 = n with r2 = z, E = z n^T.
    EpipolarModel model;
    model.essential = Eigen::Vector3d::UnitZ() * n.transpose();
    BearingCorrespondence c;
    c.view1 = {view.unproject(p), face, level};
    c.view2 = {Eigen::Vector3d::UnitZ(), 0, 0};
    const double error = metric.errors(model, c).view1;
    const double s = std::abs(c.view1.bearing.dot(n)) / (c.view1.bearing.norm() * n.norm());
    const double th = threshold.threshold_px(level);
    const double largest = std::sin(std::atan(th / view.focal));
    if (s > largest) {
      EXPECT_NEAR(error, threshold.chi2 * (s / largest) * (s / largest), 1e-9 * error);
      continue;
    }
    const double bound = sin_theta_bound(view, c.view1.bearing, n, th);
    EXPECT_NEAR(error, threshold.chi2 * (s / bound) * (s / bound), 1e-9 * (1.0 + error));
    ++compared;
  }
  EXPECT_GT(compared, 500);
}

TEST(InlierMetrics, NamesRoundTripAndThresholdScalesWithLevel) {
  EXPECT_EQ(metric_from_name("sin-theta"), InlierMetricKind::kSinTheta);
  EXPECT_FALSE(metric_from_name("cosine"));
  InlierThreshold t;
  EXPECT_NEAR(t.threshold_px(0), std::sqrt(3.84), 1e-12);
  EXPECT_NEAR(t.sigma_at(2), 1.44, 1e-12);
  t.sigma_px = 0;
  EXPECT_THROW(t.validate(), std::invalid_argument);
}

TEST(FacePixelDistance, IsTheDistanceToTheLineOnTheFace) {
  const VirtualPinhole view = CubeGeometry(650).face_view(CubeFace::kRight);
  const Eigen::Vector2d p(100, 420);
  const Eigen::Vector2d m = Eigen::Vector2d(1, 2).normalized();
  const Eigen::Vector3d n = plane_at_distance(view, p, m, 2.5);
  EXPECT_NEAR(face_pixel_distance_to_plane(view, view.unproject(p), n), 2.5, 1e-9);
}

}  // namespace
}  // namespace cubemap
