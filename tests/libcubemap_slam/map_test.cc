#include "cubemap_slam/map/map.h"

#include "cubemap_slam/map/frame.h"

#include <gtest/gtest.h>

#include <thread>

namespace cubemap_slam {
namespace {

std::shared_ptr<const FrameFeatures> features(size_t n) {
  std::vector<FaceKeypoint> keypoints(n);
  cv::Mat descriptors(static_cast<int>(n), 32, CV_8UC1);
  for (size_t i = 0; i < n; ++i)
    descriptors.row(static_cast<int>(i)).setTo(static_cast<int>(i % 256));
  return std::make_shared<FrameFeatures>(std::move(keypoints), descriptors, 6, 100);
}

TEST(Map, IdsObservationsAndExplicitRemoval) {
  Map map;
  const KeyFrameId a = map.add_keyframe(0, 0.0, cubemap::Rigid3d(), features(50));
  const KeyFrameId b = map.add_keyframe(5, 0.5, cubemap::Rigid3d(), features(50));
  EXPECT_EQ(a, 0u);
  EXPECT_EQ(b, 1u);
  const MapPointId p = map.add_map_point(Eigen::Vector3d(1, 2, 3), a);
  map.add_observation(p, a, 7);
  map.add_observation(p, b, 9);
  EXPECT_EQ(map.keyframe(a)->points[7], p);
  EXPECT_EQ(map.map_point(p)->observations.at(b), 9u);
  EXPECT_EQ(map.map_point(p)->descriptor[0], 7);                      // from the first observation
  EXPECT_THROW(map.add_observation(p, a, 8), std::invalid_argument);  // already observed by a
  EXPECT_THROW(map.add_observation(p, a, 999), std::invalid_argument);  // no such keypoint
  EXPECT_THROW(map.add_observation(42, a, 1), std::invalid_argument);   // no such point
  map.erase_observation(p, a);
  EXPECT_EQ(map.keyframe(a)->points[7], kNoMapPoint);
  EXPECT_TRUE(map.map_point(p));
  map.erase_observation(p, b);  // the last one: the point goes
  EXPECT_FALSE(map.map_point(p));
  EXPECT_EQ(map.num_map_points(), 0u);
  // Ids are never reused.
  EXPECT_EQ(map.add_map_point(Eigen::Vector3d::Zero(), a), p + 1);
  map.remove_map_point(p + 1);
  EXPECT_EQ(map.num_map_points(), 0u);
}

TEST(Map, CovisibilityAndSpanningTreeSurviveRemoval) {
  Map map;
  std::vector<KeyFrameId> kfs;
  for (int k = 0; k < 3; ++k)
    kfs.push_back(map.add_keyframe(k, k, cubemap::Rigid3d(), features(100)));
  // 0-1 share 30 points, 1-2 share 20, 0-2 share 5.
  auto share = [&](KeyFrameId x, KeyFrameId y, int n, size_t offset) {
    for (int i = 0; i < n; ++i) {
      const MapPointId p = map.add_map_point(Eigen::Vector3d::Zero(), x);
      map.add_observation(p, x, offset + i);
      map.add_observation(p, y, offset + i);
    }
  };
  share(kfs[0], kfs[1], 30, 0);
  share(kfs[1], kfs[2], 20, 30);
  share(kfs[0], kfs[2], 5, 60);
  for (KeyFrameId k : kfs) map.update_connections(k);
  EXPECT_EQ(map.keyframe(kfs[0])->covisibility.at(kfs[1]), 30);
  EXPECT_EQ(map.keyframe(kfs[2])->covisibility.count(kfs[0]), 0u);  // below 15 shared
  EXPECT_EQ(map.best_covisible(kfs[1], 1), std::vector<KeyFrameId>{kfs[0]});
  EXPECT_EQ(map.keyframe(kfs[1])->parent, kfs[0]);
  EXPECT_EQ(map.keyframe(kfs[2])->parent, kfs[1]);
  map.remove_keyframe(kfs[1]);
  EXPECT_FALSE(map.keyframe(kfs[1]));
  EXPECT_EQ(map.keyframe(kfs[2])->parent, kfs[0]);  // moved to the grandparent
  EXPECT_EQ(map.keyframe(kfs[0])->children, std::set<KeyFrameId>{kfs[2]});
  EXPECT_EQ(map.keyframe(kfs[0])->covisibility.count(kfs[1]), 0u);
  // Points keep their other observation (culling weak points is local mapping's job).
  EXPECT_EQ(map.num_map_points(), 55u);
  size_t single = 0;
  for (MapPointId p : map.map_point_ids()) {
    const auto observations = map.map_point(p)->observations;
    EXPECT_EQ(observations.count(kfs[1]), 0u);
    single += observations.size() == 1;
  }
  EXPECT_EQ(single, 50u);
}

TEST(Frame, StartsUnmatchedAndUntracked) {
  Frame frame(12, 0.4, features(30));
  EXPECT_EQ(frame.points.size(), 30u);
  EXPECT_EQ(frame.num_matched(), 0u);
  EXPECT_FALSE(frame.cam_from_world);
  frame.points[3] = 7;
  EXPECT_EQ(frame.num_matched(), 1u);
}

TEST(Map, SafeFromTwoThreads) {
  Map map;
  const KeyFrameId root = map.add_keyframe(0, 0.0, cubemap::Rigid3d(), features(2000));
  auto worker = [&](size_t offset) {
    for (size_t i = 0; i < 1000; ++i) {
      const KeyFrameId kf = map.add_keyframe(i, i, cubemap::Rigid3d(), features(4));
      const MapPointId p = map.add_map_point(Eigen::Vector3d::Constant(i), root);
      map.add_observation(p, root, offset + i);
      map.add_observation(p, kf, 0);
      map.update_connections(kf, 1);
      map.best_covisible(root, 5);
      if (i % 3 == 0) map.remove_keyframe(kf);
    }
  };
  std::thread t1(worker, 0), t2(worker, 1000);
  t1.join();
  t2.join();
  EXPECT_EQ(map.num_keyframes(), 1u + 2 * 666);
  EXPECT_EQ(map.num_map_points(), 2000u);
}

}  // namespace
}  // namespace cubemap_slam
