// Map merging: two maps of one rendered room walk, built by separate systems from overlapping
// parts of it, put into one atlas, matched across maps and merged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/loop/loop_matching.h"
#include "cubemap_slam/loop/map_merging.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/slam_system.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam {
namespace {

constexpr double kFps = 15.0;
constexpr int kFrames = 60;

std::shared_ptr<const Vocabulary> vocabulary() {
  static const auto v =
      std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY));
  return v;
}

const synth::Scenario& room() {
  static const synth::Scenario r = synth::make_scenario(synth::ScenarioKind::kRoom, 1, false);
  return r;
}

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> out = [] {
    synth::RenderOptions fast;
    fast.supersampling = 1;
    const synth::FisheyeRenderer renderer(cubemap::lafida_cam0_camera(), fast);
    const auto pose_at = [&](double t) { return room().path->world_from_cam(t); };
    std::vector<cv::Mat> images;
    for (int i = 0; i < kFrames; ++i)
      images.push_back(renderer.render(*room().scene, pose_at, i / kFps, 1.0f, 700 + i));
    return images;
  }();
  return out;
}

/// The map of frames [first, last) by a system of its own (synchronous, no loop closing).
SavedMap map_of_frames(int first, int last) {
  SystemOptions o = system_options(Settings{}, false);
  o.vocabulary = vocabulary();
  o.loop_closing.enabled = false;
  SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, o);
  for (int i = first; i < last; ++i) system.process(frames()[i], i, i / kFps);
  system.finish();
  return system.saved_map();
}

/// `b` renumbered past `a`'s ids into map 1, and both in one atlas (map 1 active).
MapContents atlas_of(const MapContents& a, MapContents b) {
  const KeyFrameId k0 = a.next_keyframe_id;
  const MapPointId p0 = a.next_point_id;
  for (KeyFrame& kf : b.keyframes) {
    kf.id += k0;
    kf.map = 1;
    if (kf.parent) *kf.parent += k0;
    if (kf.relocalized_against) *kf.relocalized_against += k0;
    std::map<KeyFrameId, int> covisibility;
    for (const auto& [other, weight] : kf.covisibility) covisibility[other + k0] = weight;
    kf.covisibility = covisibility;
    std::set<KeyFrameId> loops;
    for (KeyFrameId other : kf.loop_edges) loops.insert(other + k0);
    kf.loop_edges = loops;
  }
  for (MapPoint& p : b.points) {
    p.id += p0;
    p.reference += k0;
    std::map<KeyFrameId, size_t> observations;
    for (const auto& [kf, keypoint] : p.observations) observations[kf + k0] = keypoint;
    p.observations = observations;
  }
  MapContents both = a;
  both.keyframes.insert(both.keyframes.end(), b.keyframes.begin(), b.keyframes.end());
  both.points.insert(both.points.end(), b.points.begin(), b.points.end());
  both.next_keyframe_id = k0 + b.next_keyframe_id;
  both.next_point_id = p0 + b.next_point_id;
  both.active_map = 1;
  return both;
}

/// Both maps' keyframes into `database`; the first keyframe of map 1 whose words and
/// geometry match one of map 0's (map 1's first keyframes saw what map 0's last ones saw: a
/// loop across maps).
std::optional<LoopMatch> match_across(const Map& map, KeyframeDatabase& database, const Rig& rig,
                                      const LoopMatchOptions& options = {}) {
  for (const KeyFrameId id : map.keyframe_ids())
    if (map.keyframe(id)->camera == 0)
      database.add(words_of(*vocabulary(), *map.keyframe(id)->features, id));
  const std::vector<KeyFrameId> others = map.keyframe_ids(0);
  for (const KeyFrameId kf : map.keyframe_ids(1)) {
    if (map.keyframe(kf)->camera != 0) continue;
    LoopMatchAttempt attempt = match_loop(map, database, rig, kf, others, FeatureNoise{}, options);
    if (attempt.match) return attempt.match;
  }
  return std::nullopt;
}

