// Map files: a rendered room mapped, saved, read back and localized in; damaged, truncated,
// foreign and inconsistent files; maps of another camera or vocabulary.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "cubemap/builtin_cameras.h"
#include "cubemap/file_format_error.h"
#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/io/binary_io.h"
#include "cubemap_slam/io/map_file.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/slam_system.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam {
namespace {

constexpr int kMappedFrames = 45;
constexpr double kFps = 15.0;

std::shared_ptr<const Vocabulary> vocabulary() {
  static const auto v =
      std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY));
  return v;
}

/// kMappedFrames frames of a scenario's path from `start_s`, one ray per pixel.
std::vector<cv::Mat> render_walk(synth::ScenarioKind kind, unsigned seed, double start_s,
                                 uint64_t noise_seed) {
  const synth::Scenario scenario = synth::make_scenario(kind, seed, false);
  synth::RenderOptions fast;
  fast.supersampling = 1;
  const synth::FisheyeRenderer renderer(cubemap::lafida_cam0_camera(), fast);
  const auto pose_at = [&](double t) { return scenario.path->world_from_cam(t); };
  std::vector<cv::Mat> out;
  for (int i = 0; i < kMappedFrames; ++i)
    out.push_back(
        renderer.render(*scenario.scene, pose_at, start_s + i / kFps, 1.0f, noise_seed + i));
  return out;
}

const std::vector<cv::Mat>& room_frames() {
  static const std::vector<cv::Mat> frames = render_walk(synth::ScenarioKind::kRoom, 1, 0.0, 500);
  return frames;
}

SystemOptions options(bool localize) {
  SystemOptions o = system_options(Settings{}, false);
  o.vocabulary = vocabulary();
  o.localization_only = localize;
  o.loop_closing.enabled = false;
  return o;
}

/// The map of the rendered walk, built once.
const SavedMap& room_map() {
  static const SavedMap saved = [] {
    SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(false));
    for (int i = 0; i < kMappedFrames; ++i) system.process(room_frames()[i], i, i / kFps);
    system.finish();
    return system.saved_map();
  }();
  return saved;
}

/// Poses of frames tracked in a loaded map (localization: the map stays as it was).
std::vector<std::optional<cubemap::Rigid3d>> localize(SavedMap map) {
  SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(true));
  system.load_map(std::move(map));
  std::vector<std::optional<cubemap::Rigid3d>> poses;
  for (int i = 5; i < kMappedFrames; i += 2) {
    const FrameReport r = system.process(room_frames()[i], i, i / kFps);
    for (const TrackedFrame& e : r.tracked.earlier) poses.push_back(e.cam_from_world);
    if (r.tracked.state == TrackingState::kOk) poses.push_back(r.tracked.cam_from_world);
  }
  EXPECT_EQ(system.map().num_keyframes(), room_map().map.keyframes.size());  // unchanged
  return poses;
}

/// A hand-made map of two keyframes sharing three points, with the provenance of the
/// built-in camera's system (for the checks that need no rendered walk).
SavedMap make_tiny_map() {
  SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(true));
  SavedMap s;
  s.built_with = system.provenance();
  const int faces = static_cast<int>(system.rig().faces().size());
  const int width = system.rig().faces().front().width;
  for (KeyFrameId k = 0; k < 2; ++k) {
    KeyFrame kf;
    kf.id = k;
    kf.frame_index = 10 * k;
    kf.timestamp = 0.5 * k;
    kf.cam_from_world.translation = Eigen::Vector3d(0.1 * k, 0.0, 0.0);
    kf.covisibility[1 - k] = 3;
    if (k == 1) kf.parent = 0, kf.relocalized_against = 0;
    std::vector<FaceKeypoint> keypoints(4);
    for (int i = 0; i < 4; ++i) {
      keypoints[i].face = i % 5;
      keypoints[i].level = i % 3;
      keypoints[i].pixel = Eigen::Vector2d(10.0 + i, 20.0 + i);
    }
    cv::Mat descriptors(4, 32, CV_8UC1);
    cv::randu(descriptors, 0, 255);
    kf.features = std::make_shared<const FrameFeatures>(keypoints, descriptors, faces, width);
    s.map.keyframes.push_back(kf);
  }
  for (MapPointId p = 0; p < 3; ++p) {
    MapPoint m;
    m.id = p;
    m.position = Eigen::Vector3d(0.5 * p, 1.0, 2.0);
    m.observations = {{0, p}, {1, p}};
    m.level_distance = 2.0;
    s.map.points.push_back(m);
  }
  s.map.next_keyframe_id = 2;
  s.map.next_point_id = 3;
  return s;
}

