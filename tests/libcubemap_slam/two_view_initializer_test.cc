#include "cubemap_slam/init/two_view_initializer.h"

#include "cubemap_slam/init/initial_map.h"
#include "cubemap_slam/init/stereo_initializer.h"
#include "cubemap_slam/optim/map_optimization.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct FramePair {
  FrameFeatures first, second;
  cubemap::Rigid3d cam2_from_cam1;  ///< truth
};

FramePair render_pair(const Rig& rig, const synth::Scenario& scenario,
                      const std::function<cubemap::Rigid3d(double)>& world_from_cam, double t1,
                      double t2) {
  const synth::FisheyeRenderer renderer(cubemap::lafida_cam0_camera());
  OrbOptions orb;
  orb.num_features = 2000;
  const OrbExtractor extractor(rig, orb);
  FramePair pair;
  RigImages images;
  rig.render(renderer.render(*scenario.scene, world_from_cam, t1, 1.0f, 1), images);
  pair.first = extractor.extract(images);
  rig.render(renderer.render(*scenario.scene, world_from_cam, t2, 1.0f, 2), images);
  pair.second = extractor.extract(images);
  pair.cam2_from_cam1 = world_from_cam(t2).inverse() * world_from_cam(t1);
  return pair;
}

void expect_initializes(synth::ScenarioKind kind, double t1, double t2) {
  const Rig rig = Rig::cube(cubemap::lafida_cam0_camera(), 400, 24);
  const synth::Scenario scenario = synth::make_scenario(kind, 1);
  const FramePair pair = render_pair(
      rig, scenario, [&](double t) { return scenario.path->world_from_cam(t); }, t1, t2);
  const TwoViewInitialization init = initialize_two_view(rig, pair.first, pair.second);
  ASSERT_TRUE(init.success) << init.reason << " (" << init.candidate_matches << " matches)";
  const double rotation_error =
      cubemap::rotation_angle_between(init.cam2_from_world.rotation, pair.cam2_from_cam1.rotation) *
      kRadToDeg;
  const double translation_error =
      cubemap::angle_between(init.cam2_from_world.translation, pair.cam2_from_cam1.translation) *
      kRadToDeg;
  EXPECT_LT(rotation_error, 0.5);
  EXPECT_LT(translation_error, 2.0);
  EXPECT_GT(init.points.size(), 200u);
  // Median depth 1 in frame 1, points spread over several faces.
  std::vector<double> depths;
  std::set<int> faces;
  for (size_t i = 0; i < init.points.size(); ++i) {
    depths.push_back(init.points[i].norm());
    faces.insert(pair.first.keypoints()[init.matches[i].index1].face);
  }
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  EXPECT_NEAR(depths[depths.size() / 2], 1.0, 1e-9);
  EXPECT_GE(faces.size(), 4u);
  // Into a map: two keyframes, every point observed by both, covisible.
  Map map;
  const auto [kf1, kf2] =
      build_initial_map(map, init, std::make_shared<FrameFeatures>(pair.first), 0, 0.0,
                        std::make_shared<FrameFeatures>(pair.second), 1, t2 - t1);
  EXPECT_EQ(map.num_keyframes(), 2u);
  EXPECT_EQ(map.num_map_points(), init.points.size());
  EXPECT_EQ(map.keyframe(kf1)->covisibility.at(kf2), static_cast<int>(init.points.size()));
  EXPECT_EQ(map.keyframe(kf2)->parent, kf1);
  // Over the data model: BA of the map brings a disturbed second keyframe back, and the
  // second frame's pose is found again from its matches alone.
  const FeatureNoise noise;
  const cubemap::Rigid3d solved = map.keyframe(kf2)->cam_from_world;
  map.set_keyframe_pose(
      kf2, cubemap::Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())) *
                                solved.rotation,
                            solved.translation + Eigen::Vector3d(0.01, 0, 0)));
  ASSERT_TRUE(bundle_adjust_map(map, rig, {kf2}, {kf1}, noise).success);
  EXPECT_LT(
      cubemap::rotation_angle_between(map.keyframe(kf2)->cam_from_world.rotation, solved.rotation) *
          kRadToDeg,
      0.05);
  Frame frame(1, t2 - t1, std::make_shared<FrameFeatures>(pair.second));
  for (size_t i = 0; i < init.matches.size(); ++i)
    frame.points[init.matches[i].index2] = map.keyframe(kf1)->points[init.matches[i].index1];
  frame.cam_from_world = cubemap::Rigid3d();  // start from the first keyframe's pose
  const PoseOptimizationResult tracked = optimize_frame_pose(frame, map, rig, noise);
  ASSERT_TRUE(tracked.success);
  EXPECT_LT(cubemap::rotation_angle_between(frame.cam_from_world->rotation,
                                            map.keyframe(kf2)->cam_from_world.rotation) *
                kRadToDeg,
            0.1);
  EXPECT_GT(frame.num_matched(), 0.8 * init.points.size());
  ::testing::Test::RecordProperty("rotation_error_deg", std::to_string(rotation_error));
  ::testing::Test::RecordProperty("translation_error_deg", std::to_string(translation_error));
  ::testing::Test::RecordProperty("points", static_cast<int>(init.points.size()));
}

