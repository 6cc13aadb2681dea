// Local mapping units on synthetic features: keypoints are exact projections of known
// points onto the cube faces, each point with its own random descriptor, so that what
// triangulation, fusion and culling should do is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/mapping/map_culling.h"
#include "cubemap_slam/mapping/point_creation.h"
#include "cubemap_slam/mapping/point_fusion.h"
#include "cubemap_slam/trajectory_recorder.h"
#include "support/synthetic_views.h"
#include "test_support/sanitizers.h"

namespace cubemap_slam {
namespace {

#if defined(CUBEMAP_THREAD_SANITIZER)
// OpenCV's TBB workers are not instrumented, so ThreadSanitizer cannot see their
// synchronisation: under it, OpenCV runs on the calling thread.
const bool kOpenCvOnCallingThread = (cv::setNumThreads(0), true);
#endif

using test::camera_at;
using test::observe;
using test::World;

class LocalMappingTest : public ::testing::Test {
 protected:
  LocalMappingTest()
      : rig_(Rig::cube(cubemap::lafida_cam0_camera(), 400, 24)),
        world_(test::random_shell_world(800, 7)) {}

  KeyFrameId add_keyframe(const cubemap::Rigid3d& pose, std::vector<size_t>* truth) {
    auto features = observe(rig_, world_, pose, truth);
    return map_.add_keyframe(map_.num_keyframes(), 0.1 * map_.num_keyframes(), pose, features);
  }