SavedMap tiny_map() {
  static const SavedMap tiny = make_tiny_map();
  return tiny;
}

std::string error_of(const std::string& bytes) {
  try {
    parse_map(bytes, "map.bin");
  } catch (const cubemap::FileFormatError& e) {
    return e.what();
  }
  return "";
}

/// The bytes with their checksum made right again (a damaged file that passes it).
std::string with_checksum(std::string bytes) {
  const size_t end = bytes.size() - 8;
  const uint64_t sum = fnv1a(bytes.data(), end);
  std::memcpy(bytes.data() + end, &sum, 8);
  return bytes;
}

TEST(MapFile, RoundTripIsExact) {
  const SavedMap& saved = room_map();
  ASSERT_GE(saved.map.keyframes.size(), 5u);
  ASSERT_GE(saved.map.points.size(), 500u);
  const std::string bytes = serialize_map(saved);
  const SavedMap back = parse_map(bytes, "map.bin");
  EXPECT_EQ(serialize_map(back), bytes);
  EXPECT_EQ(back.built_with.camera, saved.built_with.camera);
  EXPECT_EQ(back.built_with.vocabulary_checksum, vocabulary()->checksum());
  ASSERT_EQ(back.map.keyframes.size(), saved.map.keyframes.size());
  for (size_t i = 0; i < back.map.keyframes.size(); ++i) {
    const KeyFrame& a = saved.map.keyframes[i];
    const KeyFrame& b = back.map.keyframes[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.cam_from_world.rotation.coeffs(), b.cam_from_world.rotation.coeffs());
    EXPECT_EQ(a.cam_from_world.translation, b.cam_from_world.translation);
    EXPECT_EQ(a.covisibility, b.covisibility);
    EXPECT_EQ(a.parent, b.parent);
    ASSERT_EQ(a.features->size(), b.features->size());
    EXPECT_EQ(cv::norm(a.features->descriptors(), b.features->descriptors(), cv::NORM_L1), 0.0);
  }
  // Bearings come back from the rig exactly as the extractor gave them.
  SavedMap with_bearings = back;
  SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(true));
  attach_bearings(with_bearings.map, system.rig());
  const auto& k0 = saved.map.keyframes.front().features->keypoints();
  const auto& k1 = with_bearings.map.keyframes.front().features->keypoints();
  for (size_t i = 0; i < k0.size(); ++i) ASSERT_EQ(k0[i].bearing, k1[i].bearing) << i;
  // The rebuilt map links the same points.
  Map map;
  map.restore(with_bearings.map);
  EXPECT_EQ(map.contents().keyframes.front().points, saved.map.keyframes.front().points);
  EXPECT_EQ(map.num_map_points(), saved.map.points.size());
}

TEST(MapFile, LoadedMapLocalizesAsTheLiveOne) {
  // The live map handed over in memory, and the same map through a file.
  const auto live = localize(room_map());
  const std::string path = ::testing::TempDir() + "/room_map.bin";
  write_map_file(path, room_map());
  const auto loaded = localize(read_map_file(path));
  std::filesystem::remove(path);
  ASSERT_GE(live.size(), 15u);  // of 20 frames
  ASSERT_EQ(loaded.size(), live.size());
  for (size_t i = 0; i < live.size(); ++i) {
    ASSERT_TRUE(live[i] && loaded[i]);
    EXPECT_LT((live[i]->translation - loaded[i]->translation).norm(), 1e-6) << i;
    EXPECT_LT(live[i]->rotation.angularDistance(loaded[i]->rotation), 1e-6) << i;
  }
}

Trajectory room_groundtruth() {
  const synth::Scenario room = synth::make_scenario(synth::ScenarioKind::kRoom, 1, false);
  Trajectory truth;
  for (int i = 0; i < kMappedFrames; ++i)
    truth.push_back({i / kFps, room.path->world_from_cam(i / kFps)});
  return truth;
}

