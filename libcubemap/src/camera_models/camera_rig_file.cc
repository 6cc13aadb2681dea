#include "cubemap/camera_models/camera_rig_file.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "calibration_file_parts.h"
#include "cubemap/camera_models/camera_file.h"
#include "cubemap/file_format_error.h"

namespace cubemap {
namespace {

using internal::YamlSection;

constexpr double kOrthonormalTolerance = 1e-3;

/// The rigid transform of a row-major 3x4 or 4x4 matrix (`m` holds its rows * 4 numbers);
/// `fail(problem)` reports what is wrong with it. The rotation is the nearest orthonormal
/// one: calibration files print a dozen digits.
template <typename Fail>
Rigid3d rigid_from_rows(const std::vector<double>& m, size_t rows, const Fail& fail) {
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = m[i * 4 + j];
    t[i] = m[i * 4 + 3];
  }
  if (rows == 4) {
    const double off = std::abs(m[12]) + std::abs(m[13]) + std::abs(m[14]) + std::abs(m[15] - 1);
    if (!(off <= 1e-6)) fail("the last row must be [0, 0, 0, 1]");
  }
  const double error = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(error <= kOrthonormalTolerance)) {
    char problem[120];
    std::snprintf(problem, sizeof(problem),
                  "not a rotation: R^T R is %.3g away from the identity (at most %.0e)", error,
                  kOrthonormalTolerance);
    fail(problem);
  }
  if (!(r.determinant() > 0)) fail("not a rotation: a reflection (determinant below 0)");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Rigid3d(Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose()), t);
}

/// A 4x4 transform written as four rows of four numbers (Kalibr's form and ours).
Rigid3d nested_transform(const YamlSection& section, const std::string& key) {
  const YAML::Node value = section.at(key);
  if (!value) section.fail(value, key, "missing");
  const std::string expected = "expected a 4x4 matrix: four rows of four numbers";
  if (!value.IsSequence() || value.size() != 4) section.fail(value, key, expected);
  std::vector<double> m;
  for (const YAML::Node& row : value) {
    if (!row.IsSequence() || row.size() != 4) section.fail(row, key, expected);
    for (const YAML::Node& x : row) {
      double number = 0.0;
      try {
        number = x.as<double>();
      } catch (const YAML::Exception&) {
        section.fail(x, key, "expected a number, not '" + x.Scalar() + "'");
      }
      if (!std::isfinite(number)) section.fail(x, key, "expected a finite number");
      m.push_back(number);
    }
  }
  return rigid_from_rows(m, 4, [&](const std::string& p) { section.fail(value, key, p); });
}

/// An OpenCV matrix (rows, cols, data) of 3x4 or 4x4 numbers.
Rigid3d opencv_transform(const YamlSection& file, const std::string& key, size_t rows) {
  const std::vector<double> m = file.matrix(key, rows * 4);
  return rigid_from_rows(m, rows, [&](const std::string& p) { file.fail(file.at(key), key, p); });
}

// --- the kinds of files -----------------------------------------------------------------

CameraRig kalibr_rig(const std::string& name, const YAML::Node& root,
                     const std::vector<CameraModel>& models) {
  const auto sections = internal::kalibr_camera_sections(name, root);
  bool imu = true;
  for (const auto& [n, named] : sections) imu = imu && named.second["T_cam_imu"];
  CameraRig rig;
  rig.body = imu ? "imu" : sections.begin()->second.first;
  Rigid3d previous;
  std::string previous_name;
  size_t i = 0;
  for (const auto& [n, named] : sections) {
    const YamlSection cam(name, named.first, named.second);
    Rigid3d pose;
    if (imu) {
      pose = nested_transform(cam, "T_cam_imu");
    } else if (i > 0) {
      if (!cam.has("T_cn_cnm1"))
        cam.fail(named.second, "T_cn_cnm1",
                 "missing: the pose of " + named.first + " from " + previous_name +
                     " (every camera after the first needs it, or every camera T_cam_imu)");
      pose = nested_transform(cam, "T_cn_cnm1") * previous;
    }
    rig.cameras.push_back({models.at(i), pose, named.first});
    previous = pose;
    previous_name = named.first;
    ++i;
  }
  return rig;
}

