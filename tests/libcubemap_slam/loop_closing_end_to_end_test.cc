// Loop closing end to end: a rendered city block driven once around and past its start, and a
// straight street without a revisit, through the whole system with the default vocabulary.
#include <glog/logging.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <opencv2/core.hpp>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/slam_system.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"
#include "test_support/sanitizers.h"

namespace cubemap_slam {
namespace {

constexpr double kFps = 15.0;  // 0.33 m between frames at the blocks' 5 m/s

#if defined(CUBEMAP_THREAD_SANITIZER)
// OpenCV on the calling thread: its TBB pool is not instrumented (its hand-offs look like races).
const bool kOpenCvOnCallingThread = (cv::setNumThreads(0), true);
#endif

// Ceres warns of every rejected step (a point behind a face on a trial step): not news here.
const bool kQuietSolver = [] {
  FLAGS_minloglevel = google::GLOG_ERROR;
  return true;
}();

struct Sequence {
  std::vector<cv::Mat> images;
  Trajectory groundtruth;
  double revisit_s = 0.0;  ///< when the camera is back at its start
};

Sequence render(synth::ScenarioKind kind, size_t max_frames) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  const synth::Scenario scenario = synth::make_scenario(kind, 1);
  // One ray per pixel: a quarter of the rendering time, most of these tests' (the textures
  // are mip-filtered to the ray footprint, so the frames do not alias).
  synth::RenderOptions options;
  options.supersampling = 1;
  const synth::FisheyeRenderer renderer(camera, options);
  Sequence s;
  s.revisit_s = scenario.loops ? scenario.duration_s / 1.15 : 1e9;
  const size_t n = std::min(max_frames, static_cast<size_t>(scenario.duration_s * kFps));
  for (size_t i = 0; i < n; ++i) {
    const double t = i / kFps;
    const auto path = scenario.path;
    s.images.push_back(renderer.render(
        *scenario.scene, [&](double x) { return path->world_from_cam(x); }, t, 1.0f, 100 + i));
    s.groundtruth.push_back({t, path->world_from_cam(t)});
  }
  return s;
}

const Sequence& small_block() {
  static const Sequence s = render(synth::ScenarioKind::kSmallBlock, 100000);
  return s;
}

struct RunResult {
  TrajectoryEvaluation final_evaluation, online_evaluation;
  size_t tracked = 0;
  LoopClosingStats loops;
  double longest_tracking_s = 0.0;
  size_t relocalizations = 0;
  size_t mapping_waits = 0;  ///< frames after which tracking waited for mapping
  double mapping_wait_s = 0.0;
  size_t new_maps = 0;  ///< of the atlas, started while lost
  size_t maps = 0;      ///< at the end
};

RunResult run(const Sequence& s, bool loop_closing, bool threads) {
  static const auto vocabulary =
      std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY));
  Settings settings;
  SystemOptions options = system_options(settings, threads);
  options.vocabulary = vocabulary;
  options.loop_closing.enabled = loop_closing;
  if (std::getenv("NO_REACH")) options.loop_closing.merge_reach.enabled = false;
  SlamSystem system(cubemap::lafida_cam0_camera(), settings, options);
  RunResult r;
  for (size_t i = 0; i < s.images.size(); ++i) {
    const FrameReport report = system.process(s.images[i], i, s.groundtruth[i].timestamp);
    r.longest_tracking_s = std::max(r.longest_tracking_s, report.timing.tracking);
    r.mapping_waits += report.timing.mapping_wait > 0.0;
    r.mapping_wait_s += report.timing.mapping_wait;
    const TrackedFrame& t = report.tracked;
    r.relocalizations += t.event == TrackingEvent::kRelocalized;
    r.new_maps += t.event == TrackingEvent::kNewMap;
    if (t.event != TrackingEvent::kNone || t.state == TrackingState::kLost)
      std::cout << "frame " << i << ": " << state_name(t.state) << " " << event_name(t.event) << " "
                << t.note << "\n";
  }
  system.finish();
  r.loops = system.loop_closing_stats();
  r.maps = system.maps().size();
  const Trajectory estimate = system.trajectory();
  r.tracked = estimate.size();
  r.final_evaluation = evaluate_trajectory(estimate, s.groundtruth);
  r.online_evaluation = evaluate_trajectory(system.online_trajectory(), s.groundtruth);
  std::cout << (loop_closing ? "with" : "without") << " loop closing"
            << (threads ? " (threads)" : "") << ": tracked " << r.tracked << " of "
            << s.images.size() << ", ATE " << r.final_evaluation.ate_rmse_percent_of_path
            << " % (online " << r.online_evaluation.ate_rmse_percent_of_path << " %), loops "
            << r.loops.accepted << " of " << r.loops.detected << " detected, longest tracking "
            << 1e3 * r.longest_tracking_s << " ms, waited for mapping after " << r.mapping_waits
            << " frames (" << r.mapping_wait_s << " s)\n";
  if (r.loops.merges_detected > 0) {
    std::cout << "merge candidates on " << r.loops.merges_detected << " keyframes:";
    for (const auto& [reason, n] : r.loops.merge_rejections) std::cout << " " << reason << " " << n;
    std::cout << "\n";
  }
  for (const ClosedLoop& loop : r.loops.loops)
    std::cout << "loop: frame " << loop.frame_index << " to " << loop.loop_frame_index << ", "
              << loop.inliers << " inliers, scale " << loop.scale << "\n";
  return r;
}

