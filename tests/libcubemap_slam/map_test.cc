#include "cubemap_slam/map/map.h"

#include "cubemap_slam/map/covisibility_graph.h"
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

// A keyframe's partner cameras (a rig): one keyframe per camera attached to it, moved with
// it and removed with it; a second partner of one camera, or a partner of a partner, refused.
TEST(Map, PartnerKeyframesFollowTheirBase) {
  Map map;
  const KeyFrameId base = map.add_keyframe(3, 0.3, cubemap::Rigid3d(), features(20));
  const MapId first = map.active_map();
  EXPECT_FALSE(map.is_metric(first));  // camera 0 alone: no unit
  const cubemap::Rigid3d left(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1, 0, 0));
  const cubemap::Rigid3d right(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY())),
                               Eigen::Vector3d(-0.05, 0, 0.04));
  const KeyFrameId one = map.add_partner_keyframe(base, 1, left, features(20));
  const KeyFrameId two = map.add_partner_keyframe(base, 2, right, features(20));
  EXPECT_THROW(map.add_partner_keyframe(base, 2, right, features(20)), std::invalid_argument);
  EXPECT_THROW(map.add_partner_keyframe(base, 0, right, features(20)), std::invalid_argument);
  EXPECT_THROW(map.add_partner_keyframe(one, 3, right, features(20)), std::invalid_argument);
  EXPECT_EQ(map.keyframe(base)->rig_partners, (std::vector<KeyFrameId>{one, two}));
  EXPECT_TRUE(map.is_metric(first));  // a partner's fixed pose on its base gives the unit
  const MapId second = map.start_new_map();
  map.add_keyframe(4, 0.4, cubemap::Rigid3d(), features(20));
  EXPECT_FALSE(map.is_metric(second));
  EXPECT_TRUE(map.is_metric(first));
  EXPECT_EQ(map.keyframe(two)->camera, 2u);
  EXPECT_EQ(map.keyframe(two)->rig_base, base);
  EXPECT_EQ(map.keyframe(two)->frame_index, 3u);
  const cubemap::Rigid3d moved(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())),
                               Eigen::Vector3d(1, 2, 3));
  map.set_keyframe_pose(base, moved);
  for (const auto& [id, from_base] : {std::pair{one, left}, std::pair{two, right}}) {
    const cubemap::Rigid3d expected = from_base * moved;
    EXPECT_LT((map.keyframe(id)->cam_from_world.translation - expected.translation).norm(), 1e-12);
    EXPECT_LT(map.keyframe(id)->cam_from_world.rotation.angularDistance(expected.rotation), 1e-12);
  }
  map.remove_keyframe(one);  // a partner alone: its base forgets it
  EXPECT_EQ(map.keyframe(base)->rig_partners, (std::vector<KeyFrameId>{two}));
  map.remove_keyframe(base);  // the base: its partners go with it
  EXPECT_FALSE(map.keyframe(two));
  EXPECT_EQ(map.num_keyframes(), 1u);
  EXPECT_FALSE(map.is_metric(first));
}