TEST(MapMerging, TwoMapsOfOneRoomMergeIntoOneFrameWithTheirPointsFused) {
  const SavedMap a = map_of_frames(0, 34);
  const SavedMap b = map_of_frames(26, kFrames);
  Map map;
  map.restore(atlas_of(a.map, b.map));
  ASSERT_EQ(map.map_ids(), (std::vector<MapId>{0, 1}));
  KeyframeDatabase database(*vocabulary());
  const Rig rig = make_rig(Settings{}, cubemap::lafida_cam0_camera());
  const std::optional<LoopMatch> match = match_across(map, database, rig);
  ASSERT_TRUE(match.has_value());
  EXPECT_FALSE(match->rigid);                        // monocular maps: a Sim(3)
  EXPECT_TRUE(std::isnan(match->correction_ratio));  // no drift bound across maps
  const size_t keyframes = map.num_keyframes(), points = map.num_map_points();
  const MapId smaller = map.num_keyframes(1) <= map.num_keyframes(0) ? 1 : 0;
  const MapMergeStats merged = merge_maps(map, rig, *match);
  ASSERT_TRUE(merged.applied);
  EXPECT_TRUE(weld_merged_maps(map, rig, merged));
  std::cout << "merged map " << merged.moved << " (" << merged.moved_keyframes
            << " keyframes) into map " << merged.into << ": " << merged.fused << " fused, "
            << points - map.num_map_points() << " points fewer, " << merged.weld_free.size()
            << " keyframes welded\n";
  // The smaller map moved; one map is left, every keyframe in it, the active one.
  EXPECT_EQ(merged.moved, smaller);
  EXPECT_EQ(map.map_ids(), std::vector<MapId>{merged.into});
  EXPECT_EQ(map.active_map(), merged.into);
  EXPECT_EQ(map.num_keyframes(), keyframes);
  EXPECT_GE(merged.fused, 600u);                        // measured: 1760
  EXPECT_GE(points - map.num_map_points(), 300u);       // duplicates merged (measured: 898)
  EXPECT_NO_THROW(check_map_contents(map.contents()));  // no dangling link
  EXPECT_TRUE(map.has_loop_edges(match->keyframe));

  // Every keyframe of both in one frame: aligned once with the truth, within 1 % of the path.
  Trajectory estimate, truth;
  for (const KeyFrameId id : map.keyframe_ids()) {
    const KeyFrame kf = *map.keyframe(id);
    estimate.push_back({kf.timestamp, kf.cam_from_world.inverse()});
  }
  std::sort(estimate.begin(), estimate.end(),
            [](const StampedPose& x, const StampedPose& y) { return x.timestamp < y.timestamp; });
  estimate.erase(std::unique(estimate.begin(), estimate.end(),
                             [](const StampedPose& x, const StampedPose& y) {
                               return x.timestamp == y.timestamp;
                             }),
                 estimate.end());
  for (int i = 0; i < kFrames; ++i)
    truth.push_back({i / kFps, room().path->world_from_cam(i / kFps)});
  const TrajectoryEvaluation e = evaluate_trajectory(estimate, truth);
  std::cout << "keyframes of both maps: ATE " << 1e3 * e.ate_rmse << " mm ("
            << e.ate_rmse_percent_of_path << " % of " << e.path_length << " m)\n";
  EXPECT_EQ(e.matched, estimate.size());
  EXPECT_LT(e.ate_rmse_percent_of_path, 0.12);  // measured: 0.042 % (0.99 mm of 2.39 m)
}

// A map made metric by a partner camera's keyframe on one of its keyframes, as a rig gives it.
void make_metric(Map& map, MapId id) {
  const KeyFrameId base = map.keyframe_ids(id).back();
  map.add_partner_keyframe(
      base, 1, cubemap::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1, 0, 0)),
      map.keyframe(base)->features);
}

// The smaller map made metric: the other map, without scale, moves into its unit, and the
// match between a metric map and one without scale is a Sim(3); between two metric maps,
// with LoopMatchOptions::rigid_when_metric, an SE(3).
TEST(MapMerging, AMapWithoutScaleMovesIntoAMetricOne) {
  Map map;
  map.restore(atlas_of(map_of_frames(0, 34).map, map_of_frames(26, kFrames).map));
  const MapId smaller = map.num_keyframes(1) <= map.num_keyframes(0) ? 1 : 0;
  make_metric(map, smaller);
  ASSERT_TRUE(map.is_metric(smaller));
  ASSERT_FALSE(map.is_metric(1 - smaller));
  const Rig rig = make_rig(Settings{}, cubemap::lafida_cam0_camera());
  LoopMatchOptions rigid;
  rigid.rigid_when_metric = true;
  {
    Map both_metric;
    both_metric.restore(map.contents());
    make_metric(both_metric, 1 - smaller);
    KeyframeDatabase database(*vocabulary());
    const std::optional<LoopMatch> match = match_across(both_metric, database, rig, rigid);
    ASSERT_TRUE(match.has_value());
    EXPECT_TRUE(match->rigid);
    EXPECT_EQ(match->corrected_cam_from_world.scale, 1.0);
  }
  KeyframeDatabase database(*vocabulary());
  const std::optional<LoopMatch> match = match_across(map, database, rig, rigid);
  ASSERT_TRUE(match.has_value());
  EXPECT_FALSE(match->rigid);
  EXPECT_NE(match->corrected_cam_from_world.scale, 1.0);
  const MapMergeStats merged = merge_maps(map, rig, *match);
  ASSERT_TRUE(merged.applied);
  EXPECT_EQ(merged.into, smaller);
  EXPECT_EQ(merged.moved, 1 - smaller);
  EXPECT_TRUE(map.is_metric(merged.into));
  EXPECT_NO_THROW(check_map_contents(map.contents()));
}

}  // namespace
}  // namespace cubemap_slam
