// The camera models beside OCamCalib: round trips over their fields of view, Jet derivatives
// against central differences, the identities that relate them, their validity bounds, and
// the published TUM-VI calibrations of one camera in three models (read from the shared
// files) agreeing on every ray.
#include <Eigen/Geometry>
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/double_sphere.h"
#include "cubemap/camera_models/extended_unified.h"
#include "cubemap/camera_models/kannala_brandt.h"
#include "cubemap/camera_models/pinhole_radtan.h"
#include "cubemap/camera_models/unified.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d ray_at(double theta, double phi) {
  return Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                         std::cos(theta));
}

// TUM-VI cam0 as published (Kalibr equidistant; basalt's double sphere and EUCM).
KannalaBrandtModel tumvi_kb() {
  KannalaBrandtModel m;
  m.fx = 190.97847715128717, m.fy = 190.9733070521226;
  m.cx = 254.93170605935475, m.cy = 256.8974428996504;
  m.k1 = 0.0034823894022493434, m.k2 = 0.0007150348452162257;
  m.k3 = -0.0020532361418706202, m.k4 = 0.00020293673591811182;
  m.width = m.height = 512;
  m.max_angle = 97.5 * kDeg;
  return m;
}
DoubleSphereModel tumvi_ds() {
  DoubleSphereModel m;
  m.fx = 158.28600034966977, m.fy = 158.2743455478755;
  m.cx = 254.96116578191653, m.cy = 256.8894394501779;
  m.xi = -0.17213086034353243, m.alpha = 0.5931177593944744;
  m.width = m.height = 512;
  return m;
}
ExtendedUnifiedModel tumvi_eucm() {
  ExtendedUnifiedModel m;
  m.fx = 191.14799836282189, m.fy = 191.13150963902818;
  m.cx = 254.9585771534443, m.cy = 256.88154645599448;
  m.alpha = 0.6291060881178562, m.beta = 1.0418067381860868;
  m.width = m.height = 512;
  return m;
}
UnifiedModel mei_fisheye() {  // a 200-degree fisheye in Mei's model, with distortion
  UnifiedModel m;
  m.fx = 420.0, m.fy = 421.0, m.cx = 640.3, m.cy = 478.9;
  m.xi = 1.6;
  m.distortion.k1 = -0.08, m.distortion.k2 = 0.01, m.distortion.p1 = 4e-4, m.distortion.p2 = -3e-4;
  m.width = 1280, m.height = 960;
  return m;
}
PinholeRadtanModel ordinary_camera() {
  PinholeRadtanModel m;
  m.fx = 458.654, m.fy = 457.296, m.cx = 367.215, m.cy = 248.375;  // EuRoC cam0's intrinsics
  m.distortion.k1 = -0.28340811, m.distortion.k2 = 0.07395907;
  m.distortion.p1 = 0.00019359, m.distortion.p2 = 1.76187114e-05;
  m.width = 752, m.height = 480;
  m.max_angle = 55.0 * kDeg;
  return m;
}

/// Ray -> pixel -> ray over the cone up to max_theta, every azimuth: angle error below 1e-9.
template <typename Model>
void expect_ray_round_trips(const Model& model, double max_theta) {
  int tested = 0;
  for (double theta = 0.0; theta <= max_theta; theta += max_theta / 40) {
    for (double phi = 0.0; phi < 2 * M_PI; phi += M_PI / 7) {
      const Eigen::Vector3d ray = ray_at(theta, phi);
      const Eigen::Vector2d pixel = model.project_unchecked(ray);
      Eigen::Vector3d back;
      ASSERT_TRUE(model.unproject(pixel, &back)) << "theta " << theta / kDeg;
      EXPECT_LT(std::atan2(back.cross(ray).norm(), back.dot(ray)), 1e-9)
          << "theta " << theta / kDeg;
      EXPECT_NEAR(back.norm(), 1.0, 1e-12);
      ++tested;
    }
  }
  EXPECT_GT(tested, 500);
}

