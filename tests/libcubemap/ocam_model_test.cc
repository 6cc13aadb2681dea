#include "cubemap/ocam_model.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "cubemap/builtin_cameras.h"
#include "cubemap/ocam_io.h"
#include "test_support/oracle.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

constexpr double kDeg = M_PI / 180.0;

void expect_oracle_reproduced(const std::string& calib, const std::string& oracle_csv) {
  const OcamModel model = read_ocam_model(calib);
  const cubemap_test::Oracle oracle = cubemap_test::read_oracle(oracle_csv);
  ASSERT_GT(oracle.rows.size(), 150u);
  int cam2world = 0, world2cam = 0, exact_compared = 0;
  for (const auto& row : oracle.rows) {
    SCOPED_TRACE(row.kind + " row " + std::to_string(row.row) + " col " + std::to_string(row.col));
    const Eigen::Vector3d ray = cubemap_test::toolbox_to_camera(row.ray);
    if (row.kind == "cam2world") {
      ++cam2world;
      const Eigen::Vector3d bearing = model.unproject(Eigen::Vector2d(row.col, row.row));
      EXPECT_LT((bearing - ray).norm(), 1e-6);
      // The toolbox's own round trip through invpol.
      const Eigen::Vector2d back = model.project_unchecked(ray);
      EXPECT_NEAR(back.x(), row.col_back, 1e-3);
      EXPECT_NEAR(back.y(), row.row_back, 1e-3);
    } else {
      ++world2cam;
      const Eigen::Vector2d pixel = model.project_unchecked(ray);
      EXPECT_NEAR(pixel.x(), row.col_back, 1e-3);
      EXPECT_NEAR(pixel.y(), row.row_back, 1e-3);
      // Inverting pol exactly differs from the toolbox by the invpol fit error only.
      if (model.in_field_of_view(ray)) {
        const Eigen::Vector2d exact = model.project_unchecked(ray, ProjectionMethod::kExact);
        EXPECT_LT((exact - pixel).norm(), 0.1);
        ++exact_compared;
      }
    }
  }
  EXPECT_EQ(cam2world, 81);
  EXPECT_EQ(world2cam, 88);
  EXPECT_GE(exact_compared, world2cam / 2);  // the exact projection was compared at all
  // main.cpp's example world2cam(100, 200, -300).
  const Eigen::Vector2d example =
      model.project_unchecked(cubemap_test::toolbox_to_camera(Eigen::Vector3d(100, 200, -300)));
  EXPECT_NEAR(example.x(), oracle.example_col, 1e-6);
  EXPECT_NEAR(example.y(), oracle.example_row, 1e-6);
}

TEST(OcamModelOracle, LafidaCam0ReproducesToolbox) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  expect_oracle_reproduced(data + "/calib/lafida_cam0.txt", data + "/oracle/lafida_cam0.csv");
}

TEST(OcamModelOracle, LadybugReproducesToolbox) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  expect_oracle_reproduced(data + "/calib/ladybug_fisheye.txt",
                           data + "/oracle/ladybug_fisheye.csv");
}

// Worst pixel round-trip error unproject -> project over a grid of the valid region.
double worst_round_trip(const OcamModel& model, ProjectionMethod method, int* checked) {
  double worst = 0.0;
  *checked = 0;
  // Pixels at least half a pixel inside the image: at the very border the invpol error may
  // put the projection a hair outside it.
  for (double v = 0.5; v <= model.height() - 1.5; v += 3.7) {
    for (double u = 0.5; u <= model.width() - 1.5; u += 3.7) {
      const Eigen::Vector2d pixel(u, v);
      const Eigen::Vector3d bearing = model.unproject(pixel);
      if (!model.in_field_of_view(bearing)) continue;
      const auto back = model.project(bearing, method);
      if (!back) {
        ADD_FAILURE() << "valid pixel " << u << "," << v << " did not project back";
        continue;
      }
      worst = std::max(worst, (*back - pixel).norm());
      ++*checked;
    }
  }
  return worst;
}

