#include "cubemap_slam/settings.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>

#include "cubemap/file_format_error.h"
#include "cubemap/key_value_file.h"

namespace cubemap_slam {
namespace {

struct Key {
  std::string name, meaning;
  std::function<void(const cubemap::KeyValueFile&, Settings&)> read;
};

template <typename T>
void check(const cubemap::KeyValueFile& file, const std::string& key, T value, T lo, T hi) {
  if (!(value >= lo && value <= hi)) {
    throw cubemap::FileFormatError(file.name(), file.line_of(key),
                                   "key '" + key + "': " + std::to_string(value) + " is outside [" +
                                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

// A numeric key: read, range-checked, stored through `field`.
template <typename T>
Key number(const std::string& name, const std::string& meaning, T lo, T hi,
           std::function<void(Settings&, T)> store) {
  return {name, meaning, [=](const cubemap::KeyValueFile& f, Settings& s) {
            T value;
            if constexpr (std::is_integral_v<T>) {
              value = static_cast<T>(f.get_int(name));
            } else {
              value = f.get_double(name);
            }
            check(f, name, value, lo, hi);
            store(s, value);
          }};
}

// A key naming one of a set of choices, parsed by `parse` (empty: not a choice).
template <typename T>
Key choice(const std::string& name, const std::string& meaning, const std::string& expected,
           std::function<std::optional<T>(const std::string&)> parse,
           std::function<void(Settings&, T)> store) {
  return {name, meaning, [=](const cubemap::KeyValueFile& f, Settings& s) {
            const std::string v = f.get_string(name);
            const std::optional<T> parsed = parse(v);
            if (!parsed) {
              throw cubemap::FileFormatError(
                  f.name(), f.line_of(name),
                  "key '" + name + "': expected " + expected + ", got '" + v + "'");
            }
            store(s, *parsed);
          }};
}

Key boolean(const std::string& name, const std::string& meaning,
            std::function<void(Settings&, bool)> store) {
  return choice<bool>(
      name, meaning, "true or false",
      [](const std::string& v) -> std::optional<bool> {
        if (v == "true" || v == "1") return true;
        if (v == "false" || v == "0") return false;
        return std::nullopt;
      },
      std::move(store));
}

const std::vector<Key>& keys() {
  static const std::vector<Key> k = {
      {"Camera.file",
       "camera file, any calibration kind (docs/camera_models.md); default: the dataset's",
       [](const cubemap::KeyValueFile& f, Settings& s) {
         s.camera_file = f.get_string("Camera.file");
       }},
      number<double>("Camera.fov", "full field of view in degrees; default: from the camera file",
                     1.0, 360.0, [](Settings& s, double v) { s.camera_fov_degrees = v; }),
      number<int>("Cube.faceSize",
                  "cube face side in pixels; default 0: from the lens' angular resolution", 0, 4096,
                  [](Settings& s, int v) { s.face_size = v; }),
      number<int>("Cube.faceMargin", "pixels rendered around each face for descriptor patches (32)",
                  0, 512, [](Settings& s, int v) { s.face_margin = v; }),
      choice<RigKind>(
          "Rig.type",
          "cube (the cube's faces) or rect100 (one rectified pinhole, the ORB-Rect baseline)",
          "cube or rect100",
          [](const std::string& v) -> std::optional<RigKind> {
            if (v == "cube") return RigKind::kCube;
            if (v == "rect100") return RigKind::kRectified;
            return std::nullopt;
          },
          [](Settings& s, RigKind v) { s.rig = v; }),
      number<double>("Rig.rectFov", "field of view of the rectified view in degrees (100)", 10.0,
                     170.0, [](Settings& s, double v) { s.rect_fov_degrees = v; }),
      number<int>(
          "CameraRig.initMinPoints",
          "a rig's own initialization (a start that only turns): points camera 0 and "
          "another camera see, needed for a map (60)",
          5, 100000,
          [](Settings& s, int v) { s.rig_initializer.min_points = static_cast<size_t>(v); }),
      number<double>("CameraRig.initMinParallaxDeg",
                     "parallax between two centres a point of the rig's own initialization "
                     "needs, degrees (0.5)",
                     0.0, 45.0,
                     [](Settings& s, double v) { s.rig_initializer.min_parallax_degrees = v; }),
      number<int>("CameraRig.partnerTrackingBelow",
                  "the partner cameras join a frame's local-map tracking when camera 0 matched "
                  "fewer points than this (150; 0: never)",
                  0, 1000000, [](Settings& s, int v) { s.partner_tracking_below = v; }),
      number<int>("ORBextractor.nFeatures",
                  "features per frame, shared across faces by valid area (2000)", 10, 100000,
                  [](Settings& s, int v) { s.orb.num_features = v; }),
      number<double>(
          "ORBextractor.scaleFactor", "pyramid scale between levels (1.2)", 1.01, 4.0,
          [](Settings& s, double v) { s.orb.scale_factor = s.initializer.level_scale_factor = v; }),
      number<int>("ORBextractor.nLevels", "pyramid levels (8)", 1, 16,
                  [](Settings& s, int v) { s.orb.num_levels = v; }),
      number<int>("ORBextractor.iniThFAST", "FAST threshold tried first (20)", 1, 255,
                  [](Settings& s, int v) { s.orb.initial_fast_threshold = v; }),
      number<int>("ORBextractor.minThFAST",
                  "FAST threshold where the first finds too few corners (7)", 1, 255,
                  [](Settings& s, int v) { s.orb.min_fast_threshold = v; }),
      choice<ResidualMetric>(
          "Optimization.metric",
          "residual of pose optimisation and BA: ru (the paper's), ra1, ra2, rt, rf",
          "ru, ra1, ra2, rt or rf",
          [](const std::string& v) { return residual_metric_from_name(v); },
          [](Settings& s, ResidualMetric v) { s.metric = v; }),
      boolean("Optimization.finalBA",
              "global BA of the whole map when the run ends, the scale kept (true)",
              [](Settings& s, bool v) { s.final_ba = v; }),
      number<int>("Optimization.finalBAIterations",
                  "iterations of the final global BA, in two rounds with the outliers removed "
                  "after each (20)",
                  1, 1000, [](Settings& s, int v) { s.final_ba_iterations = v; }),
      boolean("Atlas.enabled",
              "lost where no map relocalizes, start a new map and keep the old ones (true)",
              [](Settings& s, bool v) { s.atlas = v; }),
      boolean("Atlas.mergeMaps",
              "merge two maps of the atlas where a place of one is recognized in the other "
              "(true)",
              [](Settings& s, bool v) { s.merge_maps = v; }),
      choice<cubemap::InlierMetricKind>(
          "Initializer.inlierMetric",
          "epipolar inlier test of initialization and map-point creation: sin-theta (the "
          "paper's), pixel-distance, constant-angle, reprojection-angle, algebraic",
          "sin-theta, pixel-distance, constant-angle, reprojection-angle or algebraic",
          [](const std::string& v) { return cubemap::metric_from_name(v); },
          [](Settings& s, cubemap::InlierMetricKind v) { s.inlier_metric = v; }),
      number<int>("Initializer.minMatches", "matches needed to try (100)", 8, 100000,
                  [](Settings& s, int v) { s.initializer.min_matches = static_cast<size_t>(v); }),
      number<double>("Initializer.minParallaxDeg",
                     "median parallax of the initial points, degrees (0.75)", 0.0, 45.0,
                     [](Settings& s, double v) { s.initializer.recovery.min_parallax_deg = v; }),
      number<double>("Initializer.sigmaPx", "feature noise at pyramid level 0, pixels (1)", 0.01,
                     100.0, [](Settings& s, double v) { s.initializer.sigma_px = v; }),
      number<int>(
          "Initializer.seed", "seed of the initializer's RANSAC (0)", 0, 2147483647,
          [](Settings& s, int v) { s.initializer.ransac.ransac.seed = static_cast<uint64_t>(v); }),
      boolean("LoopClosing.enabled", "loop closing, with a vocabulary (true)",
              [](Settings& s, bool v) { s.loop_closing.enabled = v; }),
      number<int>("LoopClosing.minConsistency",
                  "consecutive keyframes whose candidate groups must overlap (3)", 1, 100,
                  [](Settings& s, int v) { s.loop_closing.min_consistency = v; }),
      number<double>("LoopClosing.minSharedWordRatio",
                     "words a candidate shares, as a share of the best candidate's (0.8)", 0.0, 1.0,
                     [](Settings& s, double v) { s.loop_closing.min_shared_words = v; }),
      number<int>("LoopClosing.keyframesAfterLoop",
                  "keyframes after a closed loop before the next is sought (10)", 0, 100000,
                  [](Settings& s, int v) { s.loop_closing.keyframes_after_loop = v; }),
      number<int>("LoopClosing.minWordMatches",
                  "map-point matches by words to try a candidate (20)", 3, 100000,
                  [](Settings& s, int v) { s.loop_closing.min_word_matches = v; }),
      number<int>("LoopClosing.minSim3Inliers",
                  "inliers of the Sim(3) RANSAC and of its refinement (20)", 3, 100000,
                  [](Settings& s, int v) { s.loop_closing.min_sim3_inliers = v; }),
      number<int>("LoopClosing.minInliers", "matched loop points to accept a loop (40)", 3, 100000,
                  [](Settings& s, int v) { s.loop_closing.min_inliers = v; }),
      number<double>("LoopClosing.minInlierShare",
                     "matched loop points as a share of the keyframe's own map points (0.3)", 0.0,
                     1.0, [](Settings& s, double v) { s.loop_closing.min_inlier_share = v; }),
      number<double>("LoopClosing.maxCorrectionRatio",
                     "largest move of the keyframe a loop may imply, as a share of the way "
                     "along the trajectory and closed loops (0.05)",
                     0.0, 1000.0, [](Settings& s, double v) { s.loop_closing.max_correction = v; }),
      number<int>("LoopClosing.verifyKeyframes",
                  "covisible keyframes of the loop's keyframe that must see the loop side "
                  "from where the loop puts them (3; 0: no such check)",
                  0, 100, [](Settings& s, int v) { s.loop_closing.verify_keyframes = v; }),
      boolean("LoopClosing.rigidWhenMetric",
              "loops and merges between maps a rig made metric in SE(3), the scale held "
              "(false: Sim(3), as a monocular map's)",
              [](Settings& s, bool v) { s.loop_closing.rigid_when_metric = v; }),
      number<int>("LoopClosing.minVerifyMatches",
                  "loop points each of those keyframes must find (30)", 0, 100000,
                  [](Settings& s, int v) { s.loop_closing.min_verify_matches = v; }),
      number<int>("LoopClosing.essentialMinWeight",
                  "shared points of a covisibility edge in the essential graph (100)", 1, 100000,
                  [](Settings& s, int v) { s.loop_closing.min_essential_weight = v; }),
      boolean("LoopClosing.globalBA", "global BA after each closed loop (true)",
              [](Settings& s, bool v) { s.loop_closing.global_ba = v; }),
      number<int>("LoopClosing.globalBAIterations", "iterations of the global BA (30)", 1, 1000,
                  [](Settings& s, int v) { s.loop_closing.global_ba_iterations = v; }),
  };
  return k;
}

}  // namespace

Settings parse_settings(const std::string& text, const std::string& name) {
  const cubemap::KeyValueFile file = cubemap::KeyValueFile::parse(text, name);
  std::map<std::string, const Key*> known;
  for (const Key& key : keys()) known[key.name] = &key;
  Settings settings;
  for (const std::string& key : file.keys()) {
    const auto it = known.find(key);
    if (it == known.end())
      throw cubemap::FileFormatError(name, file.line_of(key), "unknown key '" + key + "'");
    it->second->read(file, settings);
  }
  if (settings.orb.min_fast_threshold > settings.orb.initial_fast_threshold) {
    throw cubemap::FileFormatError(
        name, file.line_of("ORBextractor.minThFAST"),
        "key 'ORBextractor.minThFAST': must not exceed ORBextractor.iniThFAST");
  }
  return settings;
}

Settings read_settings(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw cubemap::FileFormatError(path, 0, "cannot open the settings file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_settings(buffer.str(), path);
}

std::vector<std::pair<std::string, std::string>> settings_reference() {
  std::vector<std::pair<std::string, std::string>> reference;
  for (const Key& key : keys()) reference.emplace_back(key.name, key.meaning);
  return reference;
}

Rig make_rig(const Settings& settings, const cubemap::CameraModel& camera) {
  const int face_size = settings.face_size > 0 ? settings.face_size : face_size_for_camera(camera);
  if (settings.rig == RigKind::kCube) return Rig::cube(camera, face_size, settings.face_margin);
  return Rig::rectified(camera, settings.rect_fov_degrees, 0.5 * face_size, settings.face_margin);
}

int face_size_for_camera(const cubemap::CameraModel& camera) {
  // Pixels per radian near the axis, from two rays 0.01 rad apart.
  const double step = 0.01;
  const auto centre = cubemap::project_unchecked(camera, Eigen::Vector3d(0, 0, 1));
  const auto off =
      cubemap::project_unchecked(camera, Eigen::Vector3d(std::sin(step), 0, std::cos(step)));
  const double pixels_per_radian = (off - centre).norm() / step;
  return 2 * static_cast<int>(std::lround(pixels_per_radian));  // W / 2 px per radian
}

}  // namespace cubemap_slam
