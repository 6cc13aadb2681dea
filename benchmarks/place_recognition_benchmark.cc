// Place recognition at 754 x 480 (built-in Lafida cam0, 2000 features on the cube faces) with
// the default vocabulary: the BoW transform of a frame, a keyframe's entry into the database
// (what local mapping pays), a database query over 200 keyframes, and one relocalization
// attempt of a frame in a map built from a rendered room walk. One thread.
//   build/benchmarks/place_recognition_benchmark
#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include <memory>
#include <opencv2/core.hpp>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/slam_system.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"
#include "cubemap_slam/tracking/relocalization.h"

namespace {

using namespace cubemap_slam;

const Vocabulary& vocabulary() {
  static const Vocabulary v = read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY);
  return v;
}

cv::Mat render_room(double t) {
  static const synth::Scenario s = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
  static const synth::FisheyeRenderer renderer(cubemap::lafida_cam0_camera());
  return renderer.render(
      *s.scene, [&](double x) { return s.path->world_from_cam(x); }, t, 1.0f,
      static_cast<uint64_t>(t * 1000));
}

/// Features of rendered room frames at times t, through the rig and extractor of `run`.
std::shared_ptr<const FrameFeatures> features_at(double t) {
  static const Settings settings;
  static const Rig rig = make_rig(settings, cubemap::lafida_cam0_camera());
  static const OrbExtractor extractor(rig, settings.orb);
  RigImages images;
  rig.render(render_room(t), images);
  return std::make_shared<const FrameFeatures>(extractor.extract(images));
}

void BM_BowTransform(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto features = features_at(1.0);
  for (auto _ : state) {
    const KeyframeWords words = words_of(vocabulary(), *features);
    benchmark::DoNotOptimize(words.bow.entries.data());
  }
  state.counters["features"] = static_cast<double>(features->size());
}
BENCHMARK(BM_BowTransform)->Unit(benchmark::kMillisecond);

/// A database of `n` keyframes from 20 distinct rendered views around the room.
struct FilledDatabase {
  Map map;
  std::unique_ptr<KeyframeDatabase> database;
  std::vector<std::shared_ptr<const FrameFeatures>> views;
  explicit FilledDatabase(size_t n) : database(std::make_unique<KeyframeDatabase>(vocabulary())) {
    for (int i = 0; i < 20; ++i) views.push_back(features_at(i * 1.0));
    for (size_t k = 0; k < n; ++k) {
      const auto& f = views[k % views.size()];
      const KeyFrameId kf = map.add_keyframe(k, k * 0.1, cubemap::Rigid3d(), f);
      database->add_keyframe(kf, *f);
    }
  }
};

void BM_DatabaseInsertKeyframe(benchmark::State& state) {
  cv::setNumThreads(1);
  FilledDatabase filled(200);
  KeyFrameId next = 1000;
  for (auto _ : state) {
    filled.database->add_keyframe(next, *filled.views[next % filled.views.size()]);
    state.PauseTiming();
    filled.database->erase(next++);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_DatabaseInsertKeyframe)->Unit(benchmark::kMillisecond);

void BM_DatabaseQuery(benchmark::State& state) {
  cv::setNumThreads(1);
  FilledDatabase filled(static_cast<size_t>(state.range(0)));
  const KeyframeWords query = words_of(vocabulary(), *features_at(3.3));
  size_t found = 0;
  for (auto _ : state) {
    found = filled.database->relocalization_candidates(query.bow, filled.map).size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["candidates"] = static_cast<double>(found);
}
BENCHMARK(BM_DatabaseQuery)->Arg(200)->Unit(benchmark::kMillisecond);

/// A map of 5 s of the room walk (synchronous mapping).
const SlamSystem& room_map() {
  static std::unique_ptr<SlamSystem> system = [] {
    FLAGS_minloglevel = google::GLOG_ERROR;  // Ceres' rejected steps in BA: routine
    Settings settings;
    SystemOptions options = system_options(settings, false);
    options.vocabulary = std::make_shared<const Vocabulary>(vocabulary());
    auto s = std::make_unique<SlamSystem>(cubemap::lafida_cam0_camera(), settings, options);
    for (int i = 0; i < 150; ++i) s->process(render_room(i / 30.0), i, i / 30.0);
    s->finish();
    return s;
  }();
  return *system;
}

/// Relocalization of a frame from 1.5 s into the walk (range 0), or of a frame of another
/// scene, which fails after trying every candidate (range 1).
void BM_RelocalizationAttempt(benchmark::State& state) {
  cv::setNumThreads(1);
  const SlamSystem* system = &room_map();
  std::shared_ptr<const FrameFeatures> features = features_at(1.55);
  if (state.range(0) == 1) {
    const synth::Scenario other = synth::make_scenario(synth::ScenarioKind::kBlockForward, 8);
    RigImages images;
    system->rig().render(
        synth::FisheyeRenderer(cubemap::lafida_cam0_camera())
            .render(
                *other.scene, [&](double x) { return other.path->world_from_cam(x); }, 3.0, 1.0f,
                5),
        images);
    features = std::make_shared<const FrameFeatures>(OrbExtractor(system->rig()).extract(images));
  }
  const Relocalizer relocalizer(system->map(), *system->database(), system->rig(), FeatureNoise{},
                                PoseOptimizationOptions{});
  RelocalizationResult r;
  for (auto _ : state) {
    Frame frame(0, 0.0, features);
    r = relocalizer.relocalize(frame, 1);
    benchmark::DoNotOptimize(frame.cam_from_world);
  }
  state.counters["success"] = r.success;
  state.counters["inliers"] = static_cast<double>(r.inliers);
  state.counters["keyframes"] = static_cast<double>(system->map().num_keyframes());
}
BENCHMARK(BM_RelocalizationAttempt)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