CameraRig basalt_rig(const std::string& name, const std::string& text,
                     const std::vector<CameraModel>& models) {
  const nlohmann::json root = nlohmann::json::parse(text);  // read_camera_models parsed it
  const nlohmann::json& calib = root["value0"];
  const auto fail = [&](const std::string& key, const std::string& problem) {
    throw FileFormatError(name, 0, key + ": " + problem);
  };
  CameraRig rig;
  rig.body = "imu";
  if (!calib.contains("T_imu_cam")) {
    if (models.size() == 1) return single_camera_rig(models[0]);
    fail("value0.T_imu_cam", "missing: the cameras' poses");
  }
  const nlohmann::json& poses = calib["T_imu_cam"];
  if (!poses.is_array() || poses.size() != models.size())
    fail("value0.T_imu_cam",
         "expected one pose per camera (" + std::to_string(models.size()) + ")");
  for (size_t i = 0; i < models.size(); ++i) {
    const std::string where = "value0.T_imu_cam[" + std::to_string(i) + "]";
    const nlohmann::json& pose = poses[i];
    if (!pose.is_object()) fail(where, "expected px py pz qx qy qz qw");
    const auto number = [&](const char* key) {
      return internal::json_number(pose, key, name, where);
    };
    const Eigen::Vector3d t(number("px"), number("py"), number("pz"));
    const Eigen::Quaterniond q(number("qw"), number("qx"), number("qy"), number("qz"));
    if (!(std::abs(q.norm() - 1.0) <= kOrthonormalTolerance))
      fail(where, "not a rotation: the quaternion's norm is " + std::to_string(q.norm()));
    const Rigid3d imu_from_cam(q, t);
    rig.cameras.push_back({models[i], imu_from_cam.inverse(), "cam" + std::to_string(i)});
  }
  return rig;
}

CameraRig orbslam3_rig(const YamlSection& file, const std::vector<CameraModel>& models) {
  if (models.size() == 1) {
    CameraRig rig = single_camera_rig(models[0]);
    rig.cameras[0].name = rig.body = "Camera1";
    return rig;
  }
  Rigid3d c1_from_c2;
  if (file.has("Stereo.T_c1_c2"))
    c1_from_c2 = opencv_transform(file, "Stereo.T_c1_c2", 4);
  else if (file.has("Tlr"))
    c1_from_c2 = opencv_transform(file, "Tlr", 3);
  else
    file.fail(file.at("Camera2.fx"), "Stereo.T_c1_c2", "missing: the pose of Camera2");
  CameraRig rig;
  rig.body = "Camera1";
  rig.cameras.push_back({models[0], Rigid3d(), "Camera1"});
  rig.cameras.push_back({models[1], c1_from_c2.inverse(), "Camera2"});
  return rig;
}

CameraRig own_rig(const std::string& name, const YAML::Node& node) {
  const YamlSection rig_section(name, "rig", node);
  const YAML::Node list = node["cameras"];
  if (!list || !list.IsSequence() || list.size() == 0)
    rig_section.fail(list, "cameras", "expected a list of cameras");
  const std::filesystem::path folder = std::filesystem::path(name).parent_path();
  CameraRig rig;
  rig.body = rig_section.text("body", "cam0");
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string where = "rig.cameras[" + std::to_string(k) + "]";
    const YamlSection cam(name, where, list[k]);
    if (!list[k].IsMap()) cam.fail(list[k], "file", "expected a camera (file, index, T_cam_body)");
    const std::string file = cam.text("file", "");
    if (file.empty()) cam.fail(list[k], "file", "missing: the camera's calibration file");
    size_t index = 0;
    if (cam.has("index")) {
      const double x = cam.number("index");
      if (!(x >= 0 && x <= 10000 && x == std::floor(x)))
        cam.fail(cam.at("index"), "index", "expected a camera number from 0");
      index = static_cast<size_t>(x);
    }
    const std::filesystem::path path =
        std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : folder / file;
    std::vector<CameraModel> models;
    try {
      models = read_camera_models(path.string());
    } catch (const FileFormatError& e) {
      cam.fail(cam.at("file"), "file", e.what());
    }
    if (index >= models.size())
      cam.fail(cam.at("index"), "index",
               path.string() + " has " + std::to_string(models.size()) + " camera(s), no camera " +
                   std::to_string(index));
    rig.cameras.push_back({models[index], nested_transform(cam, "T_cam_body"),
                           cam.text("name", "cam" + std::to_string(k))});
  }
  return rig;
}

}  // namespace

