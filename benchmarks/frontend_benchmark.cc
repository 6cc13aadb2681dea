// Per-frame front end at 754 x 480 (built-in Lafida cam0): remap into the cube faces and ORB on
// them (2000 features), for the lens-matched face size (418) and the paper's 650; and the peer
// proxy, OpenCV's ORB with 2000 features on the raw fisheye frame (what ORB-SLAM and
// stella_vslam extract on). "threads:1" runs on one thread, "threads:2" on OpenCV's two.
//   build/benchmarks/frontend_benchmark
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/settings.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace {

using namespace cubemap_slam;

const cv::Mat& frame() {
  static const cv::Mat image = [] {
    const synth::Scenario s = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
    return synth::FisheyeRenderer(cubemap::lafida_cam0_camera())
        .render(
            *s.scene, [&](double t) { return s.path->world_from_cam(t); }, 1.0, 1.0f, 1);
  }();
  return image;
}

int face_size(int which) {
  return which == 0 ? face_size_for_camera(cubemap::lafida_cam0_camera()) : 650;
}

void BM_RemapToRig(benchmark::State& state) {
  cv::setNumThreads(1);
  const Rig rig =
      Rig::cube(cubemap::lafida_cam0_camera(), face_size(static_cast<int>(state.range(0))), 32);
  const cv::Mat& fisheye = frame();  // rendered once, outside the timing
  RigImages images;
  for (auto _ : state) {
    rig.render(fisheye, images);
    benchmark::DoNotOptimize(images.faces[0].data);
  }
  state.SetLabel("faces " + std::to_string(face_size(static_cast<int>(state.range(0)))) +
                 " px, margin 32");
}
BENCHMARK(BM_RemapToRig)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_OrbOnFaces(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(1));
  cv::setNumThreads(threads);
  const Rig rig =
      Rig::cube(cubemap::lafida_cam0_camera(), face_size(static_cast<int>(state.range(0))), 32);
  const OrbExtractor extractor(rig);
  RigImages images;
  rig.render(frame(), images);
  size_t count = 0;
  for (auto _ : state) {
    const FrameFeatures features = extractor.extract(images);
    count = features.size();
    benchmark::DoNotOptimize(features.descriptors().data);
  }
  state.counters["features"] = static_cast<double>(count);
  state.SetLabel("faces " + std::to_string(face_size(static_cast<int>(state.range(0)))) +
                 " px, 2000 requested, threads " + std::to_string(threads));
}
BENCHMARK(BM_OrbOnFaces)
    ->ArgNames({"face", "threads"})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond);

// The peer proxy: OpenCV's ORB, 2000 features, 8 levels, on the whole fisheye frame.
void BM_PeerProxyOrbOnFisheye(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  cv::setNumThreads(threads);
  const cv::Ptr<cv::ORB> orb = cv::ORB::create(2000, 1.2f, 8);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  for (auto _ : state) {
    orb->detectAndCompute(frame(), cv::noArray(), keypoints, descriptors);
    benchmark::DoNotOptimize(descriptors.data);
  }
  state.counters["features"] = static_cast<double>(keypoints.size());
  state.SetLabel("754 x 480 fisheye, threads " + std::to_string(threads));
}
BENCHMARK(BM_PeerProxyOrbOnFisheye)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