TEST(MapFile, LocalizedPosesAreWhereTheCameraWas) {
  // Frames of the walk localized in its map, placed in the ground truth's frame by the
  // alignment of the map's keyframes to it (the map's own frame and scale, not fitted to the
  // localized poses): the poses the map gives are where the camera truly was.
  SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(true));
  system.load_map(room_map());
  for (int i = 10; i < 30; ++i) system.process(room_frames()[i], i, i / kFps);
  const Trajectory localized = system.trajectory();
  ASSERT_GE(localized.size(), 15u);
  Trajectory keyframes;
  for (const KeyFrame& kf : room_map().map.keyframes)
    keyframes.push_back({kf.timestamp, kf.cam_from_world.inverse()});
  const Trajectory truth = room_groundtruth();
  EvaluationOptions in_map_frame;
  in_map_frame.fixed_alignment = evaluate_trajectory(keyframes, truth).alignment;
  const TrajectoryEvaluation e = evaluate_trajectory(localized, truth, in_map_frame);
  std::cout << "localized " << e.matched << " frames: ATE " << 1e3 * e.ate_rmse << " mm, max "
            << 1e3 * e.ate_max << " mm over " << e.path_length << " m\n";
  EXPECT_EQ(e.matched, localized.size());
  EXPECT_LT(e.ate_rmse, 0.0025);  // measured: 0.97 mm over the 0.76 m walked
  EXPECT_LT(e.ate_max, 0.004);    // 1.47 mm
}

// Version 2 keeps the keyframe a relocalization placed a keyframe from; a version 1 file
// (as builds before it wrote) still loads, without it.
TEST(MapFile, RelocalizationLinksRoundTripAndVersion1FilesStillLoad) {
  const SavedMap& tiny = tiny_map();
  const std::string bytes = serialize_map(tiny);
  EXPECT_EQ(static_cast<uint8_t>(bytes[8]), 5u);
  const SavedMap back = parse_map(bytes, "map.bin");
  ASSERT_EQ(back.map.keyframes.size(), 2u);
  EXPECT_FALSE(back.map.keyframes[0].relocalized_against.has_value());
  EXPECT_EQ(back.map.keyframes[1].relocalized_against, std::optional<KeyFrameId>(0));
  const std::string old = serialize_map(tiny, 1);
  EXPECT_EQ(static_cast<uint8_t>(old[8]), 1u);
  // Two flags, one id, two keyframes' maps, cameras and rig partner counts and the active map
  // fewer.
  EXPECT_EQ(old.size() + 1 + 8 + 1 + 5 * 4 + 2 * 4, bytes.size());
  const SavedMap from_old = parse_map(old, "map.bin");
  EXPECT_FALSE(from_old.map.keyframes[1].relocalized_against.has_value());
  EXPECT_EQ(from_old.map.keyframes[1].parent, back.map.keyframes[1].parent);
  EXPECT_EQ(from_old.map.points.size(), back.map.points.size());
  EXPECT_THROW(serialize_map(tiny, 6), std::invalid_argument);
  SavedMap dangling = tiny;
  dangling.map.keyframes[1].relocalized_against = 7;
  EXPECT_NE(error_of(serialize_map(dangling)).find("relocalized against, 7, is not in its map"),
            std::string::npos);
}

// Version 3 keeps the atlas: each keyframe's map and the active map; a version 2 file loads
// as one map, map 0. Links between keyframes of different maps are refused.
TEST(MapFile, AtlasMapsRoundTripAndVersion2FilesLoadAsMapZero) {
  SavedMap atlas = tiny_map();
  for (KeyFrame& kf : atlas.map.keyframes) kf.map = 4;
  atlas.map.active_map = 6;
  const SavedMap back = parse_map(serialize_map(atlas), "map.bin");
  for (const KeyFrame& kf : back.map.keyframes) EXPECT_EQ(kf.map, 4u);
  EXPECT_EQ(back.map.active_map, 6u);
  Map restored;
  restored.restore(back.map);
  EXPECT_EQ(restored.active_map(), 6u);
  EXPECT_EQ(restored.map_ids(), std::vector<MapId>{4});
  EXPECT_EQ(restored.start_new_map(), 7u);  // past every map of the file
  const SavedMap old = parse_map(serialize_map(atlas, 2), "map.bin");
  for (const KeyFrame& kf : old.map.keyframes) EXPECT_EQ(kf.map, 0u);
  EXPECT_EQ(old.map.active_map, 0u);
  SavedMap split = tiny_map();
  split.map.keyframes[1].map = 1;  // shares points, covisibility and a parent with keyframe 0
  EXPECT_NE(error_of(serialize_map(split)).find("keyframe 0: covisibility with 1 is not valid"),
            std::string::npos);
  split.map.keyframes[0].covisibility.clear();
  split.map.keyframes[1].covisibility.clear();
  EXPECT_NE(error_of(serialize_map(split)).find("its parent 0 is not in its map"),
            std::string::npos);
  split.map.keyframes[1].parent.reset();
  split.map.keyframes[1].relocalized_against.reset();
  EXPECT_NE(error_of(serialize_map(split)).find("of another map"), std::string::npos);
}

