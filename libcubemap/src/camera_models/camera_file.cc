#include "cubemap/camera_models/camera_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cubemap/angle_units.h"
#include "cubemap/file_format_error.h"
#include "cubemap/ocam_io.h"

namespace cubemap {
namespace {

/// A comment line our Kalibr files carry (Kalibr's format has no field of view), as our
/// calib_results.txt files do: the lens' full angle in degrees.
constexpr char kFieldOfViewComment[] = "# field of view (degrees): ";

/// The full angle of kFieldOfViewComment in `text`, 0 without one.
double field_of_view_comment(const std::string& text) {
  const size_t at = text.find(kFieldOfViewComment);
  if (at == std::string::npos) return 0.0;
  const double degrees = std::atof(text.c_str() + at + sizeof(kFieldOfViewComment) - 1);
  return std::isfinite(degrees) && degrees > 0.0 && degrees <= 360.0 ? degrees : 0.0;
}

/// The normalized-plane radius of the image corner farthest from the principal point.
double farthest_corner_radius(double fx, double fy, double cx, double cy, int width, int height) {
  double r = 0.0;
  for (double u : {0.0, width - 1.0})
    for (double v : {0.0, height - 1.0}) r = std::max(r, std::hypot((u - cx) / fx, (v - cy) / fy));
  return r;
}

/// Where a Kannala-Brandt camera's cone ends: its polynomial still growing, its radius still
/// inside the farthest image corner (in 0.1 degree steps, up to 180 degrees).
double kannala_brandt_half_angle(const KannalaBrandtModel& m) {
  const double corner = farthest_corner_radius(m.fx, m.fy, m.cx, m.cy, m.width, m.height);
  double theta = 0.0;
  while (theta + 0.1 * kRadiansPerDegree <= 180.0 * kRadiansPerDegree) {
    const double next = theta + 0.1 * kRadiansPerDegree;
    if (!(m.distorted_radius_derivative(next) > 0.0) || m.distorted_radius(next) > corner) break;
    theta = next;
  }
  return theta;
}

/// The cone of a double sphere, extended unified or unified camera: up to the image corner
/// farthest off the axis, rays beyond which land outside the image; the model's own bound
/// (field_of_view_half_angle) when a corner lies beyond what the model unprojects.
template <class Model>
double corner_half_angle(const Model& m) {
  double widest = 0.0;
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(m.width - 1, 0), Eigen::Vector2d(0, m.height - 1),
        Eigen::Vector2d(m.width - 1, m.height - 1)}) {
    Eigen::Vector3d ray;
    if (!m.unproject(corner, &ray) || !(ray.norm() > 0.0)) return m.max_angle;
    widest = std::max(widest, std::acos(std::clamp(ray.z() / ray.norm(), -1.0, 1.0)));
  }
  return std::min(m.max_angle, widest);
}