// The link a relocalization left (KeyFrame::relocalized_against) survives culling: a keyframe
// relocalized against a removed one goes on from the removed one's parent; a removed
// relocalized keyframe hands its link to the next keyframe made.
TEST(Map, RelocalizationLinksSurviveRemoval) {
  Map map;
  for (int k = 0; k < 3; ++k) map.add_keyframe(k, k, cubemap::Rigid3d(), features(100));
  const KeyFrameId relocalized =
      map.add_keyframe_with_points(3, 3.0, cubemap::Rigid3d(), features(100), {}, KeyFrameId{2});
  const KeyFrameId next = map.add_keyframe(4, 4.0, cubemap::Rigid3d(), features(100));
  const KeyFrameId unknown =
      map.add_keyframe_with_points(5, 5.0, cubemap::Rigid3d(), features(100), {}, KeyFrameId{99});
  EXPECT_FALSE(map.keyframe(unknown)->relocalized_against.has_value());  // no such keyframe
  // 1 shares 30 points with 2, 20 with 0: 2's parent is 1.
  auto share = [&](KeyFrameId x, KeyFrameId y, int n, size_t offset) {
    for (int i = 0; i < n; ++i) {
      const MapPointId p = map.add_map_point(Eigen::Vector3d::Zero(), x);
      map.add_observation(p, x, offset + i);
      map.add_observation(p, y, offset + i);
    }
  };
  share(0, 1, 20, 0);
  share(1, 2, 30, 20);
  for (KeyFrameId k = 0; k < 3; ++k) map.update_connections(k);
  ASSERT_EQ(map.keyframe(2)->parent, std::optional<KeyFrameId>(1));
  EXPECT_EQ(map.pose_graph()[relocalized].relocalized_against, std::optional<KeyFrameId>(2));
  map.remove_keyframe(2);
  EXPECT_EQ(map.keyframe(relocalized)->relocalized_against, std::optional<KeyFrameId>(1));
  map.remove_keyframe(relocalized);
  EXPECT_EQ(map.keyframe(next)->relocalized_against, std::optional<KeyFrameId>(1));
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

TEST(Map, FuseObservationLinksOrMergesIntoTheBetterObservedPoint) {
  Map map;
  std::vector<KeyFrameId> kfs;
  for (int k = 0; k < 3; ++k)
    kfs.push_back(map.add_keyframe(k, k, cubemap::Rigid3d(), features(10)));
  const MapPointId seen_twice = map.add_map_point({1, 2, 3}, kfs[0]);
  map.add_observation(seen_twice, kfs[0], 0);
  map.add_observation(seen_twice, kfs[1], 0);
  const MapPointId seen_once = map.add_map_point({1, 2, 3.1}, kfs[2]);
  map.add_observation(seen_once, kfs[2], 4);
  map.add_tracking_counts({seen_once, seen_once}, {seen_once});
  // A free keypoint gains the point.
  EXPECT_TRUE(map.fuse_observation(seen_once, kfs[1], 5));
  EXPECT_EQ(map.map_point(seen_once)->observations.size(), 2u);
  // Keypoint 0 of kf 1 holds seen_twice: the two merge into the one with more observations
  // (a tie keeps the one already there), its keyframes keep their keypoints.
  EXPECT_FALSE(map.fuse_observation(seen_twice, kfs[0], 0));  // already that point
  EXPECT_TRUE(map.fuse_observation(seen_once, kfs[1], 0));
  ASSERT_FALSE(map.map_point(seen_once));
  const MapPoint merged = *map.map_point(seen_twice);
  EXPECT_EQ(merged.observations.size(), 3u);
  EXPECT_EQ(merged.observations.at(kfs[2]), 4u);
  EXPECT_EQ(merged.observations.at(kfs[1]), 0u);
  EXPECT_EQ(map.keyframe(kfs[1])->points[5], kNoMapPoint);  // its second link was dropped
  EXPECT_EQ(merged.visible, 1u + 3u);
  EXPECT_EQ(merged.found, 1u + 2u);
  EXPECT_EQ(map.num_points_with_observations(kfs[2], 3), 1u);
  const std::map<KeyFrameId, int> counts = map.observation_counts({seen_twice, seen_once});
  EXPECT_EQ(counts, (std::map<KeyFrameId, int>{{kfs[0], 1}, {kfs[1], 1}, {kfs[2], 1}}));
  const auto views = map.tracking_views({seen_once, seen_twice});
  ASSERT_EQ(views.size(), 1u);
  EXPECT_EQ(views[0].id, seen_twice);
}

TEST(Map, StrongestObserversAndTheirNeighbours) {
  Map map;
  std::vector<KeyFrameId> kfs;
  for (int k = 0; k < 4; ++k)
    kfs.push_back(map.add_keyframe(k, k, cubemap::Rigid3d(), features(100)));
  // Points 0-4 seen by kf0 and kf1, points 0-2 by kf2 and by kf3 too.
  std::vector<MapPointId> points;
  for (size_t i = 0; i < 5; ++i) {
    points.push_back(map.add_map_point(Eigen::Vector3d::Zero(), kfs[0]));
    map.add_observation(points.back(), kfs[0], i);
    map.add_observation(points.back(), kfs[1], i);
    if (i < 3) {
      map.add_observation(points.back(), kfs[3], i);
      map.add_observation(points.back(), kfs[2], i);
    }
  }
  for (KeyFrameId kf : kfs) map.update_connections(kf, 1);
  EXPECT_EQ(map.observers_of(points, {kfs[0]}), (std::vector<KeyFrameId>{1, 2, 3}));
  // Two of them: kf1 sees five, kf2 and kf3 three each (the tie goes to the lower id).
  EXPECT_EQ(map.observers_of(points, {kfs[0]}, 2), (std::vector<KeyFrameId>{1, 2}));
  EXPECT_EQ(map.observers_of(points, {kfs[1]}, 1), (std::vector<KeyFrameId>{0}));
  EXPECT_TRUE(map.observers_of(points, {}, 0).empty());
  // Neighbours of several keyframes at once: each one's best, in the order asked.
  std::vector<KeyFrameId> expected;
  for (KeyFrameId kf : {kfs[2], kfs[0]})
    for (KeyFrameId n : map.best_covisible(kf, 2)) expected.push_back(n);
  EXPECT_EQ(map.best_covisible_of({kfs[2], 99, kfs[0]}, 2), expected);
  EXPECT_EQ(map.best_covisible(kfs[0], 2), (std::vector<KeyFrameId>{1, 2}));
}

TEST(Map, PointsOfAreDistinctAndAscending) {
  Map map;
  const KeyFrameId a = map.add_keyframe(0, 0, cubemap::Rigid3d(), features(300));
  const KeyFrameId b = map.add_keyframe(1, 1, cubemap::Rigid3d(), features(300));
  std::vector<MapPointId> dense, sparse;
  for (size_t i = 0; i < 300; ++i) {
    const MapPointId p = map.add_map_point(Eigen::Vector3d::Zero(), a);
    // a: every point, in the reverse order of their ids; b: every 100th.
    map.add_observation(p, a, 299 - i);
    if (i % 100 == 0) {
      map.add_observation(p, b, i / 100);
      sparse.push_back(p);
    }
    dense.push_back(p);
  }
  EXPECT_EQ(map.points_of({a, b}), dense);   // many ids over a short range
  EXPECT_EQ(map.points_of({b, b}), sparse);  // few ids far apart
  EXPECT_TRUE(map.points_of({}).empty());
}

TEST(Map, PointTracksInTheOrderAskedWithObservationsByKeyframe) {
  Map map;
  const KeyFrameId a = map.add_keyframe(0, 0.0, cubemap::Rigid3d(), features(20));
  const KeyFrameId b = map.add_keyframe(1, 0.1, cubemap::Rigid3d(), features(20));
  const MapPointId p = map.add_map_point(Eigen::Vector3d(1, 2, 3), b);
  const MapPointId q = map.add_map_point(Eigen::Vector3d(4, 5, 6), a);
  map.add_observation(p, b, 3);
  map.add_observation(p, a, 5);
  map.add_observation(q, a, 7);
  const std::vector<PointTrack> tracks = map.point_tracks({q, 999, p});
  ASSERT_EQ(tracks.size(), 2u);  // 999 does not exist
  EXPECT_EQ(tracks[0].id, q);
  EXPECT_EQ(tracks[0].position, Eigen::Vector3d(4, 5, 6));
  ASSERT_EQ(tracks[1].observations.size(), 2u);
  EXPECT_EQ(tracks[1].observations[0], std::make_pair(a, size_t{5}));
  EXPECT_EQ(tracks[1].observations[1], std::make_pair(b, size_t{3}));
}

TEST(Map, RemovedKeyframePoseFollowsItsParent) {
  Map map;
  const cubemap::Rigid3d p0(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0));
  const cubemap::Rigid3d p1(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())),
                            Eigen::Vector3d(0.3, 0, 0));
  const cubemap::Rigid3d p2(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY())),
                            Eigen::Vector3d(0.6, 0.1, 0));
  const KeyFrameId a = map.add_keyframe(0, 0, p0, features(40));
  const KeyFrameId b = map.add_keyframe(1, 1, p1, features(40));
  const KeyFrameId c = map.add_keyframe(2, 2, p2, features(40));
  for (size_t k = 0; k < 20; ++k) {
    const MapPointId p = map.add_map_point({0, 0, 1.0 + k}, a);
    for (KeyFrameId kf : {a, b, c}) map.add_observation(p, kf, k);
  }
  for (KeyFrameId kf : {a, b, c}) map.update_connections(kf);
  EXPECT_DOUBLE_EQ(map.share_observed_elsewhere(b, 2), 1.0);
  EXPECT_DOUBLE_EQ(map.share_observed_elsewhere(b, 3), 0.0);
  map.remove_keyframe(c);  // parent: a or b
  map.remove_keyframe(b);  // c's chain now ends at a
  const cubemap::Rigid3d moved(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())),
                               Eigen::Vector3d(1, 2, 3));
  map.set_keyframe_pose(a, moved * p0);
  for (const auto& [id, pose] : {std::pair{b, p1}, std::pair{c, p2}}) {
    const auto resolved = map.keyframe_pose(id);
    ASSERT_TRUE(resolved);
    const cubemap::Rigid3d expected = pose * p0.inverse() * moved * p0;
    EXPECT_LT((resolved->translation - expected.translation).norm(), 1e-12);
    EXPECT_LT(cubemap::rotation_angle_between(resolved->rotation, expected.rotation), 1e-12);
  }
  EXPECT_FALSE(map.keyframe_pose(99));
}