CameraRig parse_camera_rig(const std::string& text, const std::string& name) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{')
    return basalt_rig(name, text, parse_camera_models(text, name));
  const internal::CalibrationYaml yaml = internal::load_calibration_yaml(text, name);
  if (yaml.parsed && yaml.root.IsMap()) {
    try {
      const YAML::Node& root = yaml.root;
      if (root["rig"] && root["rig"].IsMap()) return own_rig(name, root["rig"]);
      bool kalibr = false;
      for (const auto& entry : root)
        kalibr = kalibr || (entry.second.IsMap() && entry.second["camera_model"]);
      if (kalibr) return kalibr_rig(name, root, parse_camera_models(text, name));
      const YamlSection file(name, "", root);
      if (file.has("camera_model") && file.has("T_BS")) {
        // A EuRoC sensor.yaml: one camera on the body (the IMU), T_BS = body_from_sensor.
        CameraRig rig;
        rig.body = "imu";
        rig.cameras.push_back({parse_camera_models(text, name).at(0),
                               opencv_transform(file, "T_BS", 4).inverse(), "cam0"});
        return rig;
      }
      if (file.has("Camera.type") || file.has("Camera1.fx"))
        return orbslam3_rig(file, parse_camera_models(text, name));
    } catch (const YAML::Exception& e) {
      throw FileFormatError(name, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
    }
  }
  const std::vector<CameraModel> models = parse_camera_models(text, name);
  if (models.size() != 1)
    throw FileFormatError(name, 0,
                          std::to_string(models.size()) + " cameras and no poses for them");
  return single_camera_rig(models[0]);
}

CameraRig read_camera_rig(const std::string& path) {
  return parse_camera_rig(internal::read_calibration_text(path), path);
}

std::string camera_rig_text(const CameraRig& rig, const std::vector<std::string>& camera_files) {
  if (camera_files.size() != rig.size())
    throw std::invalid_argument("camera_rig_text: " + std::to_string(rig.size()) + " cameras, " +
                                std::to_string(camera_files.size()) + " files");
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "rig" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "body" << YAML::Value << rig.body;
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (size_t i = 0; i < rig.size(); ++i) {
    const RigCamera& c = rig.cameras[i];
    const Eigen::Matrix3d r = c.cam_from_body.rotation_matrix();
    const Eigen::Vector3d& t = c.cam_from_body.translation;
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << c.name;
    out << YAML::Key << "file" << YAML::Value << camera_files[i];
    out << YAML::Key << "index" << YAML::Value << 0;
    out << YAML::Key << "T_cam_body" << YAML::Value << YAML::BeginSeq;
    for (int row = 0; row < 3; ++row)
      out << YAML::Flow << YAML::BeginSeq << r(row, 0) + 0.0 << r(row, 1) + 0.0 << r(row, 2) + 0.0
          << t[row] + 0.0 << YAML::EndSeq;
    out << YAML::Flow << YAML::BeginSeq << 0.0 << 0.0 << 0.0 << 1.0 << YAML::EndSeq;
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  return std::string(
             "# cubemap_slam camera rig: each camera's calibration file (relative to this "
             "file's folder),\n# the camera's index in it and its pose T_cam_body (x_cam = "
             "T_cam_body x_body).\n") +
         out.c_str() + "\n";
}

}  // namespace cubemap
