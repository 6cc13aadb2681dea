// Two-view geometry on bearings: speed of each inlier metric, essential RANSAC with each
// metric against OpenGV's own CentralRelativePoseSacProblem, and (with --report) the
// accuracy table of docs/two_view_metrics.md.
//   build/benchmarks/two_view_benchmark            Google Benchmark timings
//   build/benchmarks/two_view_benchmark --report   precision / recall / pose error table
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <opengv/relative_pose/CentralRelativeAdapter.hpp>
#include <opengv/sac/Ransac.hpp>
#include <opengv/sac_problems/relative_pose/CentralRelativePoseSacProblem.hpp>
#include <random>

#include "cubemap/essential_estimation.h"
#include "cubemap/pose_recovery.h"
#include "two_view_data.h"

namespace {

using namespace cubemap;
using cubemap_bench::make_scene;
using cubemap_bench::Scene;

constexpr double kRansacConfidence = 0.99;

const std::array<InlierMetricKind, 5> kMetrics = {
    InlierMetricKind::kSinTheta, InlierMetricKind::kPixelDistance, InlierMetricKind::kConstantAngle,
    InlierMetricKind::kReprojectionAngle, InlierMetricKind::kAlgebraic};

const FaceViews& faces() {
  static const FaceViews views = cube_face_views(CubeGeometry(cubemap_bench::kFaceSize));
  return views;
}

// Benchmark names: the metric (sin_theta, ...) and sizes in words, not argument indices.
std::string case_name(InlierMetricKind kind) {
  std::string name(metric_name(kind));
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

void BM_MetricErrors(benchmark::State& state, InlierMetricKind kind) {
  const auto metric = make_inlier_metric(kind, faces());
  const Scene scene = make_scene(2000, 0.3, 1);
  const EpipolarModel model = epipolar_model_from_pose(scene.cam2_from_cam1);
  for (auto _ : state) {
    double sum = 0.0;
    for (const auto& c : scene.correspondences) {
      const EpipolarErrors e = metric->errors(model, c);
      sum += e.view1 + e.view2;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * scene.correspondences.size());
  state.SetLabel("2000 correspondences, 30 % outliers (items/s = correspondences/s)");
}

void BM_EssentialRansac(benchmark::State& state, InlierMetricKind kind, int size, int outliers,
                        bool refine) {
  const auto metric = make_inlier_metric(kind, faces());
  const Scene scene = make_scene(size, outliers / 100.0, 2);
  EssentialRansacOptions options;
  options.ransac.confidence = kRansacConfidence;
  options.refine = refine;
  int iterations = 0;
  for (auto _ : state) {
    const EssentialResult result = estimate_essential(scene.correspondences, *metric, options);
    iterations = result.stats.iterations;
    benchmark::DoNotOptimize(result.model.essential.data());
  }
  state.counters["ransac_iterations"] = iterations;
}

// OpenGV's own pipeline on the same data: Nister five-point, its 1 - cos threshold with the
// same angle (th / f at a face centre), same confidence.
void BM_OpenGvSacProblem(benchmark::State& state, int size, int outliers) {
  using opengv::sac_problems::relative_pose::CentralRelativePoseSacProblem;
  const Scene scene = make_scene(size, outliers / 100.0, 2);
  opengv::bearingVectors_t first, second;
  for (const auto& c : scene.correspondences) {
    first.push_back(c.view1.bearing);
    second.push_back(c.view2.bearing);
  }
  opengv::relative_pose::CentralRelativeAdapter adapter(first, second);
  const double angle =
      std::atan(InlierThreshold{}.threshold_px(0) / (cubemap_bench::kFaceSize / 2.0));
  int iterations = 0;
  for (auto _ : state) {
    opengv::sac::Ransac<CentralRelativePoseSacProblem> ransac;
    ransac.sac_model_ = std::make_shared<CentralRelativePoseSacProblem>(
        adapter, CentralRelativePoseSacProblem::NISTER, false);
    ransac.threshold_ = 1.0 - std::cos(angle);
    ransac.max_iterations_ = 10000;
    ransac.probability_ = kRansacConfidence;
    ransac.computeModel();
    iterations = ransac.iterations_;
    benchmark::DoNotOptimize(ransac.model_coefficients_.data());
  }
  state.counters["ransac_iterations"] = iterations;
  state.SetLabel("Nister five-point, no refinement");
}

// BM_MetricErrors/<metric>; BM_EssentialRansac/<metric>/n:<correspondences>/outliers:<%>/
// refined|unrefined; BM_OpenGvSacProblem/n:<correspondences>/outliers:<%>.
void register_benchmarks() {
  for (InlierMetricKind kind : kMetrics)
    benchmark::RegisterBenchmark(("BM_MetricErrors/" + case_name(kind)).c_str(), BM_MetricErrors,
                                 kind);
  for (int n : {500, 2000}) {
    for (int outliers : {10, 50}) {
      const std::string sizes = "/n:" + std::to_string(n) + "/outliers:" + std::to_string(outliers);
      for (InlierMetricKind kind : kMetrics) {
        for (bool refine : {true, false}) {
          if (!refine && kind != InlierMetricKind::kSinTheta) continue;
          benchmark::RegisterBenchmark(("BM_EssentialRansac/" + case_name(kind) + sizes +
                                        (refine ? "/refined" : "/unrefined"))
                                           .c_str(),
                                       BM_EssentialRansac, kind, n, outliers, refine)
              ->Unit(benchmark::kMillisecond);
        }
      }
      benchmark::RegisterBenchmark(("BM_OpenGvSacProblem" + sizes).c_str(), BM_OpenGvSacProblem, n,
                                   outliers)
          ->Unit(benchmark::kMillisecond);
    }
  }
}

// --report: per metric and outlier rate, over random motions: precision and recall of the
// inlier decision of the final model, and the recovered pose's errors.
int run_report(int trials) {
  std::printf(
      "| outliers | metric | precision | recall | rotation error (deg, median / max) | "
      "translation error (deg, median / max) | failures |\n|---|---|---|---|---|---|---|\n");
  for (double outlier_ratio : {0.1, 0.3, 0.5}) {
    for (InlierMetricKind kind : kMetrics) {
      const auto metric = make_inlier_metric(kind, faces());
      double tp = 0, fp = 0, positives = 0;
      std::vector<double> rotation_errors, translation_errors;
      int failures = 0;
      for (int trial = 0; trial < trials; ++trial) {
        const Scene scene = make_scene(500, outlier_ratio, 100 + trial);
        EssentialRansacOptions options;
        options.ransac.seed = trial;
        const EssentialResult result = estimate_essential(scene.correspondences, *metric, options);
        for (size_t i = 0; i < scene.is_inlier.size(); ++i) {
          positives += scene.is_inlier[i];
          tp += result.inliers[i] && scene.is_inlier[i];
          fp += result.inliers[i] && !scene.is_inlier[i];
        }
        const PoseRecoveryResult pose =
            recover_pose(result.model.essential, scene.correspondences, result.inliers, faces());
        if (!result.success || !pose.success()) {
          ++failures;
          continue;
        }
        rotation_errors.push_back(
            rotation_angle_between(pose.cam2_from_cam1.rotation, scene.cam2_from_cam1.rotation) *
            180.0 / M_PI);
        translation_errors.push_back(
            angle_between(pose.cam2_from_cam1.translation, scene.cam2_from_cam1.translation) *
            180.0 / M_PI);
      }
      auto median_max = [](std::vector<double> v) {
        if (v.empty()) return std::string("-");
        std::sort(v.begin(), v.end());
        char text[64];
        std::snprintf(text, sizeof(text), "%.3f / %.3f", v[v.size() / 2], v.back());
        return std::string(text);
      };
      std::printf("| %.0f %% | %s | %.3f | %.3f | %s | %s | %d / %d |\n", outlier_ratio * 100,
                  std::string(metric_name(kind)).c_str(), tp / std::max(1.0, tp + fp),
                  tp / std::max(1.0, positives), median_max(rotation_errors).c_str(),
                  median_max(translation_errors).c_str(), failures, trials);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--report") == 0) {
      const int trials = i + 1 < argc ? std::max(1, std::atoi(argv[i + 1])) : 30;
      return run_report(trials);
    }
  }
  register_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