/// A pinhole's cone: the angle of the farthest corner once undistorted (below 90 degrees).
double pinhole_half_angle(const PinholeRadtanModel& m) {
  double angle = 0.0;
  for (double u : {0.0, m.width - 1.0}) {
    for (double v : {0.0, m.height - 1.0}) {
      const Eigen::Vector2d distorted((u - m.cx) / m.fx, (v - m.cy) / m.fy);
      Eigen::Vector2d undistorted = distorted;
      if (!m.distortion.is_zero() && !m.distortion.undistort_scalar(distorted, &undistorted))
        undistorted = distorted;  // beyond where the distortion inverts: the distorted corner
      angle = std::max(angle, std::atan(undistorted.norm()));
    }
  }
  return std::min(angle, 89.0 * kRadiansPerDegree);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError(path, 0, "cannot open the camera file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// --- YAML files ---------------------------------------------------------------------------

/// A map of a YAML file whose keys errors name as "<name>.<key>" (or "<key>" at the top).
class YamlSection {
 public:
  YamlSection(const std::string& path, const std::string& name, const YAML::Node& node)
      : path_(path), name_(name), node_(node) {}

  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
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

/// Kalibr's and OpenCV's order: k1 k2 p1 p2.
RadialTangential radial_tangential(const std::vector<double>& d) {
  RadialTangential r;
  r.k1 = d[0], r.k2 = d[1], r.p1 = d[2], r.p2 = d[3];
  return r;
}

/// The camera, or nothing for a model and distortion pair of no supported kind.
std::optional<CameraModel> kalibr_camera(const YamlSection& cam) {
  const std::string model = cam.text("camera_model", "");
  const std::string distortion = cam.text("distortion_model", "none");
  const Eigen::Vector2i size = cam.resolution();
  const auto coefficients = [&](size_t n) {
    return distortion == "none" ? std::vector<double>(n, 0.0) : cam.numbers("distortion_coeffs", n);
  };
  if (model == "pinhole" && distortion == "equidistant") {
    const auto k = cam.numbers("intrinsics", 4);
    const auto d = cam.numbers("distortion_coeffs", 4);
    cam.positive_focal(k[0], k[1]);
    KannalaBrandtModel m;
    m.fx = k[0], m.fy = k[1], m.cx = k[2], m.cy = k[3];
    m.k1 = d[0], m.k2 = d[1], m.k3 = d[2], m.k4 = d[3];
    m.width = size.x(), m.height = size.y();
    m.max_angle = kannala_brandt_half_angle(m);
    m.fov_from_image_extent = true;
    return m;
  }
  if (model == "pinhole" && (distortion == "radtan" || distortion == "none")) {
    const auto k = cam.numbers("intrinsics", 4);
    const auto d = coefficients(4);
    cam.positive_focal(k[0], k[1]);
    PinholeRadtanModel m;
    m.fx = k[0], m.fy = k[1], m.cx = k[2], m.cy = k[3];
    m.distortion = radial_tangential(d);
    m.width = size.x(), m.height = size.y();
    m.max_angle = pinhole_half_angle(m);
    m.fov_from_image_extent = true;
    return m;
  }
  if (model == "omni" && (distortion == "radtan" || distortion == "none")) {
    const auto k = cam.numbers("intrinsics", 5);  // xi fu fv pu pv
    const auto d = coefficients(4);
    cam.positive_focal(k[1], k[2]);
    UnifiedModel m;
    m.xi = k[0], m.fx = k[1], m.fy = k[2], m.cx = k[3], m.cy = k[4];
    m.distortion = radial_tangential(d);
    m.width = size.x(), m.height = size.y();
    m.max_angle = corner_half_angle(m);
    m.fov_from_image_extent = true;
    return m;
  }
  if (model == "ds" && distortion == "none") {
    const auto k = cam.numbers("intrinsics", 6);  // xi alpha fu fv pu pv
    cam.positive_focal(k[2], k[3]);
    DoubleSphereModel m;
    m.xi = k[0], m.alpha = k[1], m.fx = k[2], m.fy = k[3], m.cx = k[4], m.cy = k[5];
    m.width = size.x(), m.height = size.y();
    m.max_angle = corner_half_angle(m);
    m.fov_from_image_extent = true;
    return m;
  }
  if (model == "eucm" && distortion == "none") {
    const auto k = cam.numbers("intrinsics", 6);  // alpha beta fu fv pu pv
    cam.positive_focal(k[2], k[3]);
    ExtendedUnifiedModel m;
    m.alpha = k[0], m.beta = k[1], m.fx = k[2], m.fy = k[3], m.cx = k[4], m.cy = k[5];
    m.width = size.x(), m.height = size.y();
    m.max_angle = corner_half_angle(m);
    m.fov_from_image_extent = true;
    return m;
  }
  return std::nullopt;
}

std::vector<CameraModel> read_kalibr(const std::string& path, const YAML::Node& root) {
  std::map<int, std::pair<std::string, YAML::Node>> cameras;  // by N of camN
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
  std::vector<CameraModel> out;
  for (const auto& [n, named] : cameras) {
    const YamlSection cam(path, named.first, named.second);
    if (!named.second.IsMap()) cam.fail(named.second, "camera_model", "expected a camera");
    if (!named.second["camera_model"]) cam.fail(named.second, "camera_model", "missing");
    std::optional<CameraModel> camera = kalibr_camera(cam);
    if (!camera) {
      cam.fail(named.second["camera_model"], "camera_model",
               "'" + cam.text("camera_model", "") + "' with distortion_model '" +
                   cam.text("distortion_model", "none") +
                   "' is not supported (pinhole with equidistant, radtan or none; omni with "
                   "radtan or none; ds; eucm)");
    }
    out.push_back(*camera);
  }
  return out;
}

// --- basalt calibration JSON ------------------------------------------------------------

std::vector<CameraModel> read_basalt(const std::string& path, const std::string& text) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Its byte offset as a line.
    const size_t upto = std::min(e.byte, text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + upto, '\n'));
    throw FileFormatError(path, line, "not valid JSON");
  } catch (const nlohmann::json::exception& e) {
    // What the parser meets after the syntax: a number beyond a double's range (found by the
    // camera_file fuzzer; it escaped as nlohmann's own exception).
    throw FileFormatError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  const auto fail = [&](const std::string& key, const std::string& problem) {
    throw FileFormatError(path, 0, key + ": " + problem);
  };
  if (!root.is_object() || !root.contains("value0") || !root["value0"].is_object())
    fail("value0", "missing (not a basalt calibration)");
  const nlohmann::json& calib = root["value0"];
  if (!calib.contains("intrinsics") || !calib["intrinsics"].is_array())
    fail("value0.intrinsics", "expected a list of cameras");
  if (!calib.contains("resolution") || !calib["resolution"].is_array() ||
      calib["resolution"].size() != calib["intrinsics"].size())
    fail("value0.resolution", "expected a [width, height] per camera");
  std::vector<CameraModel> out;
  for (size_t i = 0; i < calib["intrinsics"].size(); ++i) {
    const std::string where = "value0.intrinsics[" + std::to_string(i) + "]";
    const nlohmann::json& cam = calib["intrinsics"][i];
    if (!cam.is_object() || !cam.contains("camera_type") || !cam["camera_type"].is_string())
      fail(where + ".camera_type", "missing");
    if (!cam.contains("intrinsics") || !cam["intrinsics"].is_object())
      fail(where + ".intrinsics", "missing");
    const std::string type = cam["camera_type"];
    const nlohmann::json& k = cam["intrinsics"];
    const auto number = [&](const char* key) {
      if (!k.contains(key) || !k[key].is_number())
        fail(where + ".intrinsics." + key, "expected a number");
      const double x = k[key];
      if (!std::isfinite(x)) fail(where + ".intrinsics." + key, "expected a finite number");
      return x;
    };
    const nlohmann::json& size = calib["resolution"][i];
    const std::string size_key = "value0.resolution[" + std::to_string(i) + "]";
    if (!size.is_array() || size.size() != 2 || !size[0].is_number_integer() ||
        !size[1].is_number_integer() || size[0] < 1 || size[1] < 1 || size[0] > 100000 ||
        size[1] > 100000)
      fail(size_key, "expected [width, height], whole sizes from 1 to 100000");
    const int width = size[0], height = size[1];
    const double fx = number("fx"), fy = number("fy"), cx = number("cx"), cy = number("cy");
    if (!(fx > 0 && fy > 0)) fail(where + ".intrinsics", "focal lengths must be positive");
    if (type == "kb4") {
      KannalaBrandtModel m;
      m.fx = fx, m.fy = fy, m.cx = cx, m.cy = cy;
      m.k1 = number("k1"), m.k2 = number("k2"), m.k3 = number("k3"), m.k4 = number("k4");
      m.width = width, m.height = height;
      m.max_angle = kannala_brandt_half_angle(m);
      m.fov_from_image_extent = true;
      out.push_back(m);
    } else if (type == "ds") {
      DoubleSphereModel m;
      m.fx = fx, m.fy = fy, m.cx = cx, m.cy = cy, m.xi = number("xi"), m.alpha = number("alpha");
      m.width = width, m.height = height;
      m.max_angle = corner_half_angle(m);
      m.fov_from_image_extent = true;
      out.push_back(m);
    } else if (type == "eucm") {
      ExtendedUnifiedModel m;
      m.fx = fx, m.fy = fy, m.cx = cx, m.cy = cy;
      m.alpha = number("alpha"), m.beta = number("beta");
      m.width = width, m.height = height;
      m.max_angle = corner_half_angle(m);
      m.fov_from_image_extent = true;
      out.push_back(m);
    } else if (type == "ucm") {
      // basalt's alpha form, u = fx x / (alpha d + (1 - alpha) z): xi = alpha / (1 - alpha)
      // and focal lengths f / (1 - alpha) in Mei's form.
      const double alpha = number("alpha");
      if (!(alpha >= 0 && alpha < 1)) fail(where + ".intrinsics.alpha", "expected 0 <= alpha < 1");
      UnifiedModel m;
      m.xi = alpha / (1 - alpha), m.fx = fx / (1 - alpha), m.fy = fy / (1 - alpha);
      m.cx = cx, m.cy = cy;
      m.width = width, m.height = height;
      m.max_angle = corner_half_angle(m);
      m.fov_from_image_extent = true;
      out.push_back(m);
    } else if (type == "pinhole") {
      PinholeRadtanModel m;
      m.fx = fx, m.fy = fy, m.cx = cx, m.cy = cy;
      m.width = width, m.height = height;
      m.max_angle = pinhole_half_angle(m);
      m.fov_from_image_extent = true;
      out.push_back(m);
    } else {
      fail(where + ".camera_type", "'" + type + "' is not supported (kb4, ds, eucm, ucm, pinhole)");
    }
  }
  return out;
}

// --- OpenCV-style YAML: ORB-SLAM3 settings, OpenCV fisheye calibrations ------------------

KannalaBrandtModel kannala_brandt(const Eigen::Vector4d& k, const Eigen::Vector4d& d, int width,
                                  int height) {
  KannalaBrandtModel m;
  m.fx = k[0], m.fy = k[1], m.cx = k[2], m.cy = k[3];
  m.k1 = d[0], m.k2 = d[1], m.k3 = d[2], m.k4 = d[3];
  m.width = width, m.height = height;
  m.max_angle = kannala_brandt_half_angle(m);
  m.fov_from_image_extent = true;
  return m;
}

/// Four numbers read one after the other, so that an error names the first one missing.
template <typename Number>
Eigen::Vector4d numbers_in_order(const Number& number, const std::array<const char*, 4>& keys) {
  Eigen::Vector4d out;
  for (int i = 0; i < 4; ++i) out[i] = number(keys[i]);
  return out;
}

void check_focal(const YamlSection& file, const std::string& key, double fx, double fy) {
  if (!(fx > 0 && fy > 0)) file.fail(file.at(key), key, "focal lengths must be positive");
}

/// ORB-SLAM3's settings: `Camera.type` KannalaBrandt8 or PinHole, the intrinsics as
/// Camera1.fx ... (its newer files) or Camera.fx ..., `Camera.width` / `Camera.height`.
CameraModel read_orbslam3(const YamlSection& file) {
  const std::string prefix = file.has("Camera1.fx") ? "Camera1." : "Camera.";
  const auto number = [&](const std::string& key) { return file.number(prefix + key); };
  const std::string type = file.text("Camera.type", "");
  const int width = file.size("Camera.width"), height = file.size("Camera.height");
  const Eigen::Vector4d k = numbers_in_order(number, {"fx", "fy", "cx", "cy"});
  check_focal(file, prefix + "fx", k[0], k[1]);
  if (type == "KannalaBrandt8")
    return kannala_brandt(k, numbers_in_order(number, {"k1", "k2", "k3", "k4"}), width, height);
  if (type == "PinHole") {
    PinholeRadtanModel m;
    m.fx = k[0], m.fy = k[1], m.cx = k[2], m.cy = k[3];
    m.distortion.k1 = number("k1"), m.distortion.k2 = number("k2");
    m.distortion.p1 = number("p1"), m.distortion.p2 = number("p2");
    if (file.has(prefix + "k3")) m.distortion.k3 = number("k3");
    m.width = width, m.height = height;
    m.max_angle = pinhole_half_angle(m);
    m.fov_from_image_extent = true;
    return m;
  }
  file.fail(file.at("Camera.type"), "Camera.type",
            "'" + type + "' is not supported (KannalaBrandt8, PinHole)");
}

/// An OpenCV fisheye calibration as cv::FileStorage writes it: K (3x3) and D (4 values) as
/// OpenCV matrices (or camera_matrix / distortion_coefficients), image_width, image_height.
CameraModel read_opencv_fisheye(const YamlSection& file) {
  const std::string k_key = file.has("K") ? "K" : "camera_matrix";
  const std::string d_key = file.has("D") ? "D" : "distortion_coefficients";
  const std::vector<double> k = file.matrix(k_key, 9);
  const std::vector<double> d = file.matrix(d_key, 4);
  check_focal(file, k_key, k[0], k[4]);
  return kannala_brandt(Eigen::Vector4d(k[0], k[4], k[2], k[5]),
                        Eigen::Vector4d(d[0], d[1], d[2], d[3]), file.size("image_width"),
                        file.size("image_height"));
}

// --- stella_vslam's camera configuration ---------------------------------------------------

/// `Camera:` with `model` fisheye (k1..k4) or perspective (k1 k2 p1 p2 k3), fx fy cx cy,
/// cols, rows.
CameraModel read_stella(const YamlSection& camera) {
  const std::string model = camera.text("model", "");
  const int width = camera.size("cols"), height = camera.size("rows");
  const auto number = [&](const std::string& key) { return camera.number(key); };
  const Eigen::Vector4d k = numbers_in_order(number, {"fx", "fy", "cx", "cy"});
  check_focal(camera, "fx", k[0], k[1]);
  if (model == "fisheye")
    return kannala_brandt(k, numbers_in_order(number, {"k1", "k2", "k3", "k4"}), width, height);
  if (model == "perspective") {
    PinholeRadtanModel m;
    m.fx = k[0], m.fy = k[1], m.cx = k[2], m.cy = k[3];
    m.distortion.k1 = camera.number("k1"), m.distortion.k2 = camera.number("k2");
    m.distortion.p1 = camera.number("p1"), m.distortion.p2 = camera.number("p2");
    m.distortion.k3 = camera.has("k3") ? camera.number("k3") : 0.0;
    m.width = width, m.height = height;
    m.max_angle = pinhole_half_angle(m);
    m.fov_from_image_extent = true;
    return m;
  }
  camera.fail(camera.at("model"), "model",
              "'" + model + "' is not supported (fisheye, perspective)");
}

}  // namespace

