// Local bundle adjustment at the size local mapping solves, one thread: 21 free keyframes and
// 30 fixed ones along a 10 m walk through a field of points all around the camera (every cube
// face), each point seen by the 4-12 consecutive keyframes nearest it, 1 px noise and 5 % of
// the observations wrong by 10-40 px. The free poses start 0.5 degrees and 3 cm off, the points
// 5 cm off. Counters: iterations, and the free poses' mean rotation (deg) and centre (mm) error
// after the solve, so that a faster solve that lands elsewhere shows.
//   build/benchmarks/bundle_adjustment_benchmark
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "cubemap/cube_face.h"
#include "cubemap/rigid3.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/optim/bundle_adjustment.h"

namespace {

using namespace cubemap_slam;

constexpr int kFixed = 30, kFree = 21, kPoints = 4000;

struct LocalBundle {
  BundleProblem truth, start;
};

cubemap::Rigid3d perturbed(const cubemap::Rigid3d& pose, double angle, double shift,
                           std::mt19937& rng) {
  std::normal_distribution<double> normal;
  const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  const Eigen::Vector3d centre =
      pose.inverse().translation +
      shift * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  const Eigen::Quaterniond rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)) * pose.rotation;
  return cubemap::Rigid3d(rotation, -(rotation * centre));
}

const LocalBundle& local_bundle() {
  static const LocalBundle bundle = [] {
    LocalBundle b;
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const cubemap::CubeGeometry cube(418);
    const int poses = kFixed + kFree;
    const double step = 0.2;  // m between keyframes
    for (int k = 0; k < poses; ++k) {
      const double yaw = 0.01 * k;
      const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()));
      const Eigen::Vector3d centre(step * k, 0.05 * std::sin(0.3 * k), 0.0);
      b.truth.poses.push_back(
          cubemap::Rigid3d(world_from_cam.conjugate(), -(world_from_cam.conjugate() * centre)));
      b.truth.pose_fixed.push_back(k < kFixed);
    }
    for (int j = 0; j < kPoints; ++j) {
      // A point beside the walk, 2-12 m from it in any direction.
      const double along = step * poses * unit(rng);
      const Eigen::Vector3d direction =
          Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const Eigen::Vector3d point =
          Eigen::Vector3d(along, 0.0, 0.0) + (2.0 + 10.0 * unit(rng)) * direction;
      const int seen_by = 4 + static_cast<int>(9 * unit(rng));
      const int nearest = std::clamp(static_cast<int>(along / step), 0, poses - 1);
      const int first = std::clamp(nearest - seen_by / 2, 0, poses - seen_by);
      const int index = static_cast<int>(b.truth.points.size());
      b.truth.points.push_back(point);
      for (int k = first; k < first + seen_by; ++k) {
        cubemap::FacePoint fp = cube.to_face((b.truth.poses[k] * point).normalized());
        const bool wrong = unit(rng) < 0.05;
        const double noise = wrong ? 10.0 + 30.0 * unit(rng) : 1.0;
        fp.pixel += noise * Eigen::Vector2d(normal(rng), normal(rng)).normalized() *
                    (wrong ? 1.0 : std::abs(normal(rng)));
        FaceObservation o;
        o.face = cube.face_view(fp.face);
        o.pixel = fp.pixel;
        o.bearing = cube.to_bearing(fp);
        o.sigma_px = 1.0;
        b.truth.observations.push_back({k, index, o, std::nullopt});
      }
    }
    b.start = b.truth;
    for (int k = kFixed; k < poses; ++k)
      b.start.poses[k] = perturbed(b.truth.poses[k], 0.5 * M_PI / 180.0, 0.03, rng);
    for (Eigen::Vector3d& p : b.start.points)
      p += 0.05 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    return b;
  }();
  return bundle;
}

void BM_LocalBundleAdjustment(benchmark::State& state) {
  const LocalBundle& bundle = local_bundle();
  const BundleOptions options = LocalMappingOptions().bundle;
  BundleResult result;
  BundleProblem problem;
  for (auto _ : state) {
    state.PauseTiming();
    problem = bundle.start;
    state.ResumeTiming();
    result = bundle_adjust(problem, options);
    benchmark::DoNotOptimize(result);
  }
  double angle = 0.0, centre = 0.0;
  for (int k = kFixed; k < kFixed + kFree; ++k) {
    angle +=
        cubemap::rotation_angle_between(problem.poses[k].rotation, bundle.truth.poses[k].rotation);
    centre += (problem.poses[k].inverse().translation - bundle.truth.poses[k].inverse().translation)
                  .norm();
  }
  state.counters["iterations"] = result.iterations;
  state.counters["rotation_error_deg"] = angle / kFree * 180.0 / M_PI;
  state.counters["centre_error_mm"] = 1e3 * centre / kFree;
  state.counters["observations"] = static_cast<double>(bundle.start.observations.size());
}
BENCHMARK(BM_LocalBundleAdjustment)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