// Version 4 keeps each keyframe's camera of the rig (a stereo partner's keyframe is camera
// 1), version 5 a base's several partners (one per camera); a version 3 file's keyframes are
// camera 0's; a version 4 file's camera past 1 is refused, as a partner without a base.
TEST(MapFile, KeyframeCamerasRoundTripAndVersion3FilesLoadAsCameraZero) {
  SavedMap stereo = tiny_map();
  const cubemap::Rigid3d from_base(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.1, 0, 0));
  stereo.map.keyframes[1].camera = 1;
  stereo.map.keyframes[1].rig_base = stereo.map.keyframes[0].id;
  stereo.map.keyframes[1].cam_from_base = from_base;
  stereo.map.keyframes[0].rig_partners = {stereo.map.keyframes[1].id};
  for (uint32_t version : {4u, 5u}) {
    const SavedMap back = parse_map(serialize_map(stereo, version), "map.bin");
    EXPECT_EQ(back.map.keyframes[0].camera, 0u);
    EXPECT_EQ(back.map.keyframes[1].camera, 1u);
    EXPECT_EQ(back.map.keyframes[1].rig_base, stereo.map.keyframes[0].id);
    EXPECT_EQ(back.map.keyframes[0].rig_partners, stereo.map.keyframes[0].rig_partners);
    EXPECT_EQ(back.map.keyframes[1].cam_from_base.translation, from_base.translation);
  }
  const SavedMap old = parse_map(serialize_map(stereo, 3), "map.bin");
  EXPECT_EQ(old.map.keyframes[1].camera, 0u);
  EXPECT_FALSE(old.map.keyframes[1].rig_base.has_value());
  SavedMap unlinked = stereo;
  unlinked.map.keyframes[1].rig_base.reset();
  unlinked.map.keyframes[0].rig_partners.clear();
  EXPECT_NE(error_of(serialize_map(unlinked)).find("a partner's keyframe (camera > 0) has a base"),
            std::string::npos);

  // A three-camera rig: keyframe 0 with partners of cameras 1 and 2.
  SavedMap rig = stereo;
  KeyFrame third = rig.map.keyframes[1];
  third.id = 2;
  third.camera = 2;
  third.parent.reset();
  third.relocalized_against.reset();
  third.covisibility.clear();
  third.points.assign(third.points.size(), kNoMapPoint);
  rig.map.keyframes.push_back(third);
  rig.map.keyframes[0].rig_partners.push_back(2);
  rig.map.next_keyframe_id = 3;
  const SavedMap back = parse_map(serialize_map(rig), "map.bin");
  ASSERT_EQ(back.map.keyframes.size(), 3u);
  EXPECT_EQ(back.map.keyframes[0].rig_partners, (std::vector<KeyFrameId>{1, 2}));
  EXPECT_EQ(back.map.keyframes[2].camera, 2u);
  EXPECT_EQ(back.map.keyframes[2].rig_base, KeyFrameId{0});
  EXPECT_NE(error_of(serialize_map(rig, 4)).find("a keyframe's camera must be 0 or 1"),
            std::string::npos);
  rig.map.keyframes[2].camera = 65;
  EXPECT_NE(error_of(serialize_map(rig)).find("a keyframe's camera is past the rig's 64"),
            std::string::npos);
}

/// 3 s of a street (another scene than the room), rendered as the room's frames.
const std::vector<cv::Mat>& street_frames() {
  static const std::vector<cv::Mat> frames =
      render_walk(synth::ScenarioKind::kBlockForward, 8, 2.0, 900);
  return frames;
}