/// Every closed loop joins two keyframes at the same place (ground truth within 3 m).
void expect_true_loops(const RunResult& r, const Sequence& s) {
  for (const ClosedLoop& loop : r.loops.loops) {
    const Eigen::Vector3d a = s.groundtruth.at(loop.frame_index).world_from_cam.translation;
    const Eigen::Vector3d b = s.groundtruth.at(loop.loop_frame_index).world_from_cam.translation;
    EXPECT_LT((a - b).norm(), 3.0)
        << "frames " << loop.frame_index << " and " << loop.loop_frame_index;
  }
}

#if !defined(CUBEMAP_THREAD_SANITIZER)
TEST(LoopClosingEndToEnd, ClosesTheBlockLoopAndHalvesTheError) {
  const Sequence& s = small_block();
  const RunResult without = run(s, false, false);
  const RunResult with = run(s, true, false);
  EXPECT_EQ(with.tracked, s.images.size());
  ASSERT_GE(with.loops.accepted, 1u);
  expect_true_loops(with, s);
  // Found within the first 2 s of the revisit.
  EXPECT_LE(with.loops.loops.front().frame_index, (s.revisit_s + 2.0) * kFps);
  EXPECT_GE(with.loops.global_bundle_adjustments, 1u);
  EXPECT_LE(with.final_evaluation.ate_rmse, 0.5 * without.final_evaluation.ate_rmse);
  // What tracking estimated on the way is kept apart, uncorrected: no better than the final.
  EXPECT_EQ(with.online_evaluation.matched, with.final_evaluation.matched);
  EXPECT_GT(with.online_evaluation.ate_rmse, with.final_evaluation.ate_rmse);
}

