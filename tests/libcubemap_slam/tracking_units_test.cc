#include <gtest/gtest.h>

#include <array>
#include <random>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/init/initial_map.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"
#include "cubemap_slam/tracking/keyframe_decision.h"
#include "cubemap_slam/tracking/motion_model.h"
#include "cubemap_slam/tracking/projection_search.h"

namespace cubemap_slam {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

TEST(MotionModel, PredictsConstantVelocityExactly) {
  const cubemap::Rigid3d step(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.1, 1, 0).normalized())),
      Eigen::Vector3d(0.1, 0.0, 0.02));
  MotionModel model;
  EXPECT_FALSE(model.predict());
  cubemap::Rigid3d pose;
  model.update(pose);
  EXPECT_FALSE(model.predict());  // one pose: no velocity yet
  for (int i = 0; i < 5; ++i) {
    pose = step * pose;
    model.update(pose);
  }
  const cubemap::Rigid3d next = step * pose;
  ASSERT_TRUE(model.predict());
  EXPECT_LT((model.predict()->translation - next.translation).norm(), 1e-12);
  EXPECT_LT(cubemap::rotation_angle_between(model.predict()->rotation, next.rotation), 1e-12);
  model.update(std::nullopt);  // lost
  EXPECT_FALSE(model.has_velocity());
}

TEST(MotionModel, ScalesTheVelocityToTheTimeSinceTheLastPose) {
  // A pure rotation about one axis composes exactly: k steps are the step's angle times k.
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1, 0.1).normalized();
  const cubemap::Rigid3d step(Eigen::Quaterniond(Eigen::AngleAxisd(0.02, axis)),
                              Eigen::Vector3d::Zero());
  MotionModel model;
  cubemap::Rigid3d pose;
  model.update(pose, 0.0);
  pose = step * pose;
  model.update(pose, 0.1);
  // Ten intervals later (a gap, or frames without information in between).
  const cubemap::Rigid3d ten(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, axis)),
                             Eigen::Vector3d::Zero());
  EXPECT_NEAR(model.intervals_until(1.1), 10.0, 1e-9);
  EXPECT_LT(cubemap::rotation_angle_between(model.predict(1.1)->rotation, (ten * pose).rotation),
            1e-9);
  // A translation scales linearly; half an interval gives half the step.
  MotionModel moving;
  moving.update(cubemap::Rigid3d(), 0.0);
  moving.update(cubemap::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0)), 0.5);
  EXPECT_NEAR(moving.predict(0.75)->translation.x(), 0.45, 1e-12);
  EXPECT_NEAR(moving.predict(2.5)->translation.x(), 1.5, 1e-12);
  // Times that do not increase give no velocity.
  MotionModel stuck;
  stuck.update(cubemap::Rigid3d(), 1.0);
  stuck.update(cubemap::Rigid3d(), 1.0);
  EXPECT_FALSE(stuck.has_velocity());
}

TEST(KeyframeDecision, FollowsOrbSlamsRules) {
  KeyframeSituation s{100, 200, 5, true};
  EXPECT_TRUE(should_insert_keyframe(s));  // mapping idle, tracking half the reference
  s.mapping_idle = false;
  EXPECT_FALSE(should_insert_keyframe(s));  // busy and not yet max_frames
  s.frames_since_keyframe = 30;
  EXPECT_TRUE(should_insert_keyframe(s));  // long since the last keyframe
  s.tracked_points = 190;
  EXPECT_FALSE(should_insert_keyframe(s));  // still tracking 95 % of the reference
  s.tracked_points = 10;
  EXPECT_FALSE(should_insert_keyframe(s));  // too few points to be a keyframe
}

TEST(KeyframeDecision, ABusyMappingIsInterruptedOnlyWhenTheMapRunsOut) {
  KeyframeSituation s{150, 200, 5, false};
  EXPECT_FALSE(should_interrupt_mapping(s));  // 75 % of the reference
  s.tracked_points = 90;
  EXPECT_TRUE(should_interrupt_mapping(s));  // below half
  s.mapping_idle = true;
  EXPECT_FALSE(should_interrupt_mapping(s));  // nothing to interrupt: a keyframe goes in
}

/// The room scenario's initial map from rendered frames at 0 and 0.3 s, and the features of a
/// third frame at 0.4 s.
class RoomInitialMap : public ::testing::Test {
 protected:
  cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  Rig rig = Rig::cube(camera, 400, 24);
  synth::Scenario scenario = synth::make_scenario(synth::ScenarioKind::kRoom, 1);
  Map map;
  std::shared_ptr<FrameFeatures> f2, f3;
  KeyFrameId kf2 = 0;

  cubemap::Rigid3d world_from_cam(double t) const { return scenario.path->world_from_cam(t); }

  void SetUp() override {
    const synth::FisheyeRenderer renderer(camera);
    const auto pose_at = [&](double t) { return world_from_cam(t); };
    const OrbExtractor extractor(rig);
    auto features_at = [&](double t, int seed) {
      RigImages images;
      rig.render(renderer.render(*scenario.scene, pose_at, t, 1.0f, seed), images);
      return std::make_shared<FrameFeatures>(extractor.extract(images));
    };
    const auto f1 = features_at(0.0, 1);
    f2 = features_at(0.3, 2);
    f3 = features_at(0.4, 3);
    const TwoViewInitialization init = initialize_two_view(rig, *f1, *f2);
    ASSERT_TRUE(init.success) << init.reason;
    kf2 = build_initial_map(map, init, f1, 0, 0.0, f2, 1, 0.3).second;
  }
};

