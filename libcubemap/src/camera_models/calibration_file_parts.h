#pragma once

// What the readers of calibration files share (camera_file.cc, camera_rig_file.cc): a YAML
// map whose errors name the file, the line and the key, the file's text, Kalibr's camera
// sections, JSON numbers, OpenCV's YAML header. Not installed.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cubemap/file_format_error.h"

namespace cubemap {
namespace internal {

/// A map of a YAML file whose keys errors name as "<name>.<key>" (or "<key>" at the top).
class YamlSection {
 public:
  YamlSection(const std::string& path, const std::string& name, const YAML::Node& node)
      : path_(path), name_(name), node_(node) {}

  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  const std::string& path() const { return path_; }
  YAML::Node at(const std::string& key) const { return node_[key]; }

  double number(const std::string& key) const {
    const YAML::Node value = node_[key];
    if (!value) fail(node_, key, "missing");
    double x = 0.0;
    try {
      x = value.as<double>();
    } catch (const YAML::Exception&) {
      fail(value, key, "expected a number, not '" + value.Scalar() + "'");
    }
    if (!std::isfinite(x)) fail(value, key, "expected a finite number");
    return x;
  }

  /// A whole size from 1 to 100000.
  int size(const std::string& key) const {
    const double x = number(key);
    if (!(x >= 1 && x <= 100000 && x == std::floor(x)))
      fail(node_[key], key, "expected a whole size from 1 to 100000");
    return static_cast<int>(x);
  }

  /// The `data` of an OpenCV matrix (`!!opencv-matrix` with rows, cols, dt, data).
  std::vector<double> matrix(const std::string& key, size_t count) const {
    const YAML::Node value = node_[key];
    if (!value) fail(node_, key, "missing");
    if (!value.IsMap()) fail(value, key, "expected an OpenCV matrix (rows, cols, dt, data)");
    return YamlSection(path_, qualified(key), value).numbers("data", count);
  }

  std::string text(const std::string& key, const std::string& fallback) const {
    const YAML::Node value = node_[key];
    if (!value) return fallback;
    if (!value.IsScalar()) fail(value, key, "expected a name");
    return value.as<std::string>();
  }

  std::vector<double> numbers(const std::string& key, size_t count) const {
    const YAML::Node value = node_[key];
    if (!value) fail(node_, key, "missing");
    if (!value.IsSequence() || value.size() != count)
      fail(value, key, "expected a list of " + std::to_string(count) + " numbers");
    std::vector<double> out;
    for (const YAML::Node& x : value) {
      try {
        out.push_back(x.as<double>());
      } catch (const YAML::Exception&) {
        fail(x, key, "expected a number, not '" + x.Scalar() + "'");
      }
      if (!std::isfinite(out.back())) fail(x, key, "expected a finite number");
    }
    return out;
  }

  /// `resolution: [width, height]`, each 1..100000.
  Eigen::Vector2i resolution() const {
    const std::vector<double> size = numbers("resolution", 2);
    for (double s : size)
      if (!(s >= 1 && s <= 100000 && s == std::floor(s)))
        fail(node_["resolution"], "resolution", "expected two whole sizes from 1 to 100000");
    return Eigen::Vector2i(static_cast<int>(size[0]), static_cast<int>(size[1]));
  }

  void positive_focal(double fx, double fy) const {
    if (!(fx > 0 && fy > 0))
      fail(node_["intrinsics"], "intrinsics", "focal lengths must be positive");
  }

  /// At the node's line, or the camera's where the node is missing.
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& problem) const {
    int line = line_of(at);
    if (line == 0) line = line_of(node_);
    throw FileFormatError(path_, line, qualified(key) + ": " + problem);
  }

  std::string qualified(const std::string& key) const {
    return name_.empty() ? key : name_ + "." + key;
  }

  /// 1-based; 0 for a node that is not there (a missing key: Mark() would throw).
  static int line_of(const YAML::Node& node) {
    return node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  }

 private:
  std::string path_, name_;
  YAML::Node node_;
};

/// The whole text of a calibration file; FileFormatError when it cannot be opened or is no
/// regular file of at most 16 MB (a device or a pipe named by a rig file would never end).
inline std::string read_calibration_text(const std::string& path) {
  std::error_code error;
  const bool regular = std::filesystem::is_regular_file(path, error);
  if (error || !std::filesystem::exists(path, error))
    throw FileFormatError(path, 0, "cannot open the camera file");
  if (!regular) throw FileFormatError(path, 0, "not a regular file");
  if (std::filesystem::file_size(path, error) > (16u << 20))
    throw FileFormatError(path, 0, "larger than 16 MB: not a calibration file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError(path, 0, "cannot open the camera file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A Kalibr camchain's camera sections (`camN:`) by N: (key, section).
inline std::map<int, std::pair<std::string, YAML::Node>> kalibr_camera_sections(
    const std::string& path, const YAML::Node& root) {
  std::map<int, std::pair<std::string, YAML::Node>> cameras;
  for (const auto& entry : root) {
    if (!entry.first.IsScalar()) continue;
    const std::string key = entry.first.Scalar();
    if (key.size() > 3 && key.compare(0, 3, "cam") == 0 &&
        key.find_first_not_of("0123456789", 3) == std::string::npos) {
      if (key.size() > 3 + 4) {
        const int line = entry.first.Mark().line;
        throw FileFormatError(path, line >= 0 ? line + 1 : 0,
                              key + ": camera numbers have at most 4 digits");
      }
      cameras[std::stoi(key.substr(3))] = {key, entry.second};
    }
  }
  return cameras;
}

/// A finite number at `object[key]` of a JSON file; FileFormatError "<where>.<key>: ..." else.
inline double json_number(const nlohmann::json& object, const char* key, const std::string& path,
                          const std::string& where) {
  if (!object.contains(key) || !object[key].is_number())
    throw FileFormatError(path, 0, where + "." + key + ": expected a number");
  const double x = object[key];
  if (!std::isfinite(x))
    throw FileFormatError(path, 0, where + "." + key + ": expected a finite number");
  return x;
}

/// A calibration file's text as YAML. OpenCV's "%YAML:1.0" header is not YAML 1.2's: a blank
/// line takes its place, so that line numbers hold. `root` is empty when the text is not YAML
/// at all (and had no such header: then it throws FileFormatError).
struct CalibrationYaml {
  YAML::Node root;
  bool opencv_header = false;
  bool parsed = false;
};
inline CalibrationYaml load_calibration_yaml(const std::string& text, const std::string& name) {
  CalibrationYaml out;
  const size_t first = text.find_first_not_of(" \t\r\n");
  std::string yaml = text;
  out.opencv_header = yaml.compare(first == std::string::npos ? 0 : first, 6, "%YAML:") == 0;
  if (out.opencv_header) yaml.erase(first, yaml.find('\n', first) - first);
  try {
    out.root = YAML::Load(yaml);
    out.parsed = true;
  } catch (const YAML::Exception& e) {
    if (out.opencv_header)
      throw FileFormatError(name, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
  return out;
}

}  // namespace internal
}  // namespace cubemap