/// Pixel -> ray -> pixel over the image, where the pixel unprojects: below 1e-6 px.
template <typename Model>
void expect_pixel_round_trips(const Model& model) {
  int tested = 0;
  for (double v = 0; v < model.height; v += model.height / 23.0) {
    for (double u = 0; u < model.width; u += model.width / 29.0) {
      const Eigen::Vector2d pixel(u, v);
      Eigen::Vector3d ray;
      if (!model.unproject(pixel, &ray)) continue;
      Eigen::Vector2d back;
      if (!model.project(ray, &back)) continue;  // beyond the field of view
      EXPECT_LT((back - pixel).norm(), 1e-6) << u << ", " << v;
      ++tested;
    }
  }
  EXPECT_GT(tested, 150);
}

/// d pixel / d ray (Jets) against central differences, and d ray / d pixel likewise.
template <typename Model>
void expect_jet_derivatives(const Model& model, const Eigen::Vector3d& ray) {
  using Jet3 = ceres::Jet<double, 3>;
  Eigen::Matrix<Jet3, 3, 1> ray_jet;
  for (int i = 0; i < 3; ++i) ray_jet(i) = Jet3(ray(i), i);
  const Eigen::Matrix<Jet3, 2, 1> pixel_jet = model.project_unchecked(ray_jet);
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d plus = ray, minus = ray;
    plus(i) += h;
    minus(i) -= h;
    const Eigen::Vector2d numeric =
        (model.project_unchecked(plus) - model.project_unchecked(minus)) / (2 * h);
    EXPECT_NEAR(pixel_jet.x().v(i), numeric.x(), 1e-4 * (1 + std::abs(numeric.x())));
    EXPECT_NEAR(pixel_jet.y().v(i), numeric.y(), 1e-4 * (1 + std::abs(numeric.y())));
  }
  using Jet2 = ceres::Jet<double, 2>;
  const Eigen::Vector2d pixel = model.project_unchecked(ray);
  const Eigen::Matrix<Jet2, 2, 1> pixel_in(Jet2(pixel.x(), 0), Jet2(pixel.y(), 1));
  Eigen::Matrix<Jet2, 3, 1> ray_out;
  ASSERT_TRUE(model.unproject(pixel_in, &ray_out));
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d plus = pixel, minus = pixel;
    plus(i) += 1e-4;
    minus(i) -= 1e-4;
    Eigen::Vector3d a, b;
    ASSERT_TRUE(model.unproject(plus, &a));
    ASSERT_TRUE(model.unproject(minus, &b));
    const Eigen::Vector3d numeric = (a - b) / 2e-4;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(ray_out(k).v(i), numeric(k), 1e-7);
  }
}

TEST(KannalaBrandtModel, RoundTripsAndDerivatives) {
  const KannalaBrandtModel kb = tumvi_kb();
  expect_ray_round_trips(kb, kb.max_angle);
  expect_pixel_round_trips(kb);
  for (const Eigen::Vector3d& ray :
       {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(1.0, 0.4, -0.1),
        Eigen::Vector3d(-0.6, 0.5, 0.2)})
    expect_jet_derivatives(kb, ray);
}

TEST(KannalaBrandtModel, WithoutDistortionTheRadiusIsFocalTimesAngle) {
  KannalaBrandtModel kb;
  kb.fx = kb.fy = 300.0, kb.cx = 400.0, kb.cy = 300.0;
  kb.width = 800, kb.height = 600;
  const Eigen::Vector2d pixel = kb.project_unchecked(ray_at(60 * kDeg, 0.0));
  EXPECT_NEAR(pixel.x() - 400.0, 300.0 * M_PI / 3, 1e-9);
  EXPECT_NEAR(pixel.y(), 300.0, 1e-12);
  Eigen::Vector2d out;
  EXPECT_FALSE(kb.project(Eigen::Vector3d(0.0, 0.0, -1.0), &out));  // behind, beyond 90 deg
  Eigen::Vector3d ray;
  EXPECT_FALSE(kb.unproject(Eigen::Vector2d(400.0 + 300.0 * 1.7, 300.0), &ray));  // 97 deg
  EXPECT_TRUE(kb.unproject(Eigen::Vector2d(400.0 + 300.0 * 1.5, 300.0), &ray));   // 86 deg
  EXPECT_NEAR(std::acos(ray.z()), 1.5, 1e-12);
}

