// Relocalization on the hand-built circle walk (support/circle_walk.h), mapped up to keyframe
// 24 (where it has not drifted yet, so the map's frame is the true one): a frame between two
// mapped keyframes is found where it is; a frame where nothing is mapped, or whose view is
// too thin to fix its pose, gets none; a look-alike of the start verifies, as nothing in the
// view tells it apart.
#include <gtest/gtest.h>

#include <iostream>
#include <memory>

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

}  // namespace
}  // namespace cubemap_slam
