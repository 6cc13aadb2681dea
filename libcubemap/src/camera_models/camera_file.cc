#include "cubemap/camera_models/camera_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "calibration_file_parts.h"
#include "cubemap/angle_units.h"
#include "cubemap/file_format_error.h"
#include "cubemap/ocam_io.h"

namespace cubemap {
namespace {

using internal::YamlSection;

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
  const auto cameras = internal::kalibr_camera_sections(path, root);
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

/// A EuRoC sensor.yaml (mav0/camN/sensor.yaml): Kalibr's keys at the top, with its own names
/// `distortion_coefficients` and `radial-tangential`.
CameraModel read_euroc_sensor(const YamlSection& file, const YAML::Node& root) {
  YAML::Node as_kalibr = YAML::Clone(root);
  const std::string distortion = file.text("distortion_model", "none");
  as_kalibr["distortion_model"] = distortion == "radial-tangential" ? "radtan" : distortion;
  if (file.has("distortion_coefficients"))
    as_kalibr["distortion_coeffs"] = root["distortion_coefficients"];
  const YamlSection camera(file.path(), "", as_kalibr);
  const std::optional<CameraModel> model = kalibr_camera(camera);
  if (!model)
    file.fail(root["camera_model"], "camera_model",
              "'" + file.text("camera_model", "") + "' with distortion_model '" + distortion +
                  "' is not supported (pinhole with radial-tangential, equidistant or none)");
  return *model;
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
      return internal::json_number(k, key, path, where + ".intrinsics");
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

/// One camera of ORB-SLAM3's settings: `Camera.type` KannalaBrandt8 or PinHole, the
/// intrinsics as `prefix`fx ... (Camera1. and Camera2. in its newer files, Camera. in older
/// ones), `Camera.width` / `Camera.height`.
CameraModel read_orbslam3(const YamlSection& file, const std::string& prefix) {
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

/// ORB-SLAM3's cameras: Camera1 (or Camera), and Camera2 of a stereo pair.
std::vector<CameraModel> read_orbslam3(const YamlSection& file) {
  if (!file.has("Camera1.fx")) return {read_orbslam3(file, "Camera.")};
  std::vector<CameraModel> cameras{read_orbslam3(file, "Camera1.")};
  if (file.has("Camera2.fx")) cameras.push_back(read_orbslam3(file, "Camera2."));
  return cameras;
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
  const internal::CalibrationYaml yaml = internal::load_calibration_yaml(text, name);
  const YAML::Node& root = yaml.root;
  if (yaml.parsed && root.IsMap()) {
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
      if (file.has("camera_model") && file.has("T_BS")) return {read_euroc_sensor(file, root)};
      if (file.has("Camera.type") || file.has("Camera1.fx")) return read_orbslam3(file);
      if ((file.has("K") || file.has("camera_matrix")) &&
          (file.has("D") || file.has("distortion_coefficients")))
        return {read_opencv_fisheye(file)};
      if (root["Camera"] && root["Camera"].IsMap() && root["Camera"]["model"])
        return {read_stella(YamlSection(name, "Camera", root["Camera"]))};
    } catch (const YAML::Exception& e) {
      throw FileFormatError(name, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
    }
    if (yaml.opencv_header)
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
  return parse_camera_models(internal::read_calibration_text(path), path);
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
