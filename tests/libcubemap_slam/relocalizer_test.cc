// Relocalization on the hand-built circle walk (support/circle_walk.h), mapped up to keyframe
// 24 (where it has not drifted yet, so the map's frame is the true one): a frame between two
// mapped keyframes is found where it is; a frame where nothing is mapped, or whose view is
// too thin to fix its pose, gets none; a look-alike of the start verifies, as nothing in the
// view tells it apart; a rig's frame whose own camera sees too little is found through its
// partner's view.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>

#include "cubemap_slam/features/deferred_features.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/tracking/relocalization.h"
#include "support/circle_walk.h"

namespace cubemap_slam {
namespace {

using test::CircleWalk;
using test::default_vocabulary;
using test::FarSide;

struct Found {
  RelocalizationResult result;
  double centre_error_m = -1.0;  ///< of the pose found
};

Found relocalize(const CircleWalk& walk, const cubemap::Rigid3d& truth, double sight_m) {
  std::vector<size_t> seen;
  Frame frame(1000, 100.0, test::observe(walk.rig, walk.world(), truth, &seen, sight_m));
  const Relocalizer relocalizer(walk.map, walk.database, walk.rig, FeatureNoise(),
                                PoseOptimizationOptions());
  Found f;
  f.result = relocalizer.relocalize(frame, 7);
  if (f.result.success) {
    EXPECT_TRUE(frame.cam_from_world.has_value());
    f.centre_error_m =
        (frame.cam_from_world->inverse().translation - truth.inverse().translation).norm();
  } else {
    EXPECT_FALSE(frame.cam_from_world.has_value());
    EXPECT_EQ(frame.num_matched(), 0u);
  }
  std::cout << "relocalization: " << (f.result.success ? "found" : "none") << " (keyframe "
            << f.result.keyframe << ", " << f.result.inliers << " inliers of "
            << f.result.candidates << " candidates, centre error " << f.centre_error_m << " m) "
            << f.result.reason << "\n";
  return f;
}

std::unique_ptr<CircleWalk> mapped_walk(FarSide far = FarSide::kOwn) {
  auto walk = std::make_unique<CircleWalk>(default_vocabulary(), far);
  for (int i = 0; i < test::kUndrifted; ++i) walk->add_next();
  return walk;
}

TEST(Relocalizer, FindsAFrameBetweenMappedKeyframesWhereItIs) {
  const auto walk = mapped_walk();
  const Found f = relocalize(*walk, test::circle_pose(10.5, 0.1), test::kSightM);
  ASSERT_TRUE(f.result.success) << f.result.reason;
  EXPECT_GE(f.result.keyframe, 8u);
  EXPECT_LE(f.result.keyframe, 13u);
  EXPECT_GE(f.result.inliers, 150u);  // measured: 366
  EXPECT_LT(f.centre_error_m, 1e-6);  // exact features: 4e-17 m
}

TEST(Relocalizer, NoPoseWhereNothingIsMappedOrTheViewIsTooThin) {
  const auto walk = mapped_walk();
  // Far round the circle: a few mapped points across the inner wall (26 inliers at best),
  // fewer than min_inliers.
  const Found unmapped = relocalize(*walk, test::circle_pose(45.0), test::kSightM);
  EXPECT_FALSE(unmapped.result.success);
  EXPECT_NE(unmapped.result.reason.find("no candidate verified"), std::string::npos);
  // A mapped place seen only within 1.6 m: too few points to accept a pose.
  const Found thin = relocalize(*walk, test::circle_pose(10.5), 1.6);
  EXPECT_FALSE(thin.result.success);
  EXPECT_GE(thin.result.candidates, 1u);  // proposed, then refused
}

TEST(Relocalizer, ALookAlikeOfTheStartVerifiesAsTheStart) {
  // The start's facade turned half way round the circle; the map holds the start only. The
  // view at the far side is the start's: relocalization alone puts the camera there, which
  // is why the tracker accepts a relocalization far from its last pose only on decisive
  // evidence (TrackingOptions::reach, CameraReach), and loop closing bounds the correction
  // (LoopMatchOptions::max_correction_ratio).
  const auto walk = mapped_walk(FarSide::kLookAlike);
  const cubemap::Rigid3d far_side = test::circle_pose(test::kAround / 2);
  const Found f = relocalize(*walk, far_side, test::kSightM);
  ASSERT_TRUE(f.result.success) << f.result.reason;
  EXPECT_LE(f.result.keyframe, 3u);
  EXPECT_NEAR(f.centre_error_m, 2 * test::kRadius, 0.05);  // at the start, 10 m away
}

// A rig: camera 0 looking along the walk and a partner 0.1 m to its right looking back. Every
// mapped keyframe gets the partner's keyframe, observing (new) points where they truly are
// (the map is not drifted yet). A frame whose own camera sees only 1.6 m, too little to fix
// a pose, is found through the partner's view of the walls behind: non-central absolute
// pose (GP3P) over both cameras, where camera 0 alone finds none.
TEST(Relocalizer, ARigFindsAFrameItsOwnCameraSeesTooLittleOf) {
  const auto walk = mapped_walk();
  const cubemap::Rigid3d partner(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(0.1, 0.0, 0.0));
  for (KeyFrameId id : walk->map.keyframe_ids(walk->map.active_map())) {
    const KeyFrame base = *walk->map.keyframe(id);
    std::vector<size_t> seen;
    const auto features = test::observe(walk->rig, walk->world(), partner * base.cam_from_world,
                                        &seen, test::kSightM);
    const KeyFrameId kf = walk->map.add_partner_keyframe(id, 1, partner, features);
    for (size_t i = 0; i < seen.size(); ++i)
      walk->map.add_observation(walk->map.add_map_point(walk->world().points[seen[i]], kf), kf, i);
    walk->database.add_unindexed(words_of(walk->database.vocabulary(), *features, kf));
  }
  const cubemap::Rigid3d truth = test::circle_pose(10.5, 0.1);
  std::vector<size_t> seen;
  Frame frame(1000, 100.0, test::observe(walk->rig, walk->world(), truth, &seen, 1.6));
  const auto behind =
      test::observe(walk->rig, walk->world(), partner * truth, &seen, test::kSightM);
  frame.partner_features = {
      std::make_shared<const DeferredFeatures>([behind]() { return *behind; })};
  RelocalizationOptions rig;
  rig.partners = {partner};
  const Relocalizer central(walk->map, walk->database, walk->rig, FeatureNoise(),
                            PoseOptimizationOptions());
  const Relocalizer non_central(walk->map, walk->database, walk->rig, FeatureNoise(),
                                PoseOptimizationOptions(), rig);
  Frame alone = frame;
  EXPECT_FALSE(central.relocalize(alone, 7).success);
  const RelocalizationResult r = non_central.relocalize(frame, 7);
  ASSERT_TRUE(r.success) << r.reason;
  ASSERT_TRUE(frame.cam_from_world.has_value());
  const double centre_error =
      (frame.cam_from_world->inverse().translation - truth.inverse().translation).norm();
  std::cout << "rig relocalization: keyframe " << r.keyframe << ", " << r.inliers
            << " inliers, centre error " << centre_error << " m\n";
  EXPECT_GE(r.inliers, 150u);     // measured: 235 over both cameras
  EXPECT_GT(r.partner_inliers, r.inliers / 2);
  EXPECT_LT(centre_error, 1e-6);  // exact features: 6e-18 m
  ASSERT_EQ(frame.partner_points.size(), 1u);
  EXPECT_GT(linked_points(frame.partner_points[0]).size(), linked_points(frame.points).size());
}

}  // namespace
}  // namespace cubemap_slam
