// End to end: rendered fisheye sequences through the whole system (rig, ORB, tracker,
// local mapping), the trajectory evaluated against the renderer's ground truth.
#include <gtest/gtest.h>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/slam_system.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"
#include "test_support/sanitizers.h"

namespace cubemap_slam {
namespace {

#if defined(CUBEMAP_THREAD_SANITIZER)
// OpenCV's TBB workers are not instrumented, so ThreadSanitizer cannot see their
// synchronisation: under it, OpenCV runs on the calling thread.
const bool kOpenCvOnCallingThread = (cv::setNumThreads(0), true);
#endif

#if defined(CUBEMAP_THREAD_SANITIZER)
constexpr int kFrames = 60;  // ThreadSanitizer runs everything about ten times slower
#else
constexpr int kFrames = 150;
#endif
constexpr double kFps = 30.0;

struct Sequence {
  std::vector<cv::Mat> images;
  Trajectory groundtruth;
};

Sequence render(synth::ScenarioKind kind, int frames) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  const synth::Scenario scenario = synth::make_scenario(kind, 1);
  synth::RenderOptions options;
  options.supersampling = 1;  // one ray per pixel: a quarter of the rendering time
  const synth::FisheyeRenderer renderer(camera, options);
  const auto pose_at = [&](double t) { return scenario.path->world_from_cam(t); };
  Sequence s;
  for (int i = 0; i < frames; ++i) {
    const double t = i / kFps;
    s.images.push_back(renderer.render(*scenario.scene, pose_at, t, 1.0f, 1000 + i));
    s.groundtruth.push_back({t, pose_at(t)});
  }
  return s;
}

struct RunResult {
  size_t tracked = 0;
  TrajectoryEvaluation evaluation;
  size_t keyframes = 0;
  FinalBundleStats final_bundle;
  TrajectoryEvaluation before_final_bundle;
  /// RMS distance of the frames from the first one, after the final BA over before it.
  double spread_ratio = 0.0;
};

double rms_distance_from_first(const Trajectory& t) {
  double sum = 0.0;
  for (const StampedPose& p : t)
    sum += (p.world_from_cam.translation - t.front().world_from_cam.translation).squaredNorm();
  return std::sqrt(sum / t.size());
}

RunResult run(const Sequence& sequence, bool mapping_thread, RigKind rig = RigKind::kCube) {
  Settings settings;
  settings.rig = rig;
  SlamSystem system(cubemap::lafida_cam0_camera(), settings,
                    system_options(settings, mapping_thread));
  for (size_t i = 0; i < sequence.images.size(); ++i) {
    const FrameReport report =
        system.process(sequence.images[i], i, sequence.groundtruth[i].timestamp);
    if (report.tracked.state != TrackingState::kOk)
      std::cout << "frame " << i << ": " << state_name(report.tracked.state) << " "
                << report.tracked.note << "\n";
  }
  system.finish();
  RunResult r;
  const Trajectory estimate = system.trajectory();
  r.tracked = estimate.size();
  r.keyframes = system.map().num_keyframes();
  if (estimate.size() >= 3) r.evaluation = evaluate_trajectory(estimate, sequence.groundtruth);
  r.final_bundle = system.final_bundle_stats();
  const Trajectory& before = system.trajectory_before_final_bundle();
  if (before.size() >= 3) {
    r.before_final_bundle = evaluate_trajectory(before, sequence.groundtruth);
    r.spread_ratio = rms_distance_from_first(estimate) / rms_distance_from_first(before);
  }
  return r;
}

/// At least 95 % of the frames tracked, and the ATE within `max_ate_percent` of the path.
void expect_accurate(const RunResult& r, size_t frames, double max_ate_percent) {
  EXPECT_GE(r.tracked, 0.95 * frames);
  EXPECT_LE(r.evaluation.ate_rmse_percent_of_path, max_ate_percent)
      << "ATE " << r.evaluation.ate_rmse << " m over " << r.evaluation.path_length << " m";
  EXPECT_GT(r.evaluation.path_length, 0.5);  // the camera did move
  EXPECT_GE(r.keyframes, 3u);
  std::cout << "tracked " << r.tracked << "/" << frames << ", ATE "
            << r.evaluation.ate_rmse_percent_of_path << " % of " << r.evaluation.path_length
            << " m, " << r.keyframes << " keyframes" << std::endl;
}

#if !defined(CUBEMAP_THREAD_SANITIZER)
TEST(SlamSystem, SynchronousRunOnTheRoomIsAccurate) {
  const Sequence sequence = render(synth::ScenarioKind::kRoom, kFrames);
  const RunResult first = run(sequence, false);
  // Measured 0.0362 % (deterministic; one ray per pixel; 0.0466 % before the BAs stopped on a
  // small gain): the bound, under 3x it, fails on a tripled error.
  expect_accurate(first, kFrames, 0.1);
  // Without the mapping thread the run is deterministic.
  const RunResult second = run(sequence, false);
  EXPECT_EQ(first.tracked, second.tracked);
  EXPECT_EQ(first.keyframes, second.keyframes);
  EXPECT_DOUBLE_EQ(first.evaluation.ate_rmse, second.evaluation.ate_rmse);
  // The final global BA ran, lowered the cost and kept the map's scale.
  const FinalBundleStats& f = first.final_bundle;
  std::cout << "final BA: " << f.iterations << " iterations, cost " << f.initial_cost << " -> "
            << f.final_cost << ", ATE " << first.before_final_bundle.ate_rmse << " -> "
            << first.evaluation.ate_rmse << " m, spread x" << first.spread_ratio << std::endl;
  EXPECT_TRUE(f.ran);
  EXPECT_TRUE(f.success);
  EXPECT_EQ(f.keyframes, first.keyframes);
  EXPECT_GE(f.iterations, 1);
  EXPECT_LT(f.final_cost, f.initial_cost);     // measured 8254 -> 8167 in 5 iterations
  EXPECT_NEAR(first.spread_ratio, 1.0, 1e-4);  // measured 1.00002
  // Measured 1.152 mm -> 1.159 mm (x1.005; x0.951 from 1.567 mm when local BA ran on to
  // Ceres' relative tolerance and left a worse map): a map this good is at the noise floor
  // of the reprojection error the BA minimises. The bound fails when the BA makes it clearly
  // worse.
  EXPECT_LT(first.evaluation.ate_rmse, 1.02 * first.before_final_bundle.ate_rmse);
}
#endif

// The mapping thread and the tracker share the map: this test is the one the ThreadSanitizer
// build runs (ctest -L end_to_end in a -DCUBEMAP_SANITIZE=thread build).
TEST(SlamSystem, ThreadedRunOnFastRotationsIsAccurate) {
  const Sequence sequence = render(synth::ScenarioKind::kRotation, kFrames);
#if defined(CUBEMAP_THREAD_SANITIZER)
  expect_accurate(run(sequence, true), kFrames, 1.0);  // 60 frames: see scripts/tsan.sh
#else
  // Measured 0.189 % (one ray per pixel; 0.124-0.136 % in three runs with four: threads vary).
  expect_accurate(run(sequence, true), kFrames, 0.35);
#endif
}

}  // namespace
}  // namespace cubemap_slam
