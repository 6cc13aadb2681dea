#include "cubemap_slam/settings.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <functional>
#include <map>
#include <set>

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

const std::vector<Key>& keys() {
  using F = const cubemap::KeyValueFile&;
  static const std::vector<Key> k = {
      {"Camera.file", "camera file (calib_results.txt or CubemapSLAM YAML); default: the dataset's",
       [](F f, Settings& s) { s.camera_file = f.get_string("Camera.file"); }},
      {"Camera.fov", "full field of view in degrees; default: from the camera file",
       [](F f, Settings& s) {
         s.camera_fov_degrees = f.get_double("Camera.fov");
         check(f, "Camera.fov", s.camera_fov_degrees, 1.0, 360.0);
       }},
      {"Cube.faceSize", "cube face side in pixels; default 0: from the lens' angular resolution",
       [](F f, Settings& s) {
         s.face_size = f.get_int("Cube.faceSize");
         check(f, "Cube.faceSize", s.face_size, 0, 4096);
       }},
      {"Cube.faceMargin", "pixels rendered around each face for descriptor patches (32)",
       [](F f, Settings& s) {
         s.face_margin = f.get_int("Cube.faceMargin");
         check(f, "Cube.faceMargin", s.face_margin, 0, 512);
       }},
      {"Rig.type", "cube (the cube's faces) or rect100 (one rectified pinhole, the ORB-Rect baseline)",
       [](F f, Settings& s) {
         const std::string v = f.get_string("Rig.type");
         if (v != "cube" && v != "rect100") {
           throw cubemap::FileFormatError(f.name(), f.line_of("Rig.type"), "key 'Rig.type': expected cube or rect100, got '" + v + "'");
         }
         s.rig = v == "cube" ? RigKind::kCube : RigKind::kRectified;
       }},
      {"Rig.rectFov", "field of view of the rectified view in degrees (100)",
       [](F f, Settings& s) {
         s.rect_fov_degrees = f.get_double("Rig.rectFov");
         check(f, "Rig.rectFov", s.rect_fov_degrees, 10.0, 170.0);
       }},
      {"ORBextractor.nFeatures", "features per frame, shared across faces by valid area (2000)",
       [](F f, Settings& s) {
         s.orb.num_features = f.get_int("ORBextractor.nFeatures");
         check(f, "ORBextractor.nFeatures", s.orb.num_features, 10, 100000);
       }},
      {"ORBextractor.scaleFactor", "pyramid scale between levels (1.2)",
       [](F f, Settings& s) {
         s.orb.scale_factor = f.get_double("ORBextractor.scaleFactor");
         check(f, "ORBextractor.scaleFactor", s.orb.scale_factor, 1.01, 4.0);
         s.initializer.level_scale_factor = s.orb.scale_factor;
       }},
      {"ORBextractor.nLevels", "pyramid levels (8)",
       [](F f, Settings& s) {
         s.orb.num_levels = f.get_int("ORBextractor.nLevels");
         check(f, "ORBextractor.nLevels", s.orb.num_levels, 1, 16);
       }},
      {"ORBextractor.iniThFAST", "FAST threshold tried first (20)",
       [](F f, Settings& s) {
         s.orb.initial_fast_threshold = f.get_int("ORBextractor.iniThFAST");
         check(f, "ORBextractor.iniThFAST", s.orb.initial_fast_threshold, 1, 255);
       }},
      {"ORBextractor.minThFAST", "FAST threshold where the first finds too few corners (7)",
       [](F f, Settings& s) {
         s.orb.min_fast_threshold = f.get_int("ORBextractor.minThFAST");
         check(f, "ORBextractor.minThFAST", s.orb.min_fast_threshold, 1, 255);
       }},
      {"Optimization.metric", "residual of pose optimisation and BA: ru (the paper's), ra1, ra2, rt, rf",
       [](F f, Settings& s) {
         const std::string v = f.get_string("Optimization.metric");
         const auto m = residual_metric_from_name(v);
         if (!m) throw cubemap::FileFormatError(f.name(), f.line_of("Optimization.metric"), "key 'Optimization.metric': unknown metric '" + v + "'");
         s.metric = *m;
       }},
      {"Initializer.inlierMetric", "epipolar inlier test: sin-theta (the paper's), pixel-distance, constant-angle, reprojection-angle, algebraic",
       [](F f, Settings& s) {
         const std::string v = f.get_string("Initializer.inlierMetric");
         const auto m = cubemap::metric_from_name(v);
         if (!m) throw cubemap::FileFormatError(f.name(), f.line_of("Initializer.inlierMetric"), "key 'Initializer.inlierMetric': unknown metric '" + v + "'");
         s.inlier_metric = *m;
       }},
      {"Initializer.minMatches", "matches needed to try (100)",
       [](F f, Settings& s) {
         s.initializer.min_matches = static_cast<size_t>(f.get_int("Initializer.minMatches"));
         check(f, "Initializer.minMatches", static_cast<int>(s.initializer.min_matches), 8, 100000);
       }},
      {"Initializer.minParallaxDeg", "median parallax of the initial points, degrees (1)",
       [](F f, Settings& s) {
         s.initializer.recovery.min_parallax_deg = f.get_double("Initializer.minParallaxDeg");
         check(f, "Initializer.minParallaxDeg", s.initializer.recovery.min_parallax_deg, 0.0, 45.0);
       }},
      {"Initializer.sigmaPx", "feature noise at pyramid level 0, pixels (1)",
       [](F f, Settings& s) {
         s.initializer.sigma_px = f.get_double("Initializer.sigmaPx");
         check(f, "Initializer.sigmaPx", s.initializer.sigma_px, 0.01, 100.0);
       }},
      {"Initializer.seed", "seed of the initializer's RANSAC (0)",
       [](F f, Settings& s) { s.initializer.ransac.ransac.seed = static_cast<uint64_t>(f.get_int("Initializer.seed")); }},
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
    if (it == known.end()) throw cubemap::FileFormatError(name, file.line_of(key), "unknown key '" + key + "'");
    it->second->read(file, settings);
  }
  if (settings.orb.min_fast_threshold > settings.orb.initial_fast_threshold) {
    throw cubemap::FileFormatError(name, file.line_of("ORBextractor.minThFAST"),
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

int face_size_for_camera(const cubemap::OcamModel& camera) {
  // Pixels per radian near the axis, from two rays 0.01 rad apart.
  const double step = 0.01;
  const auto centre = camera.project_unchecked(Eigen::Vector3d(0, 0, 1));
  const auto off = camera.project_unchecked(Eigen::Vector3d(std::sin(step), 0, std::cos(step)));
  const double pixels_per_radian = (off - centre).norm() / step;
  return 2 * static_cast<int>(std::lround(pixels_per_radian));  // W / 2 px per radian
}

}  // namespace cubemap_slam
