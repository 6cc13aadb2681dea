// Project and unproject per point for each camera model (TUM-VI cam0's published
// calibrations; OCamCalib's Lafida camera for comparison), over rays spread across the field
// of view. items_per_second: points per second.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "cubemap/builtin_cameras.h"
#include "cubemap/camera_models/double_sphere.h"
#include "cubemap/camera_models/extended_unified.h"
#include "cubemap/camera_models/kannala_brandt.h"
#include "cubemap/camera_models/pinhole_radtan.h"
#include "cubemap/camera_models/unified.h"

namespace {

using namespace cubemap;

KannalaBrandtModel kb() {
  KannalaBrandtModel m;
  m.fx = 190.978, m.fy = 190.973, m.cx = 254.932, m.cy = 256.897;
  m.k1 = 0.0034824, m.k2 = 0.000715, m.k3 = -0.0020532, m.k4 = 0.00020294;
  m.width = m.height = 512;
  m.max_angle = 97.5 * M_PI / 180;
  return m;
}
DoubleSphereModel ds() {
  DoubleSphereModel m;
  m.fx = 158.286, m.fy = 158.274, m.cx = 254.961, m.cy = 256.889;
  m.xi = -0.17213, m.alpha = 0.59312;
  m.width = m.height = 512;
  return m;
}
ExtendedUnifiedModel eucm() {
  ExtendedUnifiedModel m;
  m.fx = 191.148, m.fy = 191.132, m.cx = 254.959, m.cy = 256.882;
  m.alpha = 0.62911, m.beta = 1.04181;
  m.width = m.height = 512;
  return m;
}
UnifiedModel mei() {
  UnifiedModel m;
  m.fx = 420.0, m.fy = 421.0, m.cx = 640.3, m.cy = 478.9, m.xi = 1.6;
  m.distortion.k1 = -0.08, m.distortion.k2 = 0.01, m.distortion.p1 = 4e-4, m.distortion.p2 = -3e-4;
  m.width = 1280, m.height = 960;
  return m;
}
PinholeRadtanModel pinhole() {
  PinholeRadtanModel m;
  m.fx = 458.654, m.fy = 457.296, m.cx = 367.215, m.cy = 248.375;
  m.distortion.k1 = -0.2834, m.distortion.k2 = 0.07396, m.distortion.p1 = 1.9e-4;
  m.distortion.p2 = 1.8e-5;
  m.width = 752, m.height = 480;
  m.max_angle = 45 * M_PI / 180;
  return m;
}

/// 1024 unit rays up to max_angle off the axis.
std::vector<Eigen::Vector3d> rays(double max_angle) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 1024; ++i) {
    const double theta = max_angle * std::sqrt((i + 0.5) / 1024.0);
    const double phi = 2.399963 * i;  // golden angle
    out.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                     std::cos(theta));
  }
  return out;
}

template <typename Model>
void project_all(benchmark::State& state, const Model& model, double max_angle) {
  const std::vector<Eigen::Vector3d> points = rays(max_angle);
  for (auto _ : state) {
    for (const Eigen::Vector3d& ray : points) {
      Eigen::Vector2d pixel = model.project_unchecked(ray);
      benchmark::DoNotOptimize(pixel);
    }
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}

template <typename Model>
void unproject_all(benchmark::State& state, const Model& model, double max_angle) {
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& ray : rays(max_angle)) pixels.push_back(model.project_unchecked(ray));
  for (auto _ : state) {
    for (const Eigen::Vector2d& pixel : pixels) {
      Eigen::Vector3d ray;
      benchmark::DoNotOptimize(model.unproject(pixel, &ray));
      benchmark::DoNotOptimize(ray);
    }
  }
  state.SetItemsProcessed(state.iterations() * pixels.size());
}

constexpr double kFisheye = 95 * M_PI / 180;

void BM_Project_KannalaBrandt(benchmark::State& s) { project_all(s, kb(), kFisheye); }
void BM_Unproject_KannalaBrandt(benchmark::State& s) { unproject_all(s, kb(), kFisheye); }
void BM_Project_DoubleSphere(benchmark::State& s) { project_all(s, ds(), kFisheye); }
void BM_Unproject_DoubleSphere(benchmark::State& s) { unproject_all(s, ds(), kFisheye); }
void BM_Project_ExtendedUnified(benchmark::State& s) { project_all(s, eucm(), kFisheye); }
void BM_Unproject_ExtendedUnified(benchmark::State& s) { unproject_all(s, eucm(), kFisheye); }
void BM_Project_UnifiedRadtan(benchmark::State& s) { project_all(s, mei(), kFisheye); }
void BM_Unproject_UnifiedRadtan(benchmark::State& s) { unproject_all(s, mei(), kFisheye); }
void BM_Project_PinholeRadtan(benchmark::State& s) { project_all(s, pinhole(), M_PI / 4); }
void BM_Unproject_PinholeRadtan(benchmark::State& s) { unproject_all(s, pinhole(), M_PI / 4); }

void BM_Project_Ocam(benchmark::State& state) {
  const OcamModel model = lafida_cam0_camera();
  const std::vector<Eigen::Vector3d> points = rays(kFisheye);
  for (auto _ : state) {
    for (const Eigen::Vector3d& ray : points) {
      Eigen::Vector2d pixel = model.project_unchecked(ray);
      benchmark::DoNotOptimize(pixel);
    }
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}
void BM_Unproject_Ocam(benchmark::State& state) {
  const OcamModel model = lafida_cam0_camera();
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& ray : rays(kFisheye)) pixels.push_back(model.project_unchecked(ray));
  for (auto _ : state) {
    for (const Eigen::Vector2d& pixel : pixels) {
      Eigen::Vector3d ray = model.unproject(pixel);
      benchmark::DoNotOptimize(ray);
    }
  }
  state.SetItemsProcessed(state.iterations() * pixels.size());
}

BENCHMARK(BM_Project_KannalaBrandt);
BENCHMARK(BM_Unproject_KannalaBrandt);
BENCHMARK(BM_Project_DoubleSphere);
BENCHMARK(BM_Unproject_DoubleSphere);
BENCHMARK(BM_Project_ExtendedUnified);
BENCHMARK(BM_Unproject_ExtendedUnified);
BENCHMARK(BM_Project_UnifiedRadtan);
BENCHMARK(BM_Unproject_UnifiedRadtan);
BENCHMARK(BM_Project_PinholeRadtan);
BENCHMARK(BM_Unproject_PinholeRadtan);
BENCHMARK(BM_Project_Ocam);
BENCHMARK(BM_Unproject_Ocam);

}  // namespace

BENCHMARK_MAIN();
