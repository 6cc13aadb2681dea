// The units of the tracker's lost / recovery / relocalization states, on plain values.
#include <gtest/gtest.h>

#include "cubemap_slam/tracking/camera_reach.h"
#include "cubemap_slam/tracking/recovery_confirmation.h"

namespace cubemap_slam {
namespace {

/// A camera walking along x at 1 m/s, tracked at 10 fps for 1 s in the active map.
CameraReach walked_one_metre() {
  CameraReach reach;
  for (int i = 0; i <= 10; ++i) reach.remember(0.1 * i, Eigen::Vector3d(0.1 * i, 0, 0));
  return reach;
}

RelocalizedPose pose_at(double t, double x, size_t inliers, double ratio) {
  RelocalizedPose p;
  p.timestamp = t;
  p.centre = Eigen::Vector3d(x, 0, 0);
  p.inliers = inliers;
  p.local_map_ratio = ratio;
  return p;
}

TEST(CameraReach, APoseWithinReachPassesAndAJumpNeedsDecisiveSupport) {
  CameraReach reach = walked_one_metre();
  // 0.5 s lost at a top speed of 1 m/s: reach 1.5 x 1 x (0.5 + 0.25) = 1.125 m.
  EXPECT_FALSE(reach.refuse(pose_at(1.5, 2.0, 60, 0.05)));         // 1.0 m on
  const auto refused = reach.refuse(pose_at(1.5, 2.2, 60, 0.05));  // 1.2 m on
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("1.2 m from the last pose (reach 1.1 m)"), std::string::npos) << *refused;
  // The same jump on decisive support (150 inliers and 12 % of the local map) passes.
  CameraReach again = walked_one_metre();
  EXPECT_FALSE(again.refuse(pose_at(1.5, 2.2, 150, 0.12)));
  EXPECT_TRUE(again.refuse(pose_at(1.5, 2.2, 149, 0.5)));
  EXPECT_TRUE(again.refuse(pose_at(1.5, 2.2, 500, 0.11)));
}

TEST(CameraReach, APlaceVerifyingNearARefusedJumpIsTheSameJump) {
  CameraReach reach = walked_one_metre();
  // 1.5 m on after 0.1 s lost (reach 0.525 m): refused.
  ASSERT_TRUE(reach.refuse(pose_at(1.1, 2.5, 60, 0.05)));
  // At 2 s the reach from the last pose (1.875 m) takes 2.55 m in, but that is 5 cm from the
  // place refused 0.9 s before.
  const auto refused = reach.refuse(pose_at(2.0, 2.55, 60, 0.05));
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("on from a refused jump"), std::string::npos) << *refused;
  // Once a recovery was confirmed the refused place is forgotten.
  reach.recovery_confirmed();
  EXPECT_FALSE(reach.refuse(pose_at(2.0, 2.55, 60, 0.05)));
}

TEST(CameraReach, AnotherMapIsWeighedFromWhereTheCameraLeftIt) {
  CameraReach reach = walked_one_metre();
  reach.leave(0);  // a new map: its frames are in another frame
  for (int i = 0; i <= 10; ++i) reach.remember(2.0 + 0.1 * i, Eigen::Vector3d(50, 0.1 * i, 0));
  RelocalizedPose back = pose_at(3.5, 1.5, 60, 0.05);
  back.other_map = 0;  // 0.5 m from where map 0 last saw it, 2.5 s later: within reach
  EXPECT_FALSE(reach.refuse(back));
  back.centre.x() = 10.0;  // 9 m off: a jump
  EXPECT_TRUE(reach.refuse(back));
  RelocalizedPose never = pose_at(3.5, 0.0, 149, 0.5);
  never.other_map = 7;  // never tracked there
  const auto refused = reach.refuse(never);
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("never in"), std::string::npos) << *refused;
  never.inliers = 150;
  EXPECT_FALSE(reach.refuse(never));
  // Without any centre (the first frames of a loaded map) nothing is refused.
  CameraReach fresh;
  EXPECT_FALSE(fresh.refuse(pose_at(1.0, 100.0, 10, 0.0)));
}

TrackedFrame posed(uint64_t index, TrackingEvent event = TrackingEvent::kNone) {
  TrackedFrame f;
  f.index = index;
  f.timestamp = index / 10.0;
  f.state = TrackingState::kOk;
  f.cam_from_world = cubemap::Rigid3d();
  f.event = event;
  return f;
}

TEST(RecoveryConfirmation, ARecoveryIsReportedWithItsFramesOnceTheNextOnesTracked) {
  RecoveryConfirmation c({/*recovery_frames=*/3, /*blackout_frames=*/1});
  EXPECT_EQ(c.pass(posed(1), false).index, 1u);  // an ordinary frame passes as it is
  EXPECT_FALSE(c.pending());
  const TrackedFrame held = c.pass(posed(2, TrackingEvent::kRelocalized), true);
  EXPECT_EQ(held.state, TrackingState::kLost);
  EXPECT_FALSE(held.cam_from_world);
  EXPECT_TRUE(c.pending());
  for (uint64_t i = 3; i <= 4; ++i) EXPECT_FALSE(c.pass(posed(i), false).cam_from_world);
  const TrackedFrame confirmed = c.pass(posed(5), false);
  EXPECT_EQ(confirmed.event, TrackingEvent::kRelocalized);
  ASSERT_TRUE(confirmed.cam_from_world);
  ASSERT_EQ(confirmed.earlier.size(), 3u);
  EXPECT_EQ(confirmed.earlier.front().index, 2u);
  EXPECT_EQ(confirmed.earlier.back().index, 4u);
  EXPECT_FALSE(c.pending());
  // A blackout's recovery needs one frame; a cancelled one reports nothing.
  c.pass(posed(6, TrackingEvent::kRecovered), true);
  EXPECT_EQ(c.pass(posed(7), false).earlier.size(), 1u);
  c.pass(posed(8, TrackingEvent::kRelocalized), true);
  c.cancel();
  const TrackedFrame after = c.pass(posed(9), false);
  EXPECT_TRUE(after.earlier.empty());
  EXPECT_EQ(after.event, TrackingEvent::kNone);
}

}  // namespace
}  // namespace cubemap_slam