/// The model's own cone (cos_bound on z / |p|) is where the image stops being one to one
/// (for the double sphere a little before: its published bound is conservative by about a
/// degree): rays round-trip up to it, project() refuses rays past it, and a ray a few degrees
/// past it comes back as another ray, or not at all.
template <typename Model>
void expect_round_trips_end_at(const Model& model, double cos_bound) {
  const double bound = std::acos(cos_bound);
  for (double theta : {bound - 0.5 * kDeg, bound - 0.05 * kDeg}) {
    const Eigen::Vector3d ray = ray_at(theta, 0.4);
    Eigen::Vector3d back;
    ASSERT_TRUE(model.unproject(model.project_unchecked(ray), &back));
    EXPECT_LT((back - ray).norm(), 1e-6) << theta / kDeg;
  }
  for (double theta : {bound + 0.05 * kDeg, bound + 3 * kDeg, bound + 10 * kDeg}) {
    const Eigen::Vector3d ray = ray_at(theta, 0.4);
    Eigen::Vector2d pixel;
    EXPECT_FALSE(model.project(ray, &pixel)) << theta / kDeg;
    if (theta < bound + 2 * kDeg) continue;
    Eigen::Vector3d back;
    const bool lifted = model.unproject(model.project_unchecked(ray), &back);
    EXPECT_TRUE(!lifted || (back - ray).norm() > 1e-3) << theta / kDeg;
  }
}

TEST(DoubleSphereModel, RoundTripsAndDerivatives) {
  const DoubleSphereModel ds = tumvi_ds();
  expect_ray_round_trips(ds, 97.5 * kDeg);
  expect_pixel_round_trips(ds);
  for (const Eigen::Vector3d& ray :
       {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(1.0, 0.4, -0.1)})
    expect_jet_derivatives(ds, ray);
}

TEST(DoubleSphereModel, BoundsOfProjectionAndUnprojection) {
  DoubleSphereModel ds = tumvi_ds();
  ds.width = ds.height = 100000;  // the model's bounds, not the image's
  ds.cx = ds.cy = 50000;
  EXPECT_NEAR(std::acos(ds.min_cos_angle()) / kDeg, 125.2, 0.1);
  expect_round_trips_end_at(ds, ds.min_cos_angle());
  // Past r^2 = 1 / (2 alpha - 1) on the normalized plane no ray lands.
  const double r_max = 1.0 / std::sqrt(2 * ds.alpha - 1);
  Eigen::Vector3d ray;
  EXPECT_TRUE(ds.unproject(Eigen::Vector2d(ds.cx + 0.99 * r_max * ds.fx, ds.cy), &ray));
  EXPECT_FALSE(ds.unproject(Eigen::Vector2d(ds.cx + 1.01 * r_max * ds.fx, ds.cy), &ray));
  DoubleSphereModel pinhole = ds;  // xi = 0, alpha = 0: a pinhole
  pinhole.xi = 0.0, pinhole.alpha = 0.0;
  const Eigen::Vector3d p(0.2, -0.1, 1.0);
  EXPECT_LT((pinhole.project_unchecked(p) -
             Eigen::Vector2d(ds.fx * 0.2 + ds.cx, -ds.fy * 0.1 + ds.cy)).norm(), 1e-9);
}