std::vector<CameraModel> parse_camera_models(const std::string& text, const std::string& name) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') return read_basalt(name, text);
  if (text.find("Camera.a0") != std::string::npos ||
      text.find("Camera.pol0") != std::string::npos) {
    try {
      return {OcamModel(parse_cubemapslam_yaml(text, name))};
    } catch (const std::invalid_argument& e) {
      throw FileFormatError(name, 0, e.what());
    }
  }
  // YAML: OpenCV's "%YAML:1.0" header is not YAML 1.2's; a blank line in its place keeps the
  // line numbers.
  std::string yaml = text;
  const bool opencv_header = yaml.compare(first == std::string::npos ? 0 : first, 6, "%YAML:") == 0;
  if (opencv_header) yaml.erase(first, yaml.find('\n', first) - first);
  YAML::Node root;
  bool parsed = true;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    if (opencv_header) throw FileFormatError(name, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
    parsed = false;  // not YAML: perhaps calib_results.txt
  }
  if (parsed && root.IsMap()) {
    try {
      const YamlSection file(name, "", root);
      bool kalibr = false;
      for (const auto& entry : root)
        kalibr = kalibr || (entry.second.IsMap() && entry.second["camera_model"]);
      if (kalibr) {
        std::vector<CameraModel> cameras = read_kalibr(name, root);
        if (const double fov = field_of_view_comment(text); fov > 0.0)
          for (CameraModel& c : cameras) c = with_field_of_view(c, fov / 2.0 * kRadiansPerDegree);
        return cameras;
      }
      if (file.has("Camera.type") || file.has("Camera1.fx")) return {read_orbslam3(file)};
      if ((file.has("K") || file.has("camera_matrix")) &&
          (file.has("D") || file.has("distortion_coefficients")))
        return {read_opencv_fisheye(file)};
      if (root["Camera"] && root["Camera"].IsMap() && root["Camera"]["model"])
        return {read_stella(YamlSection(name, "Camera", root["Camera"]))};
    } catch (const YAML::Exception& e) {
      throw FileFormatError(name, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
    }
    if (opencv_header)
      throw FileFormatError(name, 0,
                            "no camera of a known kind (ORB-SLAM3, OpenCV fisheye, CubemapSLAM)");
  }
  std::istringstream in(text);
  try {
    return {OcamModel(parse_ocam_calib_txt(in, name))};
  } catch (const std::invalid_argument& e) {
    throw FileFormatError(name, 0, e.what());
  }
}

