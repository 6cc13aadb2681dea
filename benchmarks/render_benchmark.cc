// Synthetic fisheye rendering speed: frames per second at 754 x 480 (the built-in Lafida cam0
// camera, 2 x 2 supersampling) with all cores, per scenario.
//   build/benchmarks/render_benchmark
#include <benchmark/benchmark.h>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace {

using namespace cubemap_slam::synth;

void BM_RenderFrame(benchmark::State& state) {
  const auto kind = static_cast<ScenarioKind>(state.range(0));
  const Scenario scenario = make_scenario(kind, 1);
  const FisheyeRenderer renderer(cubemap::lafida_cam0_camera());
  const auto pose = [&](double t) { return scenario.path->world_from_cam(t); };
  double t = 0.0;
  for (auto _ : state) {
    const cv::Mat frame = renderer.render(*scenario.scene, pose, t, 1.0f, 1);
    benchmark::DoNotOptimize(frame.data);
    t += 1.0 / 30;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::string(scenario_name(kind)) + ", " +
                 std::to_string(scenario.scene->quads.size()) + " quads, items/s = frames/s");
}
BENCHMARK(BM_RenderFrame)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