  Rig rig_;
  World world_;
  Map map_;
  FeatureNoise noise_;
};

TEST_F(LocalMappingTest, TriangulationRecoversThePointsBetweenTwoKeyframes) {
  std::vector<size_t> truth1, truth2;
  const KeyFrameId a = add_keyframe(camera_at({0, 0, 0}, 0.0), &truth1);
  const KeyFrameId b = add_keyframe(camera_at({0.4, 0.05, 0.2}, 0.3), &truth2);
  // The neighbour needs a scene depth: one existing point it observes.
  const MapPointId anchor = map_.add_map_point(world_.points[truth2[0]], b);
  map_.add_observation(anchor, b, 0);

  const std::vector<MapPointId> created = create_map_points(map_, rig_, a, {b}, noise_);
  // Points both see, minus those too close to the baseline's direction (low parallax).
  size_t seen_by_both = 0;
  for (size_t i : truth1) seen_by_both += std::count(truth2.begin(), truth2.end(), i);
  EXPECT_GT(created.size(), 0.8 * seen_by_both);
  EXPECT_LE(created.size(), seen_by_both);
  size_t wrong = 0;
  for (MapPointId id : created) {
    const MapPoint p = *map_.map_point(id);
    ASSERT_EQ(p.observations.size(), 2u);
    const size_t k1 = p.observations.at(a), k2 = p.observations.at(b);
    EXPECT_EQ(truth1[k1], truth2[k2]) << "a wrong match became a point";
    wrong += (p.position - world_.points[truth1[k1]]).norm() > 1e-6;
  }
  EXPECT_EQ(wrong, 0u);  // exact pixels: the exact points
}

TEST_F(LocalMappingTest, TriangulationKeepsOnlyPointsWhoseDistancesAgreeWithTheirLevels) {
  // Keyframe b's keypoints are all moved to pyramid level 3 (a's stay at 0): a point seen at
  // level 3 in b must be about 1.2^3 = 1.73 times closer to b than to a, within the tolerance
  // of 1.5 x 1.2: its distance from b at most 1.8 / 1.2^3 = 1.042 times its distance from a.
  std::vector<size_t> truth1, truth2;
  const KeyFrameId a = add_keyframe(camera_at({0, 0, 0}, 0.0), &truth1);
  const cubemap::Rigid3d pose_b = camera_at({1.0, 0.0, 0.5}, 0.3);
  auto at_level_0 = observe(rig_, world_, pose_b, &truth2);
  std::vector<FaceKeypoint> keypoints = at_level_0->keypoints();
  for (FaceKeypoint& k : keypoints) k.level = 3;
  auto at_level_3 = std::make_shared<const FrameFeatures>(keypoints, at_level_0->descriptors(),
                                                          static_cast<int>(rig_.faces().size()),
                                                          rig_.faces().front().width);
  const KeyFrameId b = map_.add_keyframe(1, 0.1, pose_b, at_level_3);
  const MapPointId anchor = map_.add_map_point(world_.points[truth2[0]], b);
  map_.add_observation(anchor, b, 0);

  const Eigen::Vector3d centre_a = Eigen::Vector3d::Zero(), centre_b(1.0, 0.0, 0.5);
  const double bound = 1.5 * 1.2 / std::pow(1.2, 3);
  auto distance_ratio = [&](const Eigen::Vector3d& p) {
    return (p - centre_b).norm() / (p - centre_a).norm();
  };
  size_t farther_from_b = 0;  // seen by both, but their distances disagree with the levels
  for (size_t i : truth1) {
    if (std::count(truth2.begin(), truth2.end(), i) && distance_ratio(world_.points[i]) > bound)
      ++farther_from_b;
  }
  const std::vector<MapPointId> created = create_map_points(map_, rig_, a, {b}, noise_);
  EXPECT_GT(farther_from_b, 73u);   // measured 219
  EXPECT_GT(created.size(), 132u);  // measured 396
  for (MapPointId id : created)
    EXPECT_LE(distance_ratio(map_.map_point(id)->position), bound + 1e-9);
}

TEST_F(LocalMappingTest, EpipolarCheckRejectsADescriptorTwinOffTheEpipolarCurve) {
  // Two keyframes see different points carrying the same descriptors: every candidate
  // passes the descriptor test, none the sin-theta epipolar test (or, rarely by chance,
  // triangulation's reprojection test).
  std::vector<size_t> truth1, truth2;
  const KeyFrameId a = add_keyframe(camera_at({0, 0, 0}, 0.0), &truth1);
  World shuffled = world_;
  std::mt19937 rng(3);
  std::shuffle(shuffled.points.begin(), shuffled.points.end(), rng);
  const cubemap::Rigid3d pose_b = camera_at({0.4, 0.0, 0.2}, 0.2);
  auto features = observe(rig_, shuffled, pose_b, &truth2);
  const KeyFrameId b = map_.add_keyframe(1, 0.1, pose_b, features);
  const MapPointId anchor = map_.add_map_point(shuffled.points[truth2[0]], b);
  map_.add_observation(anchor, b, 0);
  const auto metric =
      cubemap::make_inlier_metric(cubemap::InlierMetricKind::kSinTheta, rig_.faces());
  const auto matches = match_for_triangulation(*map_.keyframe(a), *map_.keyframe(b), *metric, {});
  EXPECT_LT(matches.size(), 0.02 * truth1.size());
}

TEST_F(LocalMappingTest, FusionMergesDuplicatesAndAddsMissingObservations) {
  std::vector<size_t> truth1, truth2;
  const KeyFrameId a = add_keyframe(camera_at({0, 0, 0}, 0.0), &truth1);
  const KeyFrameId b = add_keyframe(camera_at({0.3, 0.0, 0.1}, 0.2), &truth2);
  // Each keyframe got its own copy of every point it sees; half of b's copies are missing.
  std::map<size_t, MapPointId> in_a;
  for (size_t k = 0; k < truth1.size(); ++k) {
    const MapPointId p = map_.add_map_point(world_.points[truth1[k]], a);
    map_.add_observation(p, a, k);
    in_a[truth1[k]] = p;
  }
  size_t duplicates = 0, shared = 0;
  for (size_t k = 0; k < truth2.size(); ++k) {
    if (!in_a.count(truth2[k])) continue;
    ++shared;
    if (k % 2) continue;
    const MapPointId p =
        map_.add_map_point(world_.points[truth2[k]] + Eigen::Vector3d(0.001, 0, 0), b);
    map_.add_observation(p, b, k);
    ++duplicates;
  }
  const size_t before = map_.num_map_points();
  const size_t fused = fuse_with_neighbours(map_, rig_, b, {a}, noise_);
  EXPECT_EQ(before - map_.num_map_points(), duplicates);  // every duplicate merged
  EXPECT_GE(fused, shared);
  // Now every point both see is one map point observed by both, at the right keypoints.
  const KeyFrame kb = *map_.keyframe(b);
  size_t linked = 0;
  for (size_t k = 0; k < truth2.size(); ++k) {
    if (!in_a.count(truth2[k])) continue;
    ASSERT_NE(kb.points[k], kNoMapPoint);
    const MapPoint p = *map_.map_point(kb.points[k]);
    EXPECT_EQ(truth1[p.observations.at(a)], truth2[k]);
    ++linked;
  }
  EXPECT_EQ(linked, shared);
}

TEST_F(LocalMappingTest, RecentPointsCulledWhenTooFewKeyframesObserveThem) {
  std::vector<size_t> truth;
  const KeyFrameId a = add_keyframe(camera_at({0, 0, 0}, 0.0), &truth);
  const KeyFrameId b = add_keyframe(camera_at({0.1, 0, 0}, 0.0), &truth);
  const KeyFrameId c = add_keyframe(camera_at({0.2, 0, 0}, 0.0), &truth);
  std::vector<RecentPoint> recent;
  const MapPointId weak = map_.add_map_point({0, 0, 4}, a);
  map_.add_observation(weak, a, 0);
  map_.add_observation(weak, b, 0);
  const MapPointId strong = map_.add_map_point({0, 0, 5}, a);
  for (KeyFrameId kf : {a, b, c}) map_.add_observation(strong, kf, 1);
  const MapPointId unfound = map_.add_map_point({0, 0, 6}, a);
  for (KeyFrameId kf : {a, b, c}) map_.add_observation(unfound, kf, 2);
  map_.add_tracking_counts(std::vector<MapPointId>(10, unfound), {});  // found 1 of 11
  recent = {{weak, 0}, {strong, 0}, {unfound, 0}};
  EXPECT_EQ(cull_recent_points(map_, recent, 1), 1u);  // too soon for the observation rule
  EXPECT_FALSE(map_.map_point(unfound));
  EXPECT_EQ(cull_recent_points(map_, recent, 2), 1u);  // two keyframes on: weak goes
  EXPECT_FALSE(map_.map_point(weak));
  EXPECT_TRUE(map_.map_point(strong));
  cull_recent_points(map_, recent, 3);
  EXPECT_TRUE(recent.empty());  // watched long enough
}

TEST_F(LocalMappingTest, RedundantKeyframeIsCulledAndItsFramesStayOnTheTrajectory) {
  std::vector<size_t> truth;
  std::vector<KeyFrameId> kfs;
  for (int i = 0; i < 5; ++i) kfs.push_back(add_keyframe(camera_at({0.1 * i, 0, 0}, 0.0), &truth));
  // Keyframe 2's points: every one is seen by all five keyframes (at the same keypoint
  // index, the features being alike enough for the test).
  for (size_t k = 0; k < 50; ++k) {
    const MapPointId p = map_.add_map_point(world_.points[k], kfs[0]);
    for (KeyFrameId kf : kfs) map_.add_observation(p, kf, k);
  }
  for (KeyFrameId kf : kfs) map_.update_connections(kf);
  TrajectoryRecorder recorder;
  TrackedFrame f;
  f.index = 7;
  f.timestamp = 0.7;
  f.state = TrackingState::kOk;
  const cubemap::Rigid3d cam_from_ref(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(0.01, 0.02, 0.03));
  f.cam_from_world = cam_from_ref * map_.keyframe(kfs[2])->cam_from_world;
  f.reference = kfs[2];
  f.cam_from_reference = cam_from_ref;
  recorder.record(f);

  // A partner camera's keyframe beside keyframe 2 (a rig) goes with it, and is reported.
  const KeyFrameId partner = map_.add_partner_keyframe(
      kfs[2], 1, cubemap::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1, 0, 0)),
      map_.keyframe(kfs[2])->features);