// The atlas on a drive: the lens covered for 2 s early in the block (no pose, and no map
// place to relocalize in after it), a new map from there on, merged with the first where the
// drive comes back to its start: one map with every uncovered frame.
TEST(LoopClosingEndToEnd, ClosesTheBlockAcrossACoveredLensByMergingTheMaps) {
  Sequence s = small_block();
  constexpr size_t kCoverFrom = 60, kCoverTo = 90;
  for (size_t i = kCoverFrom; i < kCoverTo; ++i)
    s.images[i] = synth::covered_lens_frame(cubemap::lafida_cam0_camera(), 2.0, 100 + i);
  s.groundtruth.erase(s.groundtruth.begin() + kCoverFrom, s.groundtruth.begin() + kCoverTo);
  const RunResult r = run(s, true, false);
  const size_t uncovered = s.images.size() - (kCoverTo - kCoverFrom);
  EXPECT_EQ(r.new_maps, 1u);
  ASSERT_EQ(r.loops.merges.size(), 1u);
  const MergedMaps& merge = r.loops.merges.front();
  std::cout << "merged at frame " << merge.frame_index << " with " << merge.other_frame_index
            << ", scale " << merge.scale << "\n";
  EXPECT_LT(merge.other_frame_index, kCoverFrom);            // a place of the first map
  EXPECT_LE(merge.frame_index, (s.revisit_s + 2.0) * kFps);  // measured: 395 (revisit 383)
  EXPECT_EQ(r.maps, 1u);
  EXPECT_GE(r.tracked, 0.95 * uncovered);  // measured: 411 of 411
  // Nothing across the cover joins the two maps: the merged map keeps the newer map's drift
  // (errors 2-7 m all along; docs/atlas.md). Measured: 2.95 %; the same render uncovered
  // 0.04 %, block_forward's 1794 frames with a 2 s cover 0.12-0.21 %.
  EXPECT_LT(r.final_evaluation.ate_rmse_percent_of_path, 6.0);
}

// A street without a revisit whose first 80 m of buildings stand again, the same, 110 m on:
// look-alike places, neither a loop nor a place to relocalize at.
TEST(LoopClosingEndToEnd, NoLoopOnAStreetWithoutRevisitNotEvenAtItsTwinFacades) {
  const Sequence s = render(synth::ScenarioKind::kTwinStreet, 300);  // 20 s, 160 m
  const RunResult r = run(s, true, false);
  EXPECT_EQ(r.tracked, s.images.size());
  EXPECT_GT(r.loops.keyframes, 50u);  // detection looked at every keyframe
  EXPECT_EQ(r.loops.accepted, 0u);
  EXPECT_EQ(r.relocalizations, 0u);
  RecordProperty("loops_detected", std::to_string(r.loops.detected));
  // The lens covered for 2 s at 75 m: a new map, whose twin facades 110 m on verify as the
  // first map's start (a merge there put every later pose 100 m off: 30 % of the path). The
  // camera could not have gone there in 2 s: no merge.
  Sequence covered = s;
  for (size_t i = 140; i < 170; ++i)
    covered.images[i] = synth::covered_lens_frame(cubemap::lafida_cam0_camera(), 2.0, 100 + i);
  const RunResult c = run(covered, true, false);
  EXPECT_EQ(c.new_maps, 1u);
  EXPECT_TRUE(c.loops.merges.empty());
  EXPECT_GE(c.loops.merge_rejections.count("beyond the camera's reach"), 1u);
  EXPECT_EQ(c.loops.accepted, 0u);
  EXPECT_EQ(c.maps, 2u);
}
#endif

// Three threads (tracking, mapping, loop closing) and the global BA's (the ThreadSanitizer
// build checks these threads on the hand-built walk: LoopCloser.InItsOwnThread... in
// loop_units_test.cc, and scripts/asan.sh runs such a loop through the tool).
TEST(LoopClosingEndToEnd, ClosesTheLoopInItsOwnThreadWhileTrackingGoesOn) {
  const Sequence& s = small_block();
  const RunResult r = run(s, true, true);
  EXPECT_EQ(r.tracked, s.images.size());
  ASSERT_GE(r.loops.accepted, 1u);
  expect_true_loops(r, s);
  EXPECT_LT(r.final_evaluation.ate_rmse_percent_of_path, 0.1);  // measured: 0.041 %
  // Longest tracking step (a time: reported, not asserted; docs/results.md has the figures).
  RecordProperty("longest_tracking_ms", std::to_string(1e3 * r.longest_tracking_s));
}

}  // namespace
}  // namespace cubemap_slam