std::vector<CameraModel> read_camera_models(const std::string& path) {
  return parse_camera_models(read_text(path), path);
}

CameraModel read_camera_model(const std::string& path, size_t index) {
  std::vector<CameraModel> cameras = read_camera_models(path);
  if (index >= cameras.size())
    throw FileFormatError(path, 0,
                          "has " + std::to_string(cameras.size()) + " camera" +
                              (cameras.size() == 1 ? "" : "s") + ", no camera " +
                              std::to_string(index));
  return cameras[index];
}

}  // namespace cubemap

namespace cubemap {
namespace {

std::string list(std::initializer_list<double> values) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  bool first = true;
  for (double v : values) {
    out << (first ? "" : ", ") << v;
    first = false;
  }
  out << "]";
  return out.str();
}

std::string kalibr_text(const std::string& model, const std::string& distortion,
                        const std::string& intrinsics, const std::string& coefficients, int width,
                        int height, double max_angle) {
  std::ostringstream out;
  out.precision(10);
  out << "# written by cubemap_slam: a Kalibr camchain with one camera\n"
      << kFieldOfViewComment << 2.0 * max_angle / kRadiansPerDegree << "\n"
      << "cam0:\n  camera_model: " << model << "\n  distortion_model: " << distortion
      << "\n  intrinsics: " << intrinsics << "\n";
  if (!coefficients.empty()) out << "  distortion_coeffs: " << coefficients << "\n";
  out << "  resolution: [" << width << ", " << height << "]\n";
  return out.str();
}

}  // namespace