// An atlas of two maps (the room walked, then the camera carried into a street: a new map)
// saved, read back bit for bit, and localized in: each scene's frames are posed in its own
// map, and the map is left as it was.
TEST(MapFile, AnAtlasRoundTripsAndLocalizesInEachOfItsMaps) {
  SavedMap atlas;
  {
    SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(false));
    for (int i = 0; i < kMappedFrames; ++i) system.process(room_frames()[i], i, i / kFps);
    for (int i = 0; i < kMappedFrames; ++i)
      system.process(street_frames()[i], kMappedFrames + i, (kMappedFrames + i) / kFps);
    system.finish();
    atlas = system.saved_map();
  }
  std::map<MapId, size_t> keyframes_per_map;
  for (const KeyFrame& kf : atlas.map.keyframes) ++keyframes_per_map[kf.map];
  ASSERT_EQ(keyframes_per_map.size(), 2u);
  const MapId room = atlas.map.keyframes.front().map;
  const MapId street = keyframes_per_map.rbegin()->first;
  ASSERT_NE(room, street);
  std::cout << "atlas: room map " << room << " " << keyframes_per_map[room]
            << " keyframes, street map " << street << " " << keyframes_per_map[street] << "\n";
  const std::string path = ::testing::TempDir() + "/atlas_map.bin";
  write_map_file(path, atlas);
  const SavedMap loaded = read_map_file(path);
  std::filesystem::remove(path);
  EXPECT_EQ(serialize_map(loaded), serialize_map(atlas));
  EXPECT_EQ(loaded.map.active_map, street);

  SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(true));
  system.load_map(loaded);
  // The street first (the active map), then the room: every 2nd frame of each.
  constexpr uint64_t kStreetFirst = 200, kRoomFirst = 300;
  for (int i = 0; i < kMappedFrames; i += 2)
    system.process(street_frames()[i], kStreetFirst + i, (kStreetFirst + i) / kFps);
  for (int i = 0; i < kMappedFrames; i += 2)
    system.process(room_frames()[i], kRoomFirst + i, (kRoomFirst + i) / kFps);
  EXPECT_EQ(system.map().num_keyframes(), atlas.map.keyframes.size());  // unchanged
  EXPECT_EQ(system.main_map(), room);
  const auto count_within = [](const Trajectory& t, uint64_t first) {
    size_t n = 0;
    for (const StampedPose& p : t) {
      const double f = p.timestamp * kFps;
      n += f > first - 0.5 && f < first + kMappedFrames;
    }
    return n;
  };
  const Trajectory in_room = system.trajectory(room);
  const Trajectory in_street = system.trajectory(street);
  std::cout << "localized: " << in_room.size() << " frames in the room's map, " << in_street.size()
            << " in the street's\n";
  EXPECT_EQ(count_within(in_room, kStreetFirst), 0u);  // no street frame in the room's map
  EXPECT_EQ(count_within(in_street, kRoomFirst), 0u);
  EXPECT_GE(count_within(in_room, kRoomFirst), 21u);      // of 23 (measured: 23)
  EXPECT_GE(count_within(in_street, kStreetFirst), 21u);  // of 23 (measured: 23)
  // Each localized street frame where its keyframe is, if it was one.
  std::map<uint64_t, Eigen::Vector3d> keyframe_centres;
  for (const KeyFrame& kf : atlas.map.keyframes)
    if (kf.map == street)
      keyframe_centres[kf.frame_index] = kf.cam_from_world.inverse().translation;
  double map_path = 0.0, worst = 0.0;
  for (auto it = std::next(keyframe_centres.begin()); it != keyframe_centres.end(); ++it)
    map_path += (it->second - std::prev(it)->second).norm();
  size_t compared = 0;
  for (const StampedPose& p : in_street) {
    const auto index = static_cast<uint64_t>(std::lround(p.timestamp * kFps));
    const auto kf = keyframe_centres.find(index - kStreetFirst + kMappedFrames);
    if (kf == keyframe_centres.end()) continue;
    worst = std::max(worst, (p.world_from_cam.translation - kf->second).norm() / map_path);
    ++compared;
  }
  std::cout << "street frames at their keyframes: " << compared << ", worst " << 100.0 * worst
            << " % of the map's path\n";
  EXPECT_GE(compared, 3u);
  EXPECT_LT(worst, 0.00075);  // measured: 0.026 % at 8 keyframes
}