  const auto removed = cull_redundant_keyframes(map_, {kfs[0], kfs[2]});
  // Never the first keyframe.
  ASSERT_EQ(removed, (std::vector<KeyFrameId>{kfs[2], partner}));
  EXPECT_FALSE(map_.keyframe(kfs[2]));
  EXPECT_FALSE(map_.keyframe(partner));
  // Move its parent: the culled keyframe's frame follows it.
  const KeyFrameId parent = *map_.keyframe(kfs[3])->parent;
  const cubemap::Rigid3d shift(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5, 0, 0));
  const cubemap::Rigid3d parent_before = map_.keyframe(parent)->cam_from_world;
  map_.set_keyframe_pose(parent, shift * parent_before);
  const Trajectory t = recorder.frames(map_, 0);
  ASSERT_EQ(t.size(), 1u);
  const cubemap::Rigid3d expected = cam_from_ref * (map_.keyframe_pose(kfs[2]).value());
  EXPECT_LT((t[0].world_from_cam.translation - expected.inverse().translation).norm(), 1e-12);
  const cubemap::Rigid3d removed_pose = *map_.keyframe_pose(kfs[2]);
  const cubemap::Rigid3d relative = removed_pose * (shift * parent_before).inverse();
  const cubemap::Rigid3d original_relative = camera_at({0.2, 0, 0}, 0.0) * parent_before.inverse();
  EXPECT_LT((relative.translation - original_relative.translation).norm(), 1e-12);
}

