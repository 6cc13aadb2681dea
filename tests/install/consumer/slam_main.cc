// A project outside the tree, linked against the installed cubemap::slam: 30 rendered frames
// of the room through the whole system, with the installed vocabulary.
#include <cubemap/builtin_cameras.h>
#include <cubemap_slam/place/vocabulary_io.h>
#include <cubemap_slam/slam_system.h>
#include <cubemap_slam/synth/fisheye_renderer.h>
#include <cubemap_slam/synth/scenarios.h>

#include <cstdio>
#include <memory>

int main() {
  using namespace cubemap_slam;
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  const synth::Scenario scenario = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
  synth::RenderOptions render_options;
  render_options.supersampling = 1;
  const synth::FisheyeRenderer renderer(camera, render_options);
  Settings settings;
  SystemOptions options = system_options(settings, /*mapping_thread=*/false);
  options.vocabulary = std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_VOCABULARY));
  SlamSystem system(camera, settings, options);
  constexpr int kFrames = 30;
  for (int i = 0; i < kFrames; ++i) {
    const double t = i / 30.0;
    const auto path = scenario.path;
    const cv::Mat image = renderer.render(
        *scenario.scene, [&](double x) { return path->world_from_cam(x); }, t, 1.0f, 100 + i);
    system.process(image, static_cast<uint64_t>(i), t);
  }
  system.finish();
  const size_t tracked = system.trajectory().size();
  std::printf("cubemap::slam: %zu of %d frames tracked, %zu keyframes, vocabulary of %zu words\n",
              tracked, kFrames, system.map().num_keyframes(), options.vocabulary->num_words());
  return tracked >= kFrames - 5 && options.vocabulary->num_words() > 1000 ? 0 : 1;
}
