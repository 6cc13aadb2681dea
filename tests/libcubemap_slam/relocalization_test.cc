// Relocalization end to end: rendered room walks with a jump, a covered lens and frames of
// another scene, through the whole system with the default vocabulary (synchronous mapping:
// deterministic). The cases: (a) a gap after which the camera reappears at a mapped
// place, (b) a covered lens, (c) a kidnap into another scene that must never relocalize.
#include <glog/logging.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <tuple>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/slam_system.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"
#include "test_support/sanitizers.h"

namespace cubemap_slam {
namespace {

constexpr double kFps = 30.0;

// Ceres warns of every rejected step (a point behind a face on a trial step): not news here.
const bool kQuietSolver = [] {
  FLAGS_minloglevel = google::GLOG_ERROR;
  return true;
}();

/// What frame i of a test sequence shows.
struct Shot {
  enum Kind { kScene, kCovered, kElsewhere } kind = kScene;
  double path_time = 0.0;  ///< along the room's path (or the other scene's)
};

struct Sequence {
  std::vector<uint64_t> indices;  ///< frame numbers; a gap leaves numbers and time out
  std::vector<double> times;
  std::vector<cv::Mat> images;
  Trajectory groundtruth;  ///< frames of the room only
};

Sequence render(const std::vector<std::pair<uint64_t, Shot>>& shots) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  static const synth::Scenario room = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
  static const synth::Scenario other = synth::make_scenario(synth::ScenarioKind::kBlockForward, 8);
  synth::RenderOptions options;
  options.supersampling = 1;  // one ray per pixel: a quarter of the rendering time
  const synth::FisheyeRenderer renderer(camera, options);
  // Frames already rendered in this process (the cases share many with the uninterrupted
  // walk, and ctest runs a fixture's cases in one process): a frame is its shot and number.
  static std::map<std::tuple<int, uint64_t, double>, cv::Mat> rendered;
  Sequence s;
  for (const auto& [index, shot] : shots) {
    const double t = index / kFps;
    cv::Mat& image = rendered[{shot.kind, index, shot.path_time}];
    if (image.empty() && shot.kind == Shot::kCovered) {
      image = synth::covered_lens_frame(camera, 2.0, 2000 + index);
    } else if (image.empty()) {
      const synth::Scenario& scene = shot.kind == Shot::kScene ? room : other;
      const double shift = t - shot.path_time;
      const auto path = scene.path;
      image = renderer.render(
          *scene.scene, [&](double x) { return path->world_from_cam(x - shift); }, t, 1.0f,
          2000 + index);
    }
    s.indices.push_back(index);
    s.times.push_back(t);
    s.images.push_back(image);
    if (shot.kind != Shot::kElsewhere)
      s.groundtruth.push_back({t, room.path->world_from_cam(shot.path_time)});
  }
  return s;
}

struct RunResult {
  Trajectory estimate;
  TrajectoryEvaluation evaluation;
  std::vector<TrackingEvent> events;
  /// Relocalizations confirmed whose pose place recognition found (the keyframe database
  /// and the relocalizer), not reference-keyframe matching from the last pose.
  size_t by_place_recognition = 0;
  LoopClosingStats loop_closing;
  size_t maps = 0;  ///< of the atlas at the end
};

RunResult run(const Sequence& s, bool mapping_thread = false) {
  static const auto vocabulary =
      std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY));
  Settings settings;
  SystemOptions options = system_options(settings, mapping_thread);
  options.vocabulary = vocabulary;
  SlamSystem system(cubemap::lafida_cam0_camera(), settings, options);
  RunResult r;
  for (size_t i = 0; i < s.images.size(); ++i) {
    const FrameReport report = system.process(s.images[i], s.indices[i], s.times[i]);
    r.events.push_back(report.tracked.event);
    const auto& relocalization = report.tracked.relocalization;
    r.by_place_recognition += report.tracked.event == TrackingEvent::kRelocalized &&
                              relocalization && relocalization->success;
    if (report.tracked.event != TrackingEvent::kNone)
      std::cout << "frame " << s.indices[i] << ": " << event_name(report.tracked.event) << " "
                << report.tracked.note << "\n";
  }
  system.finish();
  r.loop_closing = system.loop_closing_stats();
  r.maps = system.maps().size();
  r.estimate = system.trajectory();
  r.evaluation = evaluate_trajectory(r.estimate, s.groundtruth);
  std::cout << "tracked " << r.estimate.size() << " of " << s.images.size() << ", ATE "
            << r.evaluation.ate_rmse << " m (" << r.evaluation.ate_rmse_percent_of_path << " % of "
            << r.evaluation.path_length << " m)\n";
  return r;
}

