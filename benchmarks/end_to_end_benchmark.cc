// The whole system on a rendered 300-frame sequence (the room scenario at 30 frames/s, the
// built-in 754 x 480 Lafida camera, 2000 features, mapping and loop-closing threads on), run
// in process the way `cubemap_slam run` runs it: decoding stands aside (frames are rendered
// beforehand), remap + features of the next frames on a worker while this thread tracks.
// Reports per frame: median and p95 wall time, CPU time of the whole process, the stage
// split, mapping's median time per keyframe and the longest tracking step. The peer proxy in
// the same run: OpenCV's ORB, 2000 features, 8 levels, on the raw fisheye frames (what
// ORB-SLAM and stella_vslam extract on).
//   build/benchmarks/end_to_end_benchmark [--frames N]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <string>
#include <vector>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/lap_timer.h"
#include "cubemap_slam/ordered_prefetcher.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/settings.h"
#include "cubemap_slam/slam_system.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace {

using namespace cubemap_slam;

int g_frames = 300;  ///< --frames N
constexpr double kFps = 30.0;

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> images = [] {
    const synth::Scenario s = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
    const synth::FisheyeRenderer renderer(cubemap::lafida_cam0_camera());
    std::vector<cv::Mat> out;
    for (int i = 0; i < g_frames; ++i) {
      out.push_back(renderer.render(
          *s.scene, [&](double t) { return s.path->world_from_cam(t); }, i / kFps, 1.0f,
          static_cast<uint64_t>(i)));
    }
    return out;
  }();
  return images;
}

Trajectory groundtruth() {
  const synth::Scenario s = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
  Trajectory poses;
  for (int i = 0; i < g_frames; ++i) poses.push_back({i / kFps, s.path->world_from_cam(i / kFps)});
  return poses;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double percentile95(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[(v.size() - 1) * 95 / 100];
}

void BM_EndToEnd(benchmark::State& state) {
  const std::vector<cv::Mat>& images = frames();
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  const Settings settings;
  SystemOptions options = system_options(settings, true);
  options.vocabulary =
      std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY));
  std::vector<double> wall, remap, features, tracking;
  double ate_percent = 0.0;
  double cpu = 0.0, longest_tracking = 0.0, keyframe_ms = 0.0, keyframe_cpu_ms = 0.0;
  size_t tracked = 0;
  for (auto _ : state) {
    SlamSystem system(camera, settings, options);
    OrderedPrefetcher<PreparedFrame> prepared(
        images.size(), [&](size_t i) { return system.prepare(images[i]); }, 2);
    const double cpu_start = process_cpu_seconds();
    auto previous = std::chrono::steady_clock::now();
    for (size_t i = 0; i < images.size(); ++i) {
      const FrameReport report = system.track(*prepared.next(), i, i / kFps);
      const auto now = std::chrono::steady_clock::now();
      wall.push_back(std::chrono::duration<double, std::milli>(now - previous).count());
      previous = now;
      remap.push_back(1e3 * report.timing.remap);
      features.push_back(1e3 * report.timing.features);
      tracking.push_back(1e3 * report.timing.tracking);
      longest_tracking = std::max(longest_tracking, 1e3 * report.timing.tracking);
      tracked += report.tracked.state == TrackingState::kOk;
      for (const TrackedFrame& earlier : report.tracked.earlier)
        tracked += earlier.state == TrackingState::kOk;  // frames placed by the initialization
    }
    cpu = process_cpu_seconds() - cpu_start;
    system.finish();
    std::vector<double> per_keyframe = system.mapping_stats().keyframe_seconds;
    for (double& k : per_keyframe) k *= 1e3;
    keyframe_ms = median(per_keyframe);
    ate_percent = evaluate_trajectory(system.trajectory(), groundtruth()).ate_rmse_percent_of_path;
    std::vector<double> per_keyframe_cpu = system.mapping_stats().keyframe_cpu_seconds;
    for (double& k : per_keyframe_cpu) k *= 1e3;
    keyframe_cpu_ms = median(per_keyframe_cpu);
  }
  state.counters["median_ms"] = median(wall);
  state.counters["p95_ms"] = percentile95(wall);
  state.counters["cpu_ms_per_frame"] = 1e3 * cpu / images.size();
  state.counters["remap_ms"] = median(remap);
  state.counters["features_ms"] = median(features);
  state.counters["tracking_ms"] = median(tracking);
  state.counters["max_tracking_ms"] = longest_tracking;
  state.counters["keyframe_ms"] = keyframe_ms;
  state.counters["keyframe_cpu_ms"] = keyframe_cpu_ms;
  state.counters["tracked_percent"] = 100.0 * tracked / images.size();
  state.counters["ate_percent"] = ate_percent;
  state.SetLabel("room, " + std::to_string(g_frames) +
                 " frames, 754x480, 2000 features, mapping + loop closing threads");
}
BENCHMARK(BM_EndToEnd)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_PeerProxyOrbOnFisheye(benchmark::State& state) {
  const std::vector<cv::Mat>& images = frames();
  const cv::Ptr<cv::ORB> orb = cv::ORB::create(2000, 1.2f, 8);
  std::vector<double> per_frame;
  for (auto _ : state) {
    for (const cv::Mat& image : images) {
      std::vector<cv::KeyPoint> keypoints;
      cv::Mat descriptors;
      const auto start = std::chrono::steady_clock::now();
      orb->detectAndCompute(image, cv::noArray(), keypoints, descriptors);
      per_frame.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
    }
  }
  state.counters["median_ms"] = median(per_frame);
  state.counters["p95_ms"] = percentile95(per_frame);
  state.SetLabel("OpenCV ORB, 2000 features, on the 754x480 fisheye frames");
}
BENCHMARK(BM_PeerProxyOrbOnFisheye)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

// --frames N (our own option, taken out before Google Benchmark reads the rest): the length of
// the rendered sequence, 2 to 1200 frames.
int main(int argc, char** argv) {
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool joined = arg.rfind("--frames=", 0) == 0;
    if (arg != "--frames" && !joined) {
      rest.push_back(argv[i]);
      continue;
    }
    if (!joined && i + 1 == argc) {
      std::cerr << "end_to_end_benchmark: --frames needs a number\n";
      return 2;
    }
    const std::string value = joined ? arg.substr(9) : argv[++i];
    char* end = nullptr;
    const long n = std::strtol(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || n < 2 || n > 1200) {
      std::cerr << "end_to_end_benchmark: --frames " << value << ": expected 2 to 1200 frames\n";
      return 2;
    }
    g_frames = static_cast<int>(n);
  }
  int rest_count = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_count, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
