// The camera's reach between two maps as a check of a merge, on hand-placed keyframes.
#include "cubemap_slam/loop/merge_reach.h"

#include <gtest/gtest.h>

namespace cubemap_slam {
namespace {

/// A camera at x metres along the world's x axis, looking along z.
cubemap::Rigid3d at(double x) {
  return cubemap::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-x, 0, 0));
}

/// Map 0: keyframes at x = 0..4 at t = 0..4 s (1 m/s); lost for 2 s; map 1: keyframes at
/// t = 6..10 s at x = 6..10, in its own world at half the scale: x' = (x - 6) / 2.
struct TwoMaps {
  Map map;
  KeyFrameId last = 0;  ///< of map 1
  TwoMaps() {
    for (int i = 0; i <= 4; ++i) map.add_keyframe(i, i, at(i), nullptr);
    map.start_new_map();
    for (int i = 6; i <= 10; ++i) last = map.add_keyframe(i, i, at((i - 6) / 2.0), nullptr);
  }
  /// A match of map 1's last keyframe that puts it at x in map 0's world (scale 2).
  LoopMatch match_placing_last_at(double x) const {
    LoopMatch m;
    m.keyframe = last;
    m.loop_keyframe = 0;
    // cam_from_world0 = cam_from_world1 * world1_from_world0, world1 = (world0 - offset) / 2.
    const cubemap::Similarity3d world1_from_world0(0.5, Eigen::Quaterniond::Identity(),
                                                   Eigen::Vector3d(-(x - 4.0) / 2.0, 0, 0));
    m.corrected_cam_from_world =
        cubemap::Similarity3d(*map.keyframe_pose(last)) * world1_from_world0;
    return m;
  }
};

TEST(MergeReach, TheTruePlaceIsWithinReachALookAlikeFartherOnIsNot) {
  const TwoMaps maps;
  // The truth: map 1's last keyframe at x = 10, its first at 6, 2 m and 2 s on from x = 4:
  // reach 1.5 x 1 m/s x 2.25 s = 3.375 m.
  const MergeReach truth = check_merge_reach(maps.map, maps.match_placing_last_at(10.0), 0);
  EXPECT_TRUE(truth.within) << truth.note;
  EXPECT_EQ(truth.handovers, 1u);
  EXPECT_NEAR(truth.worst, 2.0 / 3.375, 1e-9);
  // A look-alike 100 m on.
  const MergeReach far = check_merge_reach(maps.map, maps.match_placing_last_at(110.0), 0);
  EXPECT_FALSE(far.within);
  EXPECT_NEAR(far.worst, 102.0 / 3.375, 1e-9);
  EXPECT_NE(far.note.find("keyframes 4 and 5, 2.0 s apart, would be 102.00 apart"),
            std::string::npos)
      << far.note;
  // Just beyond the reach, and behind the start (the maps overlapping in time-reversed order).
  EXPECT_FALSE(check_merge_reach(maps.map, maps.match_placing_last_at(11.4), 0).within);
  EXPECT_TRUE(check_merge_reach(maps.map, maps.match_placing_last_at(11.3), 0).within);
  EXPECT_FALSE(check_merge_reach(maps.map, maps.match_placing_last_at(2.0), 0).within);
  // Keyframes loaded from a file have another run's times: no hand-over from them counts.
  const MergeReach loaded = check_merge_reach(maps.map, maps.match_placing_last_at(110.0), 5);
  EXPECT_TRUE(loaded.within);
  EXPECT_EQ(loaded.handovers, 0u);
  MergeReachOptions off;
  off.enabled = false;
  EXPECT_TRUE(check_merge_reach(maps.map, maps.match_placing_last_at(110.0), 0, off).within);
}

}  // namespace
}  // namespace cubemap_slam