TEST(ExtendedUnifiedModel, RoundTripsDerivativesAndBounds) {
  const ExtendedUnifiedModel eucm = tumvi_eucm();
  expect_ray_round_trips(eucm, 97.5 * kDeg);
  expect_pixel_round_trips(eucm);
  ExtendedUnifiedModel unbounded = eucm;
  unbounded.width = unbounded.height = 100000;
  unbounded.cx = unbounded.cy = 50000;
  // The bound is on z / d: as an angle off the axis, z / |p| = -sqrt(b w^2 / (1 - w^2 + b w^2)).
  const double w2 = std::pow(unbounded.min_z_over_d(), 2), b = unbounded.beta;
  expect_round_trips_end_at(unbounded, -std::sqrt(b * w2 / (1 - w2 + b * w2)));
  for (const Eigen::Vector3d& ray :
       {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(1.0, 0.4, -0.1)})
    expect_jet_derivatives(eucm, ray);
  Eigen::Vector3d ray;
  const double r_max = 1.0 / std::sqrt(eucm.beta * (2 * eucm.alpha - 1));
  EXPECT_TRUE(eucm.unproject(Eigen::Vector2d(eucm.cx + 0.99 * r_max * eucm.fx, eucm.cy), &ray));
  EXPECT_FALSE(eucm.unproject(Eigen::Vector2d(eucm.cx + 1.01 * r_max * eucm.fx, eucm.cy), &ray));
}

// With beta = 1 the extended model is the double sphere with xi = 0, and the unified model
// with xi = alpha / (1 - alpha) and focal lengths (fx, fy) / (1 - alpha).
TEST(ExtendedUnifiedModel, IsTheUnifiedModelAndADoubleSphereAtBetaOne) {
  ExtendedUnifiedModel eucm = tumvi_eucm();
  eucm.beta = 1.0;
  DoubleSphereModel ds = tumvi_ds();
  ds.fx = eucm.fx, ds.fy = eucm.fy, ds.cx = eucm.cx, ds.cy = eucm.cy;
  ds.xi = 0.0, ds.alpha = eucm.alpha;
  UnifiedModel ucm;
  ucm.xi = eucm.alpha / (1 - eucm.alpha);
  ucm.fx = eucm.fx / (1 - eucm.alpha), ucm.fy = eucm.fy / (1 - eucm.alpha);
  ucm.cx = eucm.cx, ucm.cy = eucm.cy;
  for (double theta : {0.0, 20.0, 60.0, 95.0}) {
    const Eigen::Vector3d ray = 3.0 * ray_at(theta * kDeg, 0.7);
    const Eigen::Vector2d e = eucm.project_unchecked(ray);
    EXPECT_LT((ds.project_unchecked(ray) - e).norm(), 1e-9) << theta;
    EXPECT_LT((ucm.project_unchecked(ray) - e).norm(), 1e-9) << theta;
  }
}

TEST(UnifiedModel, WideFisheyeWithDistortionRoundTrips) {
  const UnifiedModel mei = mei_fisheye();
  expect_ray_round_trips(mei, 100 * kDeg);
  expect_pixel_round_trips(mei);
  UnifiedModel undistorted = mei;  // the fold of the unified model itself, at 1 / xi
  undistorted.distortion = RadialTangential();
  undistorted.width = undistorted.height = 100000;
  undistorted.cx = undistorted.cy = 50000;
  EXPECT_NEAR(std::acos(undistorted.min_cos_angle()) / kDeg, 128.7, 0.1);
  expect_round_trips_end_at(undistorted, undistorted.min_cos_angle());
  for (const Eigen::Vector3d& ray :
       {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(1.0, 0.4, -0.2)})
    expect_jet_derivatives(mei, ray);
}

TEST(UnifiedModel, ParabolicMirrorSeesAllButStraightBack) {
  UnifiedModel parabolic;  // xi = 1: the catadioptric case
  parabolic.fx = parabolic.fy = 250.0, parabolic.cx = parabolic.cy = 500.0;
  parabolic.width = parabolic.height = 1000;
  EXPECT_DOUBLE_EQ(parabolic.min_cos_angle(), -1.0);
  expect_ray_round_trips(parabolic, 150 * kDeg);
  // A parabola: radius 2 f tan(theta / 2) on the image.
  const Eigen::Vector2d pixel = parabolic.project_unchecked(ray_at(120 * kDeg, 0.0));
  EXPECT_NEAR(pixel.x() - 500.0, 250.0 * std::tan(60 * kDeg), 1e-9);
  Eigen::Vector2d out;
  EXPECT_FALSE(parabolic.project(Eigen::Vector3d(0.0, 0.0, -1.0), &out));
  UnifiedModel pinhole = parabolic;  // xi = 0: a pinhole
  pinhole.xi = 0.0;
  EXPECT_FALSE(pinhole.project(ray_at(91 * kDeg, 0.0), &out));
  EXPECT_NEAR(pinhole.project_unchecked(ray_at(45 * kDeg, 0.0)).x() - 500.0, 250.0, 1e-9);
}