TEST(MapFile, DamageIsAOneLineError) {
  const std::string bytes = serialize_map(tiny_map());
  EXPECT_NE(error_of("").find("not a cubemap_slam map file"), std::string::npos);
  EXPECT_NE(error_of("# a text file\n").find("not a cubemap_slam map file"), std::string::npos);
  std::string damaged = bytes;
  damaged[bytes.size() / 2] ^= 0x40;
  EXPECT_NE(error_of(damaged).find("checksum mismatch"), std::string::npos);
  for (size_t cut : {size_t{10}, size_t{30}, bytes.size() / 3, bytes.size() - 1})
    EXPECT_NE(error_of(bytes.substr(0, cut)).find("truncated"), std::string::npos) << cut;
  EXPECT_NE(error_of(bytes + "x").find("after the checksum"), std::string::npos);
  std::string version = bytes;
  version[8] = 7;
  EXPECT_NE(error_of(version).find("version 7 is not supported"), std::string::npos);
  for (const std::string& e : {error_of(damaged), error_of(version)}) {
    EXPECT_EQ(e.find('\n'), std::string::npos);
    EXPECT_EQ(e.rfind("map.bin: ", 0), 0u) << e;
  }
  EXPECT_THROW(read_map_file("/nonexistent/map.bin"), cubemap::FileFormatError);
}

TEST(MapFile, InconsistentMapIsRejected) {
  // Checksums made right: what is wrong inside must be found by the checks of each value.
  SavedMap saved = tiny_map();
  saved.map.points.front().observations[999999] = 0;
  EXPECT_NE(error_of(serialize_map(saved)).find("does not hang together"), std::string::npos);
  saved = tiny_map();
  saved.map.points.front().observations.begin()->second = 1u << 30;
  EXPECT_NE(error_of(serialize_map(saved)).find("out of range"), std::string::npos);
  saved = tiny_map();
  saved.map.keyframes.back().parent = 123456;
  EXPECT_NE(error_of(serialize_map(saved)).find("parent"), std::string::npos);
  saved = tiny_map();
  saved.built_with.num_faces = 60;
  EXPECT_NE(error_of(serialize_map(saved)).find("out of range"), std::string::npos);
  std::string rotated = serialize_map(tiny_map());
  // The first keyframe's quaternion starts after the header, texts, provenance, ids, the
  // active map and the keyframe count, then the keyframe's id, frame index and timestamp.
  const size_t texts =
      4 + tiny_map().built_with.camera.size() + 4 + tiny_map().built_with.rig.size();
  const size_t quaternion = 20 + texts + 3 * 4 + 8 + 8 + 8 + 8 + 4 + 4 + 8 + 8 + 8;
  const double bad = 3.0;
  std::memcpy(rotated.data() + quaternion, &bad, 8);
  EXPECT_NE(error_of(with_checksum(rotated)).find("unit quaternion"), std::string::npos);
  // A keyframe count larger than the file: refused before anything is allocated.
  std::string counted = serialize_map(tiny_map());
  const uint32_t huge = 4000000000u;
  std::memcpy(counted.data() + 20 + texts + 12 + 8 + 8 + 8 + 8 + 4, &huge, 4);
  EXPECT_NE(error_of(with_checksum(counted)).find("more than the file holds"), std::string::npos);
}

TEST(MapFile, AnotherCameraOrVocabularyIsRefused) {
  const cubemap::CameraModel other = cubemap::scaled(cubemap::lafida_cam0_camera(), 0.5, 377, 240);
  SlamSystem other_camera(other, Settings{}, options(true));
  try {
    other_camera.load_map(tiny_map());
    ADD_FAILURE() << "loaded a map of another camera";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("another camera"), std::string::npos) << e.what();
  }
  SavedMap foreign = tiny_map();
  foreign.built_with.vocabulary_checksum ^= 1;
  SlamSystem system(cubemap::lafida_cam0_camera(), Settings{}, options(true));
  EXPECT_THROW(system.load_map(foreign), std::invalid_argument);
  SystemOptions without = options(true);
  without.vocabulary.reset();
  SlamSystem no_vocabulary(cubemap::lafida_cam0_camera(), Settings{}, without);
  EXPECT_THROW(no_vocabulary.load_map(tiny_map()), std::invalid_argument);
}

}  // namespace
}  // namespace cubemap_slam