TEST(TrackingPointView, PredictsTheLevelFromTheDistance) {
  TrackingPointView v;
  v.level = 2;
  v.level_distance = 4.0;
  EXPECT_EQ(v.predicted_level(4.0, 1.2, 8), 2);
  EXPECT_EQ(v.predicted_level(4.0 / (1.2 * 1.2), 1.2, 8), 4);  // nearer: coarser level
  EXPECT_EQ(v.predicted_level(4.0 * 1.2, 1.2, 8), 1);          // farther: finer level
  EXPECT_EQ(v.predicted_level(100.0, 1.2, 8), 0);              // clamped
  EXPECT_EQ(v.predicted_level(0.01, 1.2, 8), 7);
  // The map records the distance with the first observation.
  Map map;
  const cubemap::Rigid3d cam_from_world(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -1));
  const KeyFrameId kf = map.add_keyframe(0, 0, cam_from_world, features(5));
  const MapPointId p = map.add_map_point({0, 0, 3}, kf);  // 2 from the centre (0, 0, 1)
  map.add_observation(p, kf, 2);
  EXPECT_DOUBLE_EQ(map.tracking_views({p})[0].level_distance, 2.0);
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

// The atlas: keyframes go to the active map; a new map leaves the old one as it was; a map is
// listed, removed and moved into another as a whole, removed keyframes with it.
TEST(Map, AtlasMapsHoldTheirKeyframesAndPoints) {
  Map map;
  EXPECT_EQ(map.active_map(), 0u);
  const KeyFrameId a = map.add_keyframe(0, 0.0, cubemap::Rigid3d(), features(20));
  const KeyFrameId b = map.add_keyframe(1, 0.1, cubemap::Rigid3d(), features(20));
  const MapPointId pa = map.add_map_point(Eigen::Vector3d(0, 0, 1), a);
  map.add_observation(pa, a, 0);
  map.add_observation(pa, b, 0);
  map.update_connections(b, 1);
  EXPECT_EQ(map.start_new_map(), 1u);
  EXPECT_EQ(map.active_map(), 1u);
  const KeyFrameId c = map.add_keyframe(2, 0.2, cubemap::Rigid3d(), features(20));
  const KeyFrameId d = map.add_keyframe(3, 0.3, cubemap::Rigid3d(), features(20));
  const KeyFrameId e = map.add_keyframe(4, 0.4, cubemap::Rigid3d(), features(20));
  for (size_t k = 0; k < 2; ++k) {
    const MapPointId p = map.add_map_point(Eigen::Vector3d(1, 0, 1), c);
    map.add_observation(p, c, k);
    map.add_observation(p, d, k);
    map.add_observation(p, e, k);
  }
  map.update_connections(d, 1);
  map.update_connections(e, 1);
  EXPECT_EQ(map.map_ids(), (std::vector<MapId>{0, 1}));
  EXPECT_EQ(map.keyframe_ids(0), (std::vector<KeyFrameId>{a, b}));
  EXPECT_EQ(map.keyframe_ids(1), (std::vector<KeyFrameId>{c, d, e}));
  EXPECT_EQ(map.num_keyframes(1), 3u);
  EXPECT_EQ(map.num_map_points(0), 1u);
  EXPECT_EQ(map.num_map_points(1), 2u);
  EXPECT_EQ(map.pose_graph(1).size(), 3u);
  EXPECT_EQ(map.pose_graph(1).front().map, 1u);
  EXPECT_EQ(map.map_of(c), std::optional<MapId>(1));
  map.remove_keyframe(d);  // a removed keyframe stays in its map
  EXPECT_EQ(map.map_of(d), std::optional<MapId>(1));
  EXPECT_THROW(map.set_active_map(5), std::invalid_argument);
  map.set_active_map(0);
  EXPECT_EQ(map.add_keyframe(5, 0.5, cubemap::Rigid3d(), features(20)), 5u);
  EXPECT_EQ(map.map_of(5), std::optional<MapId>(0));
  // A merge: map 1's keyframes (the removed one too) join map 0.
  map.set_active_map(1);
  map.move_to_map(1, 0);
  EXPECT_EQ(map.active_map(), 0u);
  EXPECT_EQ(map.map_ids(), std::vector<MapId>{0});
  EXPECT_EQ(map.map_of(d), std::optional<MapId>(0));
  EXPECT_EQ(map.num_keyframes(0), 5u);
  // A young map discarded: only its keyframes and points go.
  EXPECT_EQ(map.start_new_map(), 2u);
  const KeyFrameId f = map.add_keyframe(6, 0.6, cubemap::Rigid3d(), features(20));
  const MapPointId pf = map.add_map_point(Eigen::Vector3d(0, 1, 1), f);
  map.add_observation(pf, f, 0);
  map.remove_map(2);
  EXPECT_FALSE(map.has_keyframe(f));
  EXPECT_FALSE(map.map_point(pf).has_value());
  EXPECT_FALSE(map.map_of(f).has_value());
  EXPECT_EQ(map.num_keyframes(), 5u);
  EXPECT_EQ(map.num_map_points(), 3u);
  EXPECT_EQ(map.start_new_map(), 3u);  // ids are not reused
}