/// The first tracked frame at or after time t, as a frame number (or -1).
long first_tracked_from(const Trajectory& estimate, double t) {
  for (const StampedPose& p : estimate)
    if (p.timestamp >= t - 1e-9) return static_cast<long>(std::lround(p.timestamp * kFps));
  return -1;
}

/// ATE RMSE (m) of the estimate's poses before time t.
double ate_before(const Trajectory& estimate, const Trajectory& groundtruth, double t) {
  Trajectory part;
  for (const StampedPose& p : estimate)
    if (p.timestamp < t - 1e-9) part.push_back(p);
  return evaluate_trajectory(part, groundtruth).ate_rmse;
}

size_t tracked_within(const Trajectory& estimate, double from, double to) {
  size_t n = 0;
  for (const StampedPose& p : estimate) n += p.timestamp >= from - 1e-9 && p.timestamp < to - 1e-9;
  return n;
}

std::vector<std::pair<uint64_t, Shot>> walk(uint64_t first, uint64_t last, double path_start) {
  std::vector<std::pair<uint64_t, Shot>> shots;
  for (uint64_t i = first; i < last; ++i)
    shots.push_back({i, Shot{Shot::kScene, path_start + (i - first) / kFps}});
  return shots;
}

class Relocalization : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The uninterrupted walk every case is compared with: 8 s of the room.
    const Sequence walk_sequence = render(walk(0, 240, 0.0));
    render_groundtruth_ = walk_sequence.groundtruth;
    baseline_ = new RunResult(run(walk_sequence));
  }
  static void TearDownTestSuite() { delete baseline_; }
  static RunResult* baseline_;
  static Trajectory render_groundtruth_;  ///< of the uninterrupted walk: the room's path
};
RunResult* Relocalization::baseline_ = nullptr;
Trajectory Relocalization::render_groundtruth_;

#if !defined(CUBEMAP_THREAD_SANITIZER)
// The baseline every case below is held to, itself bounded: the cases' relative bounds mean
// nothing if it grows.
TEST_F(Relocalization, TheUninterruptedWalkIsTrackedAccurately) {
  EXPECT_EQ(baseline_->estimate.size(), 240u);
  EXPECT_LT(baseline_->evaluation.ate_rmse, 0.006);  // measured: 2.41 mm (0.0489 % of 4.93 m)
}

TEST_F(Relocalization, AfterAGapTheCameraIsFoundAgainAtAMappedPlace) {
  // 5 s of walk, 1 s of frames missing, then the camera is back where it was at 1 s.
  auto shots = walk(0, 150, 0.0);
  for (auto& s : walk(180, 240, 1.0)) shots.push_back(s);
  const RunResult r = run(render(shots));
  EXPECT_EQ(tracked_within(r.estimate, 0.0, 5.0), 150u);
  const long back = first_tracked_from(r.estimate, 6.0);
  EXPECT_GE(back, 180);
  EXPECT_LE(back, 182);  // the first frames back
  EXPECT_GE(tracked_within(r.estimate, 6.0, 8.0), 57u);
  // (Here the tracker finds the camera again without losing it: the local map's search from
  // the reference keyframe. Place recognition is what the threaded case below must use.)
  EXPECT_EQ(std::count(r.events.begin(), r.events.end(), TrackingEvent::kReset), 0);
  // Measured: 1.01 mm against the baseline's 1.11 mm.
  EXPECT_LE(r.evaluation.ate_rmse, 1.5 * baseline_->evaluation.ate_rmse + 1e-3);
}