TEST(PinholeRadtanModel, RoundTripsDerivativesAndFieldOfView) {
  const PinholeRadtanModel cam = ordinary_camera();
  expect_ray_round_trips(cam, 45 * kDeg);
  expect_pixel_round_trips(cam);
  for (const Eigen::Vector3d& ray :
       {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(-0.5, 0.3, 1.0)})
    expect_jet_derivatives(cam, ray);
  Eigen::Vector2d pixel;
  EXPECT_FALSE(cam.project(ray_at(60 * kDeg, 0.0), &pixel));  // beyond max_angle
  EXPECT_FALSE(cam.project(Eigen::Vector3d(0.1, 0.0, -1.0), &pixel));
  // The distortion's own numbers: (0.1, 0.2) on the normalized plane.
  const Eigen::Vector2d d = cam.distortion.distort(Eigen::Vector2d(0.1, 0.2));
  const double r2 = 0.05, radial = 1 + cam.distortion.k1 * r2 + cam.distortion.k2 * r2 * r2;
  EXPECT_NEAR(d.x(), 0.1 * radial + 2 * cam.distortion.p1 * 0.02 + cam.distortion.p2 * (r2 + 0.02),
              1e-15);
  EXPECT_NEAR(d.y(), 0.2 * radial + cam.distortion.p1 * (r2 + 0.08) + 2 * cam.distortion.p2 * 0.02,
              1e-15);
}

// One physical camera (TUM-VI cam0) in three published calibrations: a ray lands within
// 0.07 px at 10 degrees, 0.17 px at 30, 0.4 px at 60 and 0.8 px at 90 (shared/data/README).
TEST(CameraModels, TumViCalibrationsInThreeModelsAgree) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const auto kb = std::get<KannalaBrandtModel>(
      read_camera_model(data + "/calib/tumvi_512_kalibr_equidistant.yaml", 0));
  const auto ds = std::get<DoubleSphereModel>(
      read_camera_model(data + "/calib/basalt/tumvi_512_ds_calib.json", 0));
  const auto eucm = std::get<ExtendedUnifiedModel>(
      read_camera_model(data + "/calib/basalt/tumvi_512_eucm_calib.json", 0));
  const std::vector<std::pair<double, double>> bounds = {
      {10, 0.07}, {30, 0.17}, {60, 0.4}, {90, 0.8}};
  for (const auto& [theta, bound] : bounds) {
    double kb_ds = 0, kb_eucm = 0;
    for (double phi = 0; phi < 2 * M_PI; phi += M_PI / 12) {
      const Eigen::Vector3d ray = ray_at(theta * kDeg, phi);
      const Eigen::Vector2d a = kb.project_unchecked(ray);
      kb_ds = std::max(kb_ds, (ds.project_unchecked(ray) - a).norm());
      kb_eucm = std::max(kb_eucm, (eucm.project_unchecked(ray) - a).norm());
    }
    EXPECT_LT(kb_ds, bound * 1.05) << theta << " deg";
    EXPECT_LT(kb_eucm, bound * 1.1) << theta << " deg";
    RecordProperty("kb_ds_px_at_" + std::to_string(int(theta)), std::to_string(kb_ds));
    RecordProperty("kb_eucm_px_at_" + std::to_string(int(theta)), std::to_string(kb_eucm));
  }
}

}  // namespace
}  // namespace cubemap