TEST(OcamModel, RoundTripBelowHundredthOfPixelOverValidRegion) {
  const OcamModel model = lafida_cam0_camera();
  int checked = 0;
  EXPECT_LT(worst_round_trip(model, ProjectionMethod::kInversePolynomial, &checked), 0.01);
  EXPECT_GT(checked, 15000);
  EXPECT_LT(worst_round_trip(model, ProjectionMethod::kExact, &checked), 1e-6);
}

TEST(OcamModel, LadybugRoundTrip) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const OcamModel model = read_ocam_model(data + "/calib/ladybug_fisheye.txt");
  int checked = 0;
  EXPECT_LT(worst_round_trip(model, ProjectionMethod::kInversePolynomial, &checked), 0.01);
  EXPECT_LT(worst_round_trip(model, ProjectionMethod::kExact, &checked), 1e-6);
  EXPECT_GT(checked, 50000);
}

TEST(OcamModel, CentreAndAxis) {
  const OcamModel model = lafida_cam0_camera();
  const Eigen::Vector3d axis = model.unproject(model.params().center);
  EXPECT_LT((axis - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  const auto centre = model.project(Eigen::Vector3d(0, 0, 2.5));
  ASSERT_TRUE(centre);
  EXPECT_LT((*centre - model.params().center).norm(), 1e-9);
  // x right is the column direction, y down the row direction.
  const auto right = model.project(Eigen::Vector3d(0.2, 0, 1));
  const auto down = model.project(Eigen::Vector3d(0, 0.2, 1));
  ASSERT_TRUE(right && down);
  EXPECT_GT(right->x(), model.params().center.x() + 10);
  EXPECT_NEAR(right->y(), model.params().center.y(), 1.0);
  EXPECT_GT(down->y(), model.params().center.y() + 10);
}

TEST(OcamModel, FieldOfViewConeAllowsRaysBeyondNinetyDegrees) {
  const OcamModel model = lafida_cam0_camera();
  EXPECT_NEAR(model.fov_degrees(), 190.0, 1e-9);
  // 93 degrees off the axis, to the right: seen, although z < 0.
  const Eigen::Vector3d behind(std::sin(93 * kDeg), 0.0, std::cos(93 * kDeg));
  ASSERT_LT(behind.z(), 0.0);
  EXPECT_TRUE(model.in_field_of_view(behind));
  const auto pixel = model.project(behind);
  ASSERT_TRUE(pixel);
  EXPECT_LT((model.unproject(*pixel) - behind).norm(), 1e-4);
  // 97 degrees: outside the cone.
  EXPECT_FALSE(model.project(Eigen::Vector3d(std::sin(97 * kDeg), 0.0, std::cos(97 * kDeg))));
  // Inside the cone but above the cropped image (Lafida's circle is cut at the top).
  EXPECT_FALSE(model.project(Eigen::Vector3d(0.0, -std::sin(80 * kDeg), std::cos(80 * kDeg))));
  EXPECT_FALSE(model.project(Eigen::Vector3d(0, 0, -1)));
  EXPECT_FALSE(model.project(Eigen::Vector3d(0, 0, 0)));
}

TEST(OcamModel, FitsInversePolynomialWhenMissing) {
  OcamParams params = lafida_cam0_camera().params();
  params.project_poly.clear();
  const OcamModel fitted(params);
  EXPECT_TRUE(fitted.inverse_poly_was_fitted());
  EXPECT_LT(fitted.inverse_poly_max_error_px(), 0.01);
  int checked = 0;
  EXPECT_LT(worst_round_trip(fitted, ProjectionMethod::kInversePolynomial, &checked), 0.01);
  // A useless inverse polynomial is replaced as well.
  params.project_poly = {100.0, 1.0};
  EXPECT_TRUE(OcamModel(params).inverse_poly_was_fitted());
  // The file's own one is kept.
  EXPECT_FALSE(lafida_cam0_camera().inverse_poly_was_fitted());
  EXPECT_LT(lafida_cam0_camera().inverse_poly_max_error_px(), 0.05);
}

TEST(OcamModel, DerivesFieldOfViewWhenNotGiven) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  // Ladybug's image corners lie inside its lens circle: the FoV reaches the corner rays.
  const OcamModel ladybug = read_ocam_model(data + "/calib/ladybug_fisheye.txt");
  double widest = 0.0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1023, 0),
                                        Eigen::Vector2d(0, 767), Eigen::Vector2d(1023, 767)}) {
    widest = std::max(widest, std::acos(ladybug.unproject(corner).z()));
  }
  EXPECT_NEAR(widest, ladybug.max_angle(), 1e-3);
  EXPECT_GT(ladybug.fov_degrees(), 140.0);
  // An explicit FoV wins.
  EXPECT_NEAR(read_ocam_model(data + "/calib/ladybug_fisheye.txt", 120.0).fov_degrees(), 120.0,
              1e-9);
}