// The parts on their own: the tables keep observations both ways, the graph hands a removed
// keyframe's children and relocalization link on, the log places a removed keyframe.
TEST(MapParts, StoreGraphAndLogKeepTheirLinks) {
  MapStore store;
  std::vector<KeyFrameId> kfs;
  for (int i = 0; i < 3; ++i) {
    KeyFrame kf;
    kf.features = features(20);
    kf.cam_from_world.translation = Eigen::Vector3d(-i, 0, 0);  // centres at x = 0, 1, 2
    kfs.push_back(store.add_keyframe(kf));
  }
  const MapPointId p = store.add_point(Eigen::Vector3d(0, 0, 5), kfs[0]);
  const MapPointId q = store.add_point(Eigen::Vector3d(1, 0, 5), kfs[1]);
  EXPECT_TRUE(store.can_link(p, kfs[0], 3));
  store.link(p, kfs[0], 3);
  EXPECT_FALSE(store.can_link(p, kfs[0], 4));  // kf 0 observes p already
  EXPECT_FALSE(store.can_link(q, kfs[0], 3));  // keypoint 3 is taken
  store.link(p, kfs[1], 5);
  store.link(q, kfs[1], 6);
  store.link(q, kfs[2], 7);
  store.link(p, kfs[2], 8);
  // Merging q into p: kf 1 and 2 observe p already, so q's observations are dropped.
  store.merge_points(p, q);
  EXPECT_FALSE(store.find_point(q));
  EXPECT_EQ(store.keyframe(kfs[1]).points[6], kNoMapPoint);
  EXPECT_EQ(store.point(p).observations.size(), 3u);
  EXPECT_EQ(store.point(p).visible, 2u);  // the tracking counts add up
  for (KeyFrameId kf : kfs) update_connections(store, kf, 1);
  EXPECT_EQ(store.keyframe(kfs[1]).parent, kfs[0]);
  EXPECT_EQ(store.keyframe(kfs[2]).parent, kfs[0]);  // equal weights: the lowest id
  store.keyframe(kfs[2]).parent = kfs[1];            // a chain 0 <- 1 <- 2
  store.keyframe(kfs[0]).children.erase(kfs[2]);
  store.keyframe(kfs[1]).children.insert(kfs[2]);
  store.keyframe(kfs[1]).relocalized_against = kfs[0];
  CorrectionLog log;
  detach_keyframe(store, kfs[1]);
  log.retire(store, store.keyframe(kfs[1]));
  store.remove_keyframe(kfs[1]);
  EXPECT_EQ(store.keyframe(kfs[2]).parent, kfs[0]);               // its child went to its parent
  EXPECT_EQ(store.keyframe(kfs[2]).relocalized_against, kfs[0]);  // the link handed on
  EXPECT_EQ(store.keyframe(kfs[0]).covisibility.count(kfs[1]), 0u);
  EXPECT_EQ(store.point(p).observations.size(), 2u);
  // A correction moves keyframe 0 by 1 m along z: the removed keyframe follows it.
  MapCorrection c;
  cubemap::Rigid3d after = store.keyframe(kfs[0]).cam_from_world;
  after.translation.z() -= 1.0;
  c.keyframes[kfs[0]] = {store.keyframe(kfs[0]).cam_from_world, after, 1.0};
  EXPECT_EQ(log.apply(store, c), 1u);
  EXPECT_EQ(log.count(), 1u);
  const auto placed = log.placement(store, kfs[1]);
  ASSERT_TRUE(placed);
  EXPECT_NEAR((placed->cam_from_world.inverse().translation - Eigen::Vector3d(1, 0, 1)).norm(), 0.0,
              1e-12);
  EXPECT_EQ(log.retired_map(kfs[1]), MapId{0});
  EXPECT_FALSE(log.placement(store, 99));
}

}  // namespace
}  // namespace cubemap_slam