TEST(TwoViewInitializer, InitializesInTheRoom) {
  // 0.3 s: about 650 matches. At 0.6 s only about 220 remain within the window, and the
  // translation direction then moves by degrees with which ties the matcher breaks.
  expect_initializes(synth::ScenarioKind::kRoom, 0.0, 0.3);
}

TEST(TwoViewInitializer, InitializesOnTheBlockLoop) {
  expect_initializes(synth::ScenarioKind::kBlockForward, 0.0, 0.3);
}

TEST(TwoViewInitializer, FailsCleanlyOnPureRotation) {
  const Rig rig = Rig::cube(cubemap::lafida_cam0_camera(), 400, 24);
  const synth::Scenario scenario = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
  const cubemap::Rigid3d start = scenario.path->world_from_cam(0.0);
  const auto rotating = [&](double t) {
    return cubemap::Rigid3d(
        start.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitY())),
        start.translation);
  };
  const FramePair pair = render_pair(rig, scenario, rotating, 0.0, 1.0);
  const TwoViewInitialization init = initialize_two_view(rig, pair.first, pair.second);
  EXPECT_FALSE(init.success);
  EXPECT_FALSE(init.reason.empty());
  EXPECT_TRUE(init.points.empty());
  ::testing::Test::RecordProperty("reason", init.reason);
}

TEST(TwoViewInitializer, TooFewFeaturesIsAReason) {
  const Rig rig = Rig::cube(cubemap::lafida_cam0_camera(), 400, 24);
  const TwoViewInitialization init = initialize_two_view(rig, FrameFeatures(), FrameFeatures());
  EXPECT_FALSE(init.success);
  EXPECT_EQ(init.reason, "only 0 matches (need 100)");
}

// A monocular initialization on a rig made metric by its frames' stereo depths: the median
// ratio, unmoved by a fifth of wrong matches, and nothing below the number asked for.
TEST(StereoInitializer, MetricScaleOfAMonocularInitialization) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.02);
  const double unit = 1.0 / 7.0;  // the monocular map's metre
  const cubemap::Rigid3d cam2_from_world(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(-0.3, 0.0, 0.05));
  TwoViewInitialization init;
  init.success = true;
  init.cam2_from_world = cam2_from_world;
  init.cam2_from_world.translation *= unit;
  std::vector<Eigen::Vector3d> truth;
  std::vector<StereoDepth> depths;
  for (size_t i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(4 * uniform(rng), 2 * uniform(rng), 6 + 3 * uniform(rng));
    truth.push_back(p);
    init.matches.push_back({i, 1000 + i});
    init.points.push_back(unit * p);
    if (i % 4 == 3) continue;  // no stereo depth
    // A fifth wrong (depths of another point), the rest 2 % noisy; some from frame 2.
    const bool second = i % 5 == 0;
    const double depth = (second ? cam2_from_world * p : p).norm();
    const double seen =
        i % 5 == 1 ? depth * (0.2 + 0.5 * (uniform(rng) + 1)) : depth * (1 + noise(rng));
    depths.push_back({second ? 2 : 1, second ? 1000 + i : i, seen});
  }
  depths.push_back({1, 5000, 1.0});  // a keypoint without a point: ignored
  const std::optional<double> scale = metric_scale(init, depths, 20);
  ASSERT_TRUE(scale.has_value());
  RecordProperty("scale", std::to_string(*scale));
  // Measured: 6.9614 (0.55 % low: the wrong fifth, mostly too near, pulls the median down).
  EXPECT_NEAR(*scale, 7.0, 7.0 * 0.0165);
  scale_initialization(init, *scale);
  EXPECT_NEAR((init.points[10] - truth[10]).norm() / truth[10].norm(), 0.0, 0.0165);
  EXPECT_NEAR(init.cam2_from_world.translation.norm(), cam2_from_world.translation.norm(),
              0.0165 * cam2_from_world.translation.norm());
  // Too few depths, or a failed initialization: no scale.
  EXPECT_FALSE(
      metric_scale(init, std::vector<StereoDepth>(depths.begin(), depths.begin() + 19), 20));
  TwoViewInitialization failed = init;
  failed.success = false;
  EXPECT_FALSE(metric_scale(failed, depths, 20));
}

}  // namespace
}  // namespace cubemap_slam