TEST(OcamModel, ScaledModelMatchesResizedPixels) {
  const OcamModel model = lafida_cam0_camera();
  const OcamModel half = model.scaled(0.5, 377, 240);
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(100, 50), Eigen::Vector2d(400, 300)}) {
    const Eigen::Vector2d small =
        0.5 * (pixel + Eigen::Vector2d(0.5, 0.5)) - Eigen::Vector2d(0.5, 0.5);
    EXPECT_LT((half.unproject(small) - model.unproject(pixel)).norm(), 1e-9);
  }
}

TEST(OcamModel, RejectsBadParameters) {
  OcamParams params = lafida_cam0_camera().params();
  OcamParams p = params;
  p.width = 0;
  EXPECT_THROW(OcamModel{p}, std::invalid_argument);
  p = params;
  p.affine << 1, 2, 0.5, 1;  // det = 0
  EXPECT_THROW(OcamModel{p}, std::invalid_argument);
  p = params;
  p.unproject_poly.clear();
  EXPECT_THROW(OcamModel{p}, std::invalid_argument);
  p = params;
  p.max_angle = 200 * kDeg;  // a half angle past 180 degrees
  EXPECT_THROW(OcamModel{p}, std::invalid_argument);
  p = params;
  p.unproject_poly = {-100.0, 0.0, 0.01};  // the angle falls from the first pixel on
  EXPECT_THROW(OcamModel{p}, std::invalid_argument);
}

// Jets run through the templated kernels and give the same derivatives as central
// differences.
TEST(OcamModel, JetDerivativesMatchCentralDifferences) {
  using Jet = ceres::Jet<double, 3>;
  const OcamModel model = lafida_cam0_camera();
  for (const Eigen::Vector3d& ray :
       {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(1.0, 0.4, -0.05),
        Eigen::Vector3d(-0.7, 0.5, 0.2)}) {
    Eigen::Matrix<Jet, 3, 1> ray_jet;
    for (int i = 0; i < 3; ++i) ray_jet(i) = Jet(ray(i), i);
    for (ProjectionMethod method :
         {ProjectionMethod::kInversePolynomial, ProjectionMethod::kExact}) {
      Eigen::Matrix<Jet, 2, 1> pixel_jet;
      ASSERT_TRUE(model.project(ray_jet, &pixel_jet, method));
      const double h = 1e-6;
      for (int i = 0; i < 3; ++i) {
        Eigen::Vector3d plus = ray, minus = ray;
        plus(i) += h;
        minus(i) -= h;
        const Eigen::Vector2d numeric =
            (model.project_unchecked(plus, method) - model.project_unchecked(minus, method)) /
            (2 * h);
        EXPECT_NEAR(pixel_jet.x().v(i), numeric.x(), 1e-4);
        EXPECT_NEAR(pixel_jet.y().v(i), numeric.y(), 1e-4);
      }
    }
  }
  // Unprojection of a pixel with Jets.
  using Jet2 = ceres::Jet<double, 2>;
  const Eigen::Vector2d pixel(500.0, 120.0);
  const Eigen::Matrix<Jet2, 2, 1> pixel_jet(Jet2(pixel.x(), 0), Jet2(pixel.y(), 1));
  const Eigen::Matrix<Jet2, 3, 1> bearing = model.unproject(pixel_jet);
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d plus = pixel, minus = pixel;
    plus(i) += 1e-4;
    minus(i) -= 1e-4;
    const Eigen::Vector3d numeric = (model.unproject(plus) - model.unproject(minus)) / 2e-4;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(bearing(k).v(i), numeric(k), 1e-7);
  }
}

}  // namespace
}  // namespace cubemap