TEST_F(Relocalization, CoveredLensAndAnotherSceneGiveNoPoseAndTrackingComesBack) {
  // 4 s of walk, 1 s covered, 1 s of walk, 1 s in another scene, 1 s of walk.
  auto shots = walk(0, 120, 0.0);
  for (uint64_t i = 120; i < 150; ++i) shots.push_back({i, Shot{Shot::kCovered, i / kFps}});
  for (auto& s : walk(150, 180, 5.0)) shots.push_back(s);
  for (uint64_t i = 180; i < 210; ++i) shots.push_back({i, Shot{Shot::kElsewhere, 2.0 + i / kFps}});
  for (auto& s : walk(210, 240, 7.0)) shots.push_back(s);
  const RunResult r = run(render(shots));
  EXPECT_EQ(tracked_within(r.estimate, 4.0, 5.0), 0u);  // covered: no pose
  EXPECT_EQ(tracked_within(r.estimate, 6.0, 7.0), 0u);  // elsewhere: never put into the map
  EXPECT_EQ(
      std::count(r.events.begin() + 120, r.events.begin() + 150, TrackingEvent::kUninformative),
      30);
  const long after_cover = first_tracked_from(r.estimate, 5.0);
  EXPECT_GE(after_cover, 150);
  EXPECT_LE(after_cover, 152);
  const long after_kidnap = first_tracked_from(r.estimate, 7.0);
  EXPECT_GE(after_kidnap, 210);
  EXPECT_LE(after_kidnap, 213);
  EXPECT_GE(tracked_within(r.estimate, 0.0, 8.0), 175u);
  // The covered lens costs little: up to the other scene, within 1.5 x the uncovered walk.
  const double covered = ate_before(r.estimate, render_groundtruth_, 6.0);
  const double uncovered = ate_before(baseline_->estimate, render_groundtruth_, 6.0);
  std::cout << "ATE to 6 s: " << covered << " m, uncovered " << uncovered << " m\n";
  // (1 mm of slack: 0.02 % of the path, the run-to-run spread of millimetre-level errors.)
  // Measured: 1.38 mm against 1.02 mm uncovered.
  EXPECT_LE(covered, 1.5 * uncovered + 1e-3);
  // After the other scene the camera comes back 0.6 m beyond where the map ended: all of it
  // stays within 2.5 x of the uncovered walk (measured: 2.50 mm against 2.41 mm).
  EXPECT_LE(r.evaluation.ate_rmse, 2.5 * baseline_->evaluation.ate_rmse + 1e-3);
}
#endif

#if !defined(CUBEMAP_THREAD_SANITIZER)
TEST(RelocalizationYoungMap, LostRightAfterInitializationResetsAndInitializesAgain) {
  // 0.4 s of the room (a map of 5 keyframes), then another scene for good.
  auto shots = walk(0, 12, 0.0);
  for (uint64_t i = 12; i < 60; ++i) shots.push_back({i, Shot{Shot::kElsewhere, i / kFps}});
  const Sequence s = render(shots);
  Settings settings;
  SystemOptions options = system_options(settings, false);
  options.vocabulary =
      std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY));
  SlamSystem system(cubemap::lafida_cam0_camera(), settings, options);
  long reset_at = -1, first_ok = -1, tracked_after = 0;
  for (size_t i = 0; i < s.images.size(); ++i) {
    const FrameReport report = system.process(s.images[i], s.indices[i], s.times[i]);
    if (report.tracked.event == TrackingEvent::kReset && reset_at < 0) reset_at = i;
    if (i < 12 && report.tracked.state == TrackingState::kOk && first_ok < 0) first_ok = i;
    if (reset_at >= 0 && report.tracked.state == TrackingState::kOk) ++tracked_after;
  }
  system.finish();
  ASSERT_GE(first_ok, 0);  // the room was initialized
  EXPECT_GE(reset_at, 12);
  EXPECT_LE(reset_at, 14);       // on the first frames of the other scene
  EXPECT_GE(tracked_after, 20);  // initialized again there, and tracked
  // The trajectory holds the new map's frames only: the room's went with their map.
  const Trajectory estimate = system.trajectory();
  ASSERT_FALSE(estimate.empty());
  EXPECT_GE(estimate.front().timestamp, 12 / kFps - 1e-9);
}
#endif

#if !defined(CUBEMAP_THREAD_SANITIZER)
// The atlas: 5 s of the room, 4 s missing, then the walk goes on in a part of the room the
// map does not cover (no relocalization succeeds there): a new map starts at once, and when
// the walk comes back to where it began, the two maps merge, so the run ends with one map
// holding every frame.
TEST(Atlas, ANewMapInUnmappedGroundMergesWhereTheWalkComesBack) {
  auto shots = walk(0, 150, 0.0);
  for (auto& s : walk(270, 600, 9.0)) shots.push_back(s);
  const Sequence s = render(shots);
  const RunResult r = run(s);
  std::vector<uint64_t> new_maps;
  for (size_t i = 0; i < r.events.size(); ++i)
    if (r.events[i] == TrackingEvent::kNewMap) new_maps.push_back(s.indices[i]);
  ASSERT_EQ(new_maps.size(), 1u);
  EXPECT_GE(new_maps.front(), 270u);
  EXPECT_LE(new_maps.front(), 280u);  // measured: 273
  const LoopClosingStats& l = r.loop_closing;
  std::cout << "merge candidates on " << l.merges_detected << " keyframes:";
  for (const auto& [reason, n] : l.merge_rejections) std::cout << " " << reason << " " << n;
  std::cout << "; loops " << l.accepted << "\n";
  ASSERT_EQ(l.merges.size(), 1u);
  EXPECT_EQ(l.merges.front().other_frame_index < 150, true);  // the first map's place
  EXPECT_GE(l.merges.front().frame_index, 400u);              // on the way back
  EXPECT_EQ(r.maps, 1u);
  const Trajectory& estimate = r.estimate;
  const TrajectoryEvaluation& e = r.evaluation;
  std::cout << "atlas: " << estimate.size() << " of " << s.images.size() << " frames, merge at "
            << l.merges.front().frame_index << " with " << l.merges.front().other_frame_index
            << ", new map at " << new_maps.front() << ", ATE " << 1e3 * e.ate_rmse << " mm ("
            << e.ate_rmse_percent_of_path << " %)\n";
  EXPECT_GE(estimate.size(), 471u);             // >= 98 % of 480 (measured: 480)
  EXPECT_LT(e.ate_rmse_percent_of_path, 0.08);  // measured: 0.027 % (3.1 mm)
}
#endif