std::string camera_file_text(const CameraModel& camera) {
  if (const auto* ocam = std::get_if<OcamModel>(&camera)) {
    std::ostringstream out;
    write_ocam_calib_txt(*ocam, out);
    return out.str();
  }
  if (const auto* m = std::get_if<KannalaBrandtModel>(&camera))
    return kalibr_text("pinhole", "equidistant", list({m->fx, m->fy, m->cx, m->cy}),
                       list({m->k1, m->k2, m->k3, m->k4}), m->width, m->height, m->max_angle);
  if (const auto* m = std::get_if<DoubleSphereModel>(&camera))
    return kalibr_text("ds", "none", list({m->xi, m->alpha, m->fx, m->fy, m->cx, m->cy}), "",
                       m->width, m->height, field_of_view_half_angle(*m));
  if (const auto* m = std::get_if<ExtendedUnifiedModel>(&camera))
    return kalibr_text("eucm", "none", list({m->alpha, m->beta, m->fx, m->fy, m->cx, m->cy}), "",
                       m->width, m->height, field_of_view_half_angle(*m));
  if (const auto* m = std::get_if<UnifiedModel>(&camera))
    return kalibr_text(
        "omni", "radtan", list({m->xi, m->fx, m->fy, m->cx, m->cy}),
        list({m->distortion.k1, m->distortion.k2, m->distortion.p1, m->distortion.p2}), m->width,
        m->height, field_of_view_half_angle(*m));
  const auto& m = std::get<PinholeRadtanModel>(camera);
  return kalibr_text("pinhole", "radtan", list({m.fx, m.fy, m.cx, m.cy}),
                     list({m.distortion.k1, m.distortion.k2, m.distortion.p1, m.distortion.p2}),
                     m.width, m.height, m.max_angle);
}

}  // namespace cubemap