TEST_F(LocalMappingTest, MapperThreadProcessesTheQueueAndReportsStats) {
  std::vector<size_t> truth;
  const KeyFrameId a = add_keyframe(camera_at({0, 0, 0}, 0.0), &truth);
  std::vector<size_t> truth_b;
  const KeyFrameId b = add_keyframe(camera_at({0.4, 0.0, 0.1}, 0.2), &truth_b);
  // An initial map of 30 shared points so that the two keyframes are connected.
  size_t made = 0;
  for (size_t k = 0; k < truth.size() && made < 30; ++k) {
    const auto it = std::find(truth_b.begin(), truth_b.end(), truth[k]);
    if (it == truth_b.end()) continue;
    const MapPointId p = map_.add_map_point(world_.points[truth[k]], a);
    map_.add_observation(p, a, k);
    map_.add_observation(p, b, static_cast<size_t>(it - truth_b.begin()));
    ++made;
  }
  LocalMapper mapper(map_, rig_);
  mapper.start();
  mapper.enqueue(a);
  mapper.enqueue(b);
  mapper.finish();
  EXPECT_TRUE(mapper.idle());
  const LocalMappingStats stats = mapper.stats();
  EXPECT_EQ(stats.keyframes, 2u);
  EXPECT_GT(stats.points_created, 200u);
  EXPECT_GT(map_.num_map_points(), 230u);
}

TEST_F(LocalMappingTest, WaitUntilAcceptingReturnsOnlyOnceTheQueueIsDoneAndMappingResumed) {
  std::vector<size_t> truth;
  const KeyFrameId a = add_keyframe(camera_at({0, 0, 0}, 0.0), &truth);
  LocalMapper mapper(map_, rig_);
  mapper.wait_until_accepting();  // no thread: at once
  mapper.start();
  mapper.pause();  // as loop closing holds it
  mapper.enqueue(a);
  std::atomic<bool> returned{false};
  std::thread waiting([&] {
    mapper.wait_until_accepting();
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(returned);  // paused, with a keyframe queued: tracking keeps waiting
  EXPECT_EQ(mapper.stats().keyframes, 0u);
  mapper.resume();
  waiting.join();
  EXPECT_TRUE(returned);
  EXPECT_TRUE(mapper.idle());
  EXPECT_EQ(mapper.stats().keyframes, 1u);  // processed before the wait ended
  mapper.finish();
}

}  // namespace
}  // namespace cubemap_slam