// With the mapping thread: local mapping writes the keyframe database while tracking reads
// it to relocalize. The test the ThreadSanitizer build runs (scripts/tsan.sh).
TEST(RelocalizationThreaded, AfterAGapWithTheMappingThread) {
#if defined(CUBEMAP_THREAD_SANITIZER)
  cv::setNumThreads(0);  // OpenCV on the calling thread: its TBB pool is not instrumented
#endif
  // 3 s of walk, 0.3 s in another scene (relocalization tried while mapping works), then
  // back where the camera was at 1 s.
  auto shots = walk(0, 90, 0.0);
  for (uint64_t i = 90; i < 100; ++i) shots.push_back({i, Shot{Shot::kElsewhere, i / kFps}});
  for (auto& s : walk(100, 130, 1.0)) shots.push_back(s);
  const RunResult r = run(render(shots), true);
  EXPECT_EQ(tracked_within(r.estimate, 0.0, 3.0), 90u);
  EXPECT_EQ(tracked_within(r.estimate, 3.0, 3.33), 0u);
  EXPECT_GE(std::count(r.events.begin(), r.events.end(), TrackingEvent::kRelocalized), 1);
  EXPECT_GE(r.by_place_recognition, 1u);
  EXPECT_GE(tracked_within(r.estimate, 3.33, 4.34), 25u);
#if defined(CUBEMAP_THREAD_SANITIZER)
  EXPECT_LT(r.evaluation.ate_rmse_percent_of_path, 1.0);  // threads ten times slower
#else
  EXPECT_LT(r.evaluation.ate_rmse_percent_of_path, 0.08);  // measured: 0.035 %
#endif
}

// The atlas with every thread running (the test the ThreadSanitizer build runs with a merge):
// 3 s of the room, 6 s of frames missing, then the camera is 9 s along the path (ground the
// map does not cover) and walks the path backwards to 2 s, through what the first map saw. A new
// map starts after the jump; loop closing, in its thread, merges the two while tracking and local
// mapping go on.
TEST(AtlasThreaded, MapsMergeWhileTrackingAndMappingRun) {
#if defined(CUBEMAP_THREAD_SANITIZER)
  cv::setNumThreads(0);  // OpenCV on the calling thread: its TBB pool is not instrumented
#endif
  auto shots = walk(0, 90, 0.0);
  for (uint64_t i = 270; i < 480; ++i)
    shots.push_back({i, Shot{Shot::kScene, 9.0 - (i - 270) / kFps}});
  const Sequence s = render(shots);
  const RunResult r = run(s, true);
  size_t new_maps = 0;
  for (TrackingEvent e : r.events) new_maps += e == TrackingEvent::kNewMap;
  const LoopClosingStats& l = r.loop_closing;
  std::cout << "merge candidates on " << l.merges_detected << " keyframes:";
  for (const auto& [reason, n] : l.merge_rejections) std::cout << " " << reason << " " << n;
  if (!l.merges.empty())
    std::cout << "; merged at frame " << l.merges.front().frame_index << " with "
              << l.merges.front().other_frame_index;
  std::cout << "\n";
  EXPECT_EQ(new_maps, 1u);
  ASSERT_EQ(l.merges.size(), 1u);
  EXPECT_LT(l.merges.front().other_frame_index, 90u);  // the first map's place
  EXPECT_LE(l.merges.front().frame_index, 475u);       // measured: 436-447 in 5 runs
  EXPECT_EQ(r.maps, 1u);
  EXPECT_GE(r.estimate.size(), 285u);  // >= 95 % of 300 (measured: 300 in 5 runs)
#if defined(CUBEMAP_THREAD_SANITIZER)
  EXPECT_LT(r.evaluation.ate_rmse_percent_of_path, 1.0);  // threads ten times slower
#else
  EXPECT_LT(r.evaluation.ate_rmse_percent_of_path, 0.1);   // measured: 0.019-0.031 % in 5 runs
#endif
}

}  // namespace
}  // namespace cubemap_slam