// A third rendered frame is tracked against the initial map: projection search across faces
// from the last keyframe's pose, then pose optimisation.
TEST_F(RoomInitialMap, ProjectionSearchAndPoseOptimizationTrackANewFrame) {
  Frame frame(2, 0.4, f3);
  const cubemap::Rigid3d guess = map.keyframe(kf2)->cam_from_world;
  const size_t found = search_by_projection(frame, guess, map, map.map_point_ids(), rig);
  EXPECT_GT(found, 0.6 * map.num_map_points());
  frame.cam_from_world = guess;
  const PoseOptimizationResult tracked = optimize_frame_pose(frame, map, rig, FeatureNoise{});
  ASSERT_TRUE(tracked.success);
  EXPECT_GT(tracked.num_inliers, 0.5 * map.num_map_points());
  // Against the truth in the map's frame (world = frame 1, scale of the initialization).
  const cubemap::Rigid3d cam3_from_cam1 = world_from_cam(0.4).inverse() * world_from_cam(0.0);
  const cubemap::Rigid3d cam2_from_cam1 = world_from_cam(0.3).inverse() * world_from_cam(0.0);
  EXPECT_LT(
      cubemap::rotation_angle_between(frame.cam_from_world->rotation, cam3_from_cam1.rotation) *
          kRadToDeg,
      0.5);
  const double map_scale = map.keyframe(kf2)->cam_from_world.inverse().translation.norm() /
                           cam2_from_cam1.inverse().translation.norm();
  const Eigen::Vector3d centre = frame.cam_from_world->inverse().translation;
  const Eigen::Vector3d true_centre = map_scale * cam3_from_cam1.inverse().translation;
  EXPECT_LT((centre - true_centre).norm(), 0.03 * true_centre.norm());
}

// Where every keypoint's appearance has changed since the keyframes (each descriptor XORed with
// one random mask: about half its bits, as after a large change of viewpoint), the map's
// descriptors find nothing, and the descriptors the last frame saw of its points (changed alike)
// find the points again.
TEST_F(RoomInitialMap, ProjectionSearchMatchesByTheDescriptorsTheLastFrameSaw) {
  const cubemap::Rigid3d guess = map.keyframe(kf2)->cam_from_world;

  std::mt19937 rng(7);
  std::array<uint8_t, 32> mask{};
  for (uint8_t& b : mask) b = static_cast<uint8_t>(rng());
  const auto changed = [&](const FrameFeatures& f) {
    cv::Mat d = f.descriptors().clone();
    for (int r = 0; r < d.rows; ++r)
      for (int c = 0; c < 32; ++c) d.at<uint8_t>(r, c) ^= mask[static_cast<size_t>(c)];
    return std::make_shared<FrameFeatures>(f.keypoints(), d, static_cast<int>(rig.faces().size()),
                                           400);
  };
  const auto changed2 = changed(*f2), changed3 = changed(*f3);

  Frame plain(2, 0.4, f3);
  const size_t found_plain = search_by_projection(plain, guess, map, map.map_point_ids(), rig);
  Frame unseen(2, 0.4, changed3);
  const size_t found_unseen = search_by_projection(unseen, guess, map, map.map_point_ids(), rig);
  // The last frame: the second keyframe's keypoints, as changed.
  SeenDescriptors seen;
  const std::vector<MapPointId> kf2_points = map.keyframe(kf2)->points;
  for (size_t j = 0; j < kf2_points.size(); ++j)
    if (kf2_points[j] != kNoMapPoint) seen.emplace(kf2_points[j], changed2->descriptor(j));
  Frame by_seen(2, 0.4, changed3);
  const size_t found_seen =
      search_by_projection(by_seen, guess, map, map.map_point_ids(), rig, {}, nullptr, &seen);
  // Measured: 373 of 547 points found plainly, 0 by the map's descriptors after the change,
  // 381 by the seen ones.
  EXPECT_GT(found_plain, 0.6 * map.num_map_points());
  EXPECT_LE(found_unseen, 5u);
  EXPECT_GT(found_seen, 0.9 * found_plain);
  // The matches made by the seen descriptors are the points' own: the pose they give is the
  // plain search's.
  by_seen.cam_from_world = guess;
  plain.cam_from_world = guess;
  const PoseOptimizationResult a = optimize_frame_pose(plain, map, rig, FeatureNoise{});
  const PoseOptimizationResult b = optimize_frame_pose(by_seen, map, rig, FeatureNoise{});
  ASSERT_TRUE(a.success && b.success);
  // Measured: 342 and 356 inliers, the poses 0.018 deg apart.
  EXPECT_GT(b.num_inliers, 0.9 * a.num_inliers);
  EXPECT_LT(cubemap::rotation_angle_between(plain.cam_from_world->rotation,
                                            by_seen.cam_from_world->rotation) *
                kRadToDeg,
            0.054);
}

}  // namespace
}  // namespace cubemap_slam
