// Loop closing's stages, one thread: detection of a keyframe in a map of 500 keyframes (a
// keyframe database of rendered block views, each keyframe covisible with its 5 predecessors),
// the Sim(3) solve between two reconstructions (RANSAC + per-face refinement, 200 matches,
// 30 % wrong), and the essential graph over 500 keyframes with one loop.
//   build/benchmarks/loop_closing_benchmark
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <random>

#include "cubemap/builtin_cameras.h"
#include "cubemap/cube_face.h"
#include "cubemap/similarity_estimation.h"
#include "cubemap_slam/loop/loop_correction.h"
#include "cubemap_slam/loop/loop_detector.h"
#include "cubemap_slam/optim/similarity_refinement.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/settings.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace {

using namespace cubemap_slam;

const Vocabulary& vocabulary() {
  static const Vocabulary v = read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY);
  return v;
}

/// Features of the block loop rendered at time t, through the rig and extractor of `run`.
std::shared_ptr<const FrameFeatures> block_features(double t) {
  static const synth::Scenario s = synth::make_scenario(synth::ScenarioKind::kBlockForward, 1);
  static const synth::FisheyeRenderer renderer(cubemap::lafida_cam0_camera());
  static const Settings settings;
  static const Rig rig = make_rig(settings, cubemap::lafida_cam0_camera());
  static const OrbExtractor extractor(rig, settings.orb);
  RigImages images;
  rig.render(renderer.render(
                 *s.scene, [&](double x) { return s.path->world_from_cam(x); }, t, 1.0f,
                 static_cast<uint64_t>(t * 1000)),
             images);
  return std::make_shared<const FrameFeatures>(extractor.extract(images));
}

/// 500 keyframes of 50 distinct views around the block, each sharing 20 points with each of
/// its 5 predecessors, all in the database.
struct LoopMap {
  Map map;
  KeyframeDatabase database{vocabulary()};
  LoopMap() {
    std::vector<std::shared_ptr<const FrameFeatures>> views;
    for (int i = 0; i < 50; ++i) views.push_back(block_features(1.2 * i));
    std::vector<KeyFrameId> ids;
    for (size_t k = 0; k < 500; ++k) {
      const auto& f = views[k % views.size()];
      ids.push_back(map.add_keyframe(k, 0.1 * k, cubemap::Rigid3d(), f));
      database.add_keyframe(ids.back(), *f);
      for (size_t j = 1; j <= 5 && j <= k; ++j) {
        for (size_t n = 0; n < 20; ++n) {
          const MapPointId p = map.add_map_point(Eigen::Vector3d(0, 0, 5), ids[k]);
          map.add_observation(p, ids[k], 20 * (j - 1) + n);
          map.add_observation(p, ids[k - j], 100 + 20 * (j - 1) + n);
        }
      }
      map.update_connections(ids.back());
    }
  }
};

void BM_LoopDetection500(benchmark::State& state) {
  cv::setNumThreads(1);
  static LoopMap loop_map;
  LoopDetector detector(loop_map.map, loop_map.database);
  KeyFrameId kf = 400;
  size_t candidates = 0, runs = 0;
  for (auto _ : state) {
    const LoopDetection d = detector.detect(kf, std::nullopt);
    candidates += d.database_candidates;
    ++runs;
    kf = kf + 1 < 500 ? kf + 1 : 400;
  }
  state.counters["database_candidates"] =
      static_cast<double>(candidates) / std::max<size_t>(runs, 1);
}
BENCHMARK(BM_LoopDetection500)->Unit(benchmark::kMillisecond);

void BM_Sim3Solve(benchmark::State& state) {
  const cubemap::FaceViews faces = cubemap::cube_face_views(cubemap::CubeGeometry(418));
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> depth(2.0, 12.0), unit(0.0, 1.0);
  const cubemap::Similarity3d truth(
      1.3, Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(1.0, 0.1, -0.5));
  const auto observe = [&](const Eigen::Vector3d& x, cubemap::BearingMeasurement* m,
                           FaceObservation* o) {
    *m = cubemap::measure_on_cube(x.normalized());
    o->face = faces[m->face];
    o->face.project(x, &o->pixel);
    o->pixel += 0.7 * Eigen::Vector2d(g(rng), g(rng));
    o->bearing = m->bearing = o->face.unproject(o->pixel);
  };
  std::vector<cubemap::PointPair> pairs;
  std::vector<SimilarityMatch> matches;
  for (int i = 0; i < 200; ++i) {
    cubemap::PointPair p;
    SimilarityMatch m;
    p.point1 = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * depth(rng);
    p.point2 = unit(rng) < 0.3 ? Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * depth(rng)
                               : truth * p.point1;
    observe(p.point1, &p.measurement1, &m.observation1);
    observe(p.point2, &p.measurement2, &m.observation2);
    m.point1 = p.point1;
    m.point2 = p.point2;
    pairs.push_back(p);
    matches.push_back(m);
  }
  cubemap::SimilarityOptions options;
  options.ransac.max_iterations = 300;
  options.ransac.confidence = 0.99;
  size_t inliers = 0;
  for (auto _ : state) {
    const cubemap::SimilarityResult r =
        cubemap::estimate_similarity(pairs, faces, faces, options, 20);
    std::vector<SimilarityMatch> kept;
    for (size_t i = 0; i < pairs.size(); ++i)
      if (r.inliers[i]) kept.push_back(matches[i]);
    const SimilarityRefinementResult refined = refine_similarity(r.cam2_from_cam1, kept);
    inliers = refined.num_inliers;
  }
  state.counters["inliers"] = static_cast<double>(inliers);
}
BENCHMARK(BM_Sim3Solve)->Unit(benchmark::kMillisecond);

void BM_EssentialGraph(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<KeyframeNode> nodes(n);
  std::map<KeyFrameId, cubemap::Rigid3d> measured;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    nodes[i].id = i;
    nodes[i].cam_from_world = cubemap::Rigid3d(
        Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY())),
        Eigen::Vector3d(20 * std::cos(a), 0, 20 * std::sin(a)) * (1 + 0.1 * i / n));
    if (i > 0) nodes[i].parent = i - 1;
    for (int j = 1; j <= 4 && j <= i; ++j) {
      nodes[i].covisibility[i - j] = 150;
      nodes[i - j].covisibility[i] = 150;
    }
    measured[i] = nodes[i].cam_from_world;
  }
  // The last keyframe corrected by the loop towards the first.
  std::map<KeyFrameId, cubemap::Similarity3d> start = {
      {n - 1, cubemap::Similarity3d(1.1, nodes[0].cam_from_world.rotation,
                                    nodes[0].cam_from_world.translation)}};
  for (auto _ : state) {
    EssentialGraph eg =
        build_essential_graph(nodes, start, measured, {{0, KeyFrameId(n - 1)}}, 0, 100);
    const PoseGraphResult r = optimize_pose_graph(eg.graph);
    benchmark::DoNotOptimize(r.final_cost);
    state.counters["edges"] = static_cast<double>(eg.graph.edges.size());
  }
}
BENCHMARK(BM_EssentialGraph)->Arg(100)->Arg(500)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
