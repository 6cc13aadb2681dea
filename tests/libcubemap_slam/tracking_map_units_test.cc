// The tracker's smaller units on the hand-built circle walk (support/circle_walk.h): the
// local map a frame is tracked against, descriptor matching to a keyframe, and the stream
// initializer.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "cubemap_slam/init/stream_initializer.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/tracking/keyframe_matching.h"
#include "cubemap_slam/tracking/local_map.h"
#include "support/circle_walk.h"

namespace cubemap_slam {
namespace {

using test::CircleWalk;
using test::default_vocabulary;

std::unique_ptr<CircleWalk> undrifted_walk() {
  auto walk = std::make_unique<CircleWalk>(default_vocabulary());
  for (int i = 0; i < test::kUndrifted; ++i) walk->add_next();
  return walk;
}

/// A frame seeing what keyframe `kf` sees, matched to its points.
Frame frame_like(const Map& map, KeyFrameId kf) {
  const KeyFrame k = *map.keyframe(kf);
  Frame f(1000, 100.0, k.features);
  f.points = k.points;
  return f;
}

TEST(LocalMap, TheKeyframesThatSeeTheFramesPointsAndTheirNeighbours) {
  const auto walk = undrifted_walk();
  const LocalMap local = build_local_map(walk->map, frame_like(walk->map, 12), std::nullopt);
  ASSERT_TRUE(local.reference.has_value());
  EXPECT_EQ(*local.reference, 12u);  // it shares every point with the frame
  // Keyframe 12's points are seen from keyframes 0-24 (a point is reused for 12 keyframes):
  // all of them are in, each once, and every point of theirs.
  EXPECT_EQ(local.keyframes.size(), 25u);
  std::vector<KeyFrameId> sorted = local.keyframes;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
  EXPECT_EQ(local.points, walk->map.points_of(sorted));
  // The bound on its size holds, and keeps the keyframes that share most with the frame.
  LocalMapOptions small;
  small.max_keyframes = 5;
  small.neighbours_per_keyframe = 0;
  const LocalMap bounded =
      build_local_map(walk->map, frame_like(walk->map, 12), std::nullopt, small);
  EXPECT_EQ(bounded.keyframes.size(), 5u);
  EXPECT_TRUE(std::count(bounded.keyframes.begin(), bounded.keyframes.end(), 12u));
  for (KeyFrameId kf : bounded.keyframes) EXPECT_LE(std::abs(static_cast<int>(kf) - 12), 4) << kf;
}

TEST(LocalMap, AFrameWithoutMatchesSearchesAroundTheFallback) {
  const auto walk = undrifted_walk();
  Frame lost(1000, 100.0, walk->map.keyframe(12)->features);  // no matches
  EXPECT_TRUE(build_local_map(walk->map, lost, std::nullopt).keyframes.empty());
  const LocalMap around = build_local_map(walk->map, lost, KeyFrameId{7});
  ASSERT_TRUE(around.reference.has_value());
  EXPECT_EQ(*around.reference, 7u);
  EXPECT_TRUE(std::count(around.keyframes.begin(), around.keyframes.end(), 7u));
  EXPECT_GE(around.keyframes.size(), 2u);  // and its neighbours
  EXPECT_FALSE(around.points.empty());
}

TEST(KeyframeMatching, MatchesByDescriptorOnlyThePointsTheFrameSees) {
  const auto walk = undrifted_walk();
  // A frame where keyframe 11 is, matched to keyframe 10's points by descriptor alone.
  std::vector<size_t> seen;
  Frame frame(
      1000, 100.0,
      test::observe(walk->rig, walk->world(), CircleWalk::true_pose(11), &seen, test::kSightM));
  const KeyFrame kf10 = *walk->map.keyframe(10);
  const size_t matched = match_frame_to_keyframe(frame, kf10);
  size_t right = 0;
  for (size_t i = 0; i < frame.points.size(); ++i) {
    if (frame.points[i] == kNoMapPoint) continue;
    const auto p = walk->map.map_point(frame.points[i]);
    ASSERT_TRUE(p.has_value());
    // The same world point: the same descriptor (each point has its own).
    right += std::equal(p->descriptor.begin(), p->descriptor.end(), frame.features->descriptor(i));
  }
  std::cout << matched << " matched of " << frame.features->size() << " keypoints, " << right
            << " right\n";
  EXPECT_EQ(matched, frame.num_matched());
  EXPECT_EQ(right, matched);
  EXPECT_GE(matched, 150u);  // measured: 353 of 378 keypoints
  // Half way round the circle nothing keyframe 10 holds is seen.
  Frame far(1001, 101.0,
            test::observe(walk->rig, walk->world(), test::circle_pose(44.0), &seen, test::kSightM));
  EXPECT_EQ(match_frame_to_keyframe(far, kf10), 0u);
}

TEST(StreamInitializer, WaitsForParallaxThenInitializesWithTheTrueMotion) {
  const auto walk = undrifted_walk();  // only its world and rig are used
  StreamInitializer initializer(walk->rig);
  std::optional<StreamInitialization> done;
  int offered = 0;
  std::vector<size_t> seen;
  for (; offered < 60 && !done; ++offered) {  // 5 mm a frame along the circle
    const Frame f(offered, 0.05 * offered,
                  test::observe(walk->rig, walk->world(), test::circle_pose(0.01 * offered), &seen,
                                test::kSightM));
    done = initializer.add(f);
  }
  ASSERT_TRUE(done.has_value()) << initializer.last_failure();
  const int second = offered - 1;
  std::cout << "initialized on frames 0 and " << second << " with " << done->result.points.size()
            << " points\n";
  // Too little parallax at first: frame 9 (4.4 cm on) is the first pair (measured).
  EXPECT_GE(second, 3);
  EXPECT_LE(second, 27);
  EXPECT_EQ(done->first.index, 0u);
  EXPECT_EQ(done->second.index, static_cast<uint64_t>(second));
  EXPECT_EQ(done->between.size(), static_cast<size_t>(second - 1));
  // The relative motion: the true rotation, the true direction of travel (monocular: up to
  // scale), with the first frame as the world.
  const cubemap::Rigid3d truth =
      test::circle_pose(0.01 * second) * test::circle_pose(0.0).inverse();
  const cubemap::Rigid3d& est = done->result.cam2_from_world;
  EXPECT_LT(est.rotation.angularDistance(truth.rotation), 1e-3);
  EXPECT_LT(std::acos(std::clamp(est.translation.normalized().dot(truth.translation.normalized()),
                                 -1.0, 1.0)),
            0.01);
  EXPECT_GE(done->result.points.size(), 150u);  // measured: 364
}

TEST(StreamInitializer, AFrameWithTooFewKeypointsStartsOver) {
  const auto walk = undrifted_walk();
  StreamInitializer initializer(walk->rig);
  std::vector<size_t> seen;
  const auto frame = [&](uint64_t index, double along, double sight) {
    return Frame(index, 0.05 * index,
                 test::observe(walk->rig, walk->world(), test::circle_pose(along), &seen, sight));
  };
  EXPECT_FALSE(initializer.add(frame(0, 0.0, test::kSightM)));
  EXPECT_FALSE(initializer.add(frame(1, 0.1, 0.5)));  // a few keypoints only
  EXPECT_NE(initializer.last_failure().find("too few keypoints in frame 1"), std::string::npos);
  // Frame 0 is forgotten: the next initialization pairs frames offered after it.
  std::optional<StreamInitialization> done;
  for (uint64_t i = 2; i < 40 && !done; ++i)
    done = initializer.add(frame(i, 0.1 * i, test::kSightM));
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->first.index, 2u);
}

}  // namespace
}  // namespace cubemap_slam
