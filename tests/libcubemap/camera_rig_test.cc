// Camera rigs through read_camera_rig: the shared basalt calibrations' real extrinsics (stereo
// baselines of TUM-VI, a RealSense T265 and EuRoC), the same poses written as a Kalibr
// camchain, ORB-SLAM3 stereo settings and our rig YAML, and errors that name file, line, key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/camera_rig_file.h"
#include "cubemap/file_format_error.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::filesystem::path temp_folder(const std::string& name) {
  const auto folder = std::filesystem::temp_directory_path() / ("camera_rig_test_" + name);
  std::filesystem::create_directories(folder);
  return folder;
}

std::string write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

std::string error_of(const std::string& name, const std::string& text) {
  try {
    read_camera_rig(write_file(temp_folder("errors") / name, text));
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "";
}

/// Row-major 4x4 of a transform, as Kalibr writes it.
std::string kalibr_matrix(const Rigid3d& t, const std::string& indent) {
  const Eigen::Matrix3d r = t.rotation_matrix();
  std::ostringstream out;
  out.precision(17);
  for (int i = 0; i < 3; ++i)
    out << indent << "- [" << r(i, 0) << ", " << r(i, 1) << ", " << r(i, 2) << ", "
        << t.translation[i] << "]\n";
  out << indent << "- [0.0, 0.0, 0.0, 1.0]\n";
  return out.str();
}

std::string kalibr_camera(const std::string& name, double fx) {
  std::ostringstream out;
  out.precision(17);
  out << name << ":\n  camera_model: pinhole\n  distortion_model: equidistant\n"
      << "  intrinsics: [" << fx << ", " << fx << ", 255.0, 256.0]\n"
      << "  distortion_coeffs: [0.0035, 0.0007, -0.002, 0.0002]\n  resolution: [512, 512]\n";
  return out.str();
}

double distance(const Rigid3d& a, const Rigid3d& b) {
  return (a.translation - b.translation).norm() + rotation_angle_between(a.rotation, b.rotation);
}

Rigid3d pose(double rx, double ry, double rz, const Eigen::Vector3d& t) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX());
  return Rigid3d(q, t);
}

// The baselines and relative rotations below are computed from each file's published
// T_imu_cam numbers (cam1_from_cam0 = T_imu_cam1^-1 T_imu_cam0, by hand in numpy).
TEST(CameraRig, BasaltStereoCalibrationsGiveTheirPublishedBaselines) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  struct Case {
    const char* file;
    double baseline_m, rotation_deg, cam0_x_in_cam1;
  };
  for (const Case& c : {Case{"tumvi_512_ds_calib.json", 0.101000, 2.7370, -0.10096786},
                        Case{"tumvi_512_eucm_calib.json", 0.101000, 2.7370, -0.10096786},
                        Case{"t265_kb4_calib.json", 0.063229, 0.4678, -0.06322615},
                        Case{"euroc_ds_calib.json", 0.110232, 0.8486, -0.11023128}}) {
    SCOPED_TRACE(c.file);
    const CameraRig rig = read_camera_rig(data + "/calib/basalt/" + c.file);
    ASSERT_EQ(rig.size(), 2u);
    EXPECT_EQ(rig.body, "imu");
    EXPECT_EQ(rig.cameras[1].name, "cam1");
    EXPECT_NEAR(rig.baseline(0, 1), c.baseline_m, 1e-6);
    const Rigid3d cam1_from_cam0 = rig.cam_from_cam(1, 0);
    EXPECT_NEAR(rotation_angle_between(cam1_from_cam0.rotation, Eigen::Quaterniond::Identity()),
                c.rotation_deg * kDeg, 1e-4 * kDeg);
    // cam0 is the left camera: its centre lies to the left (-x) of cam1's.
    EXPECT_NEAR(cam1_from_cam0.translation.x(), c.cam0_x_in_cam1, 1e-8);
    // The intrinsics are read_camera_models' own.
    EXPECT_EQ(model_name(rig.cameras[0].camera),
              model_name(read_camera_models(data + "/calib/basalt/" + c.file)[0]));
  }
}

TEST(CameraRig, KalibrCamchainChainsEachCameraOnThePreviousOne) {
  // Three cameras: cam1 beside cam0, cam2 turned 90 degrees to the right of cam1.
  const Rigid3d c1_c0 = pose(0.01, -0.02, 0.005, Eigen::Vector3d(-0.1, 0.002, -0.001));
  const Rigid3d c2_c1 = pose(0.0, M_PI / 2, 0.0, Eigen::Vector3d(0.03, 0.0, -0.05));
  const std::string text = kalibr_camera("cam0", 190.0) + kalibr_camera("cam1", 191.0) +
                           "  T_cn_cnm1:\n" + kalibr_matrix(c1_c0, "  ") +
                           kalibr_camera("cam2", 192.0) + "  T_cn_cnm1:\n" +
                           kalibr_matrix(c2_c1, "  ");
  const CameraRig rig = read_camera_rig(write_file(temp_folder("kalibr") / "chain.yaml", text));
  ASSERT_EQ(rig.size(), 3u);
  EXPECT_EQ(rig.body, "cam0");
  EXPECT_EQ(rig.cameras[2].name, "cam2");
  EXPECT_LT(distance(rig.cameras[0].cam_from_body, Rigid3d()), 1e-15);
  EXPECT_LT(distance(rig.cameras[1].cam_from_body, c1_c0), 1e-12);
  EXPECT_LT(distance(rig.cameras[2].cam_from_body, c2_c1 * c1_c0), 1e-12);
  EXPECT_LT(distance(rig.cam_from_cam(2, 1), c2_c1), 1e-12);
  EXPECT_DOUBLE_EQ(std::get<KannalaBrandtModel>(rig.cameras[2].camera).fx, 192.0);
}

TEST(CameraRig, KalibrImuCamchainPutsTheBodyAtTheImu) {
  const Rigid3d c0_imu = pose(-M_PI / 2, 0.0, -M_PI / 2, Eigen::Vector3d(0.05, -0.07, 0.04));
  const Rigid3d c1_imu = pose(-M_PI / 2, 0.04, -M_PI / 2, Eigen::Vector3d(-0.05, -0.07, 0.05));
  const std::string text = kalibr_camera("cam0", 190.0) + "  T_cam_imu:\n" +
                           kalibr_matrix(c0_imu, "  ") + kalibr_camera("cam1", 191.0) +
                           "  T_cam_imu:\n" + kalibr_matrix(c1_imu, "  ") + "  T_cn_cnm1:\n" +
                           kalibr_matrix(c1_imu * c0_imu.inverse(), "  ");
  const CameraRig rig = read_camera_rig(write_file(temp_folder("kalibr") / "imu.yaml", text));
  ASSERT_EQ(rig.size(), 2u);
  EXPECT_EQ(rig.body, "imu");
  EXPECT_LT(distance(rig.cameras[0].cam_from_body, c0_imu), 1e-12);
  EXPECT_LT(distance(rig.cameras[1].cam_from_body, c1_imu), 1e-12);
}

TEST(CameraRig, KalibrCamchainAgreesWithBasaltOnTheSameCameras) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  // TUM-VI's published Kalibr intrinsics with the pose basalt's file gives the pair.
  const CameraRig basalt = read_camera_rig(data + "/calib/basalt/tumvi_512_ds_calib.json");
  std::ifstream in(data + "/calib/tumvi_512_kalibr_equidistant.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text += "  T_cn_cnm1:\n" + kalibr_matrix(basalt.cam_from_cam(1, 0), "  ");
  const CameraRig kalibr =
      read_camera_rig(write_file(temp_folder("kalibr") / "tumvi_chain.yaml", text));
  ASSERT_EQ(kalibr.size(), 2u);
  EXPECT_NEAR(kalibr.baseline(0, 1), 0.101000, 1e-6);
  EXPECT_LT(distance(kalibr.cam_from_cam(1, 0), basalt.cam_from_cam(1, 0)), 1e-12);
  // A point 3 m away, 30 degrees off cam0's axis, lands on both models' cam1 as the two
  // models of one camera agree there (data README: 0.17 px at 30 degrees); measured 0.110 px.
  const Eigen::Vector3d point_in_cam0 =
      3.0 * Eigen::Vector3d(std::sin(30 * kDeg), 0, std::cos(30 * kDeg));
  Eigen::Vector2d a, b;
  ASSERT_TRUE(project(kalibr.cameras[1].camera, kalibr.cam_from_cam(1, 0) * point_in_cam0, &a));
  ASSERT_TRUE(project(basalt.cameras[1].camera, basalt.cam_from_cam(1, 0) * point_in_cam0, &b));
  EXPECT_LT((a - b).norm(), 0.33);
}

/// A EuRoC mav0/camN/sensor.yaml with the dataset's published calibration of that camera.
std::string euroc_sensor(const std::string& t_bs, const std::string& intrinsics,
                         const std::string& distortion) {
  return "# General sensor definitions.\nsensor_type: camera\ncomment: VI-Sensor cam\n\n"
         "# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [" +
         t_bs +
         ",\n         0.0, 0.0, 0.0, 1.0]\n\n# Camera specific definitions.\nrate_hz: 20\n"
         "resolution: [752, 480]\ncamera_model: pinhole\nintrinsics: [" +
         intrinsics +
         "] #fu, fv, cu, cv\ndistortion_model: radial-tangential\n"
         "distortion_coefficients: [" +
         distortion + "]\n";
}

TEST(CameraRig, EurocSensorFilesAgreeWithBasaltsEurocCalibration) {
  const auto folder = temp_folder("euroc");
  const CameraRig cam0 = read_camera_rig(write_file(
      folder / "cam0_sensor.yaml",
      euroc_sensor("0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
                   "0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
                   "-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949",
                   "458.654, 457.296, 367.215, 248.375",
                   "-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05")));
  const CameraRig cam1 = read_camera_rig(write_file(
      folder / "cam1_sensor.yaml",
      euroc_sensor("0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556,\n"
                   "0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024,\n"
                   "-0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038",
                   "457.587, 456.134, 379.999, 255.238",
                   "-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05")));
  ASSERT_EQ(cam0.size(), 1u);
  EXPECT_EQ(cam0.body, "imu");
  const auto& pinhole = std::get<PinholeRadtanModel>(cam1.cameras[0].camera);
  EXPECT_DOUBLE_EQ(pinhole.fx, 457.587);
  EXPECT_DOUBLE_EQ(pinhole.distortion.k1, -0.28368365);
  EXPECT_EQ(pinhole.width, 752);
  // Body from sensor, inverted: cam0's centre is T_BS's translation.
  EXPECT_NEAR(cam0.cameras[0].cam_from_body.inverse().translation.y(), -0.064676986768, 1e-12);
  CameraRig pair = cam0;
  pair.cameras.push_back(cam1.cameras[0]);
  // EuRoC's own calibration: 0.110078 m and 0.818 deg between the two (numpy, from T_BS);
  // basalt's of the same rig (shared data): 0.110232 m and 0.849 deg.
  EXPECT_NEAR(pair.baseline(0, 1), 0.110078, 1e-6);
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const CameraRig basalt = read_camera_rig(data + "/calib/basalt/euroc_ds_calib.json");
  EXPECT_NEAR(pair.baseline(0, 1), basalt.baseline(0, 1), 0.5e-3);  // 0.15 mm apart
  EXPECT_LT(
      rotation_angle_between(pair.cam_from_cam(1, 0).rotation, basalt.cam_from_cam(1, 0).rotation),
      0.1 * kDeg);  // 0.03 deg apart
}

TEST(CameraRig, OrbSlam3StereoSettings) {
  const Rigid3d c1_c2 = pose(0.002, 0.04, -0.001, Eigen::Vector3d(0.101, 0.002, 0.001));
  const Eigen::Matrix3d r = c1_c2.rotation_matrix();
  std::ostringstream m;
  m.precision(17);
  for (int i = 0; i < 3; ++i)
    m << r(i, 0) << ", " << r(i, 1) << ", " << r(i, 2) << ", " << c1_c2.translation[i] << ", ";
  const std::string cameras =
      "%YAML:1.0\nCamera.type: \"KannalaBrandt8\"\nCamera.width: 512\nCamera.height: 512\n"
      "Camera1.fx: 190.97\nCamera1.fy: 190.97\nCamera1.cx: 254.93\nCamera1.cy: 256.89\n"
      "Camera1.k1: 0.0034\nCamera1.k2: 0.0007\nCamera1.k3: -0.002\nCamera1.k4: 0.0002\n"
      "Camera2.fx: 190.44\nCamera2.fy: 190.43\nCamera2.cx: 252.59\nCamera2.cy: 254.91\n"
      "Camera2.k1: 0.0034\nCamera2.k2: 0.0017\nCamera2.k3: -0.0026\nCamera2.k4: 0.0003\n";
  const auto folder = temp_folder("orbslam3");
  const CameraRig rig = read_camera_rig(
      write_file(folder / "stereo.yaml", cameras +
                                             "Stereo.T_c1_c2: !!opencv-matrix\n  rows: 4\n  "
                                             "cols: 4\n  dt: f\n  data: [" +
                                             m.str() + "0, 0, 0, 1]\n"));
  ASSERT_EQ(rig.size(), 2u);
  EXPECT_EQ(rig.body, "Camera1");
  EXPECT_LT(distance(rig.cam_from_cam(0, 1), c1_c2), 1e-12);
  EXPECT_DOUBLE_EQ(std::get<KannalaBrandtModel>(rig.cameras[1].camera).cx, 252.59);
  // The older Tlr (3x4, right to left) is the same pose.
  std::string tlr = m.str();
  tlr.resize(tlr.size() - 2);
  const CameraRig old = read_camera_rig(write_file(
      folder / "tlr.yaml",
      cameras + "Tlr: !!opencv-matrix\n  rows: 3\n  cols: 4\n  dt: f\n  data: [" + tlr + "]\n"));
  EXPECT_LT(distance(old.cam_from_cam(0, 1), c1_c2), 1e-12);
  EXPECT_NE(error_of("no_pose.yaml", cameras).find("Stereo.T_c1_c2: missing"), std::string::npos);
}

TEST(CameraRig, OurRigYamlRoundTripsMixedModels) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  // Mixed models: an OCamCalib camera and a double sphere one, at known poses.
  CameraRig rig;
  rig.body = "cam0";
  rig.cameras.push_back({read_camera_model(data + "/calib/lafida_cam0.txt"), Rigid3d(), "front"});
  rig.cameras.push_back({read_camera_model(data + "/calib/basalt/tumvi_512_ds_calib.json", 1),
                         pose(0.0, M_PI / 2, 0.01, Eigen::Vector3d(0.02, -0.01, 0.03)), "right"});
  const auto folder = temp_folder("own");
  const std::vector<std::string> files{"rig_front.txt", "rig_right.yaml"};
  for (size_t i = 0; i < 2; ++i)
    write_file(folder / files[i], camera_file_text(rig.cameras[i].camera));
  const CameraRig back =
      read_camera_rig(write_file(folder / "rig.yaml", camera_rig_text(rig, files)));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.body, "cam0");
  EXPECT_EQ(back.cameras[1].name, "right");
  for (size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(model_name(back.cameras[i].camera), model_name(rig.cameras[i].camera));
    EXPECT_LT(distance(back.cameras[i].cam_from_body, rig.cameras[i].cam_from_body), 1e-14);
    // The same pixel for the same ray, through the camera written and read back.
    const Eigen::Vector3d ray(0.3, -0.2, 1.0);
    Eigen::Vector2d a, b;
    ASSERT_TRUE(project(rig.cameras[i].camera, ray, &a));
    ASSERT_TRUE(project(back.cameras[i].camera, ray, &b));
    EXPECT_LT((a - b).norm(), 1e-6);
  }
}

TEST(CameraRig, OneCameraFileIsARigOfItself) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const CameraRig rig = read_camera_rig(data + "/calib/lafida_cam0.txt");
  ASSERT_EQ(rig.size(), 1u);
  EXPECT_EQ(model_name(rig.cameras[0].camera), "ocam");
  EXPECT_LT(distance(rig.cameras[0].cam_from_body, Rigid3d()), 1e-15);
}

TEST(CameraRig, ErrorsNameTheFileTheLineAndTheKey) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  // The shared TUM-VI camchain has the intrinsics only.
  try {
    read_camera_rig(data + "/calib/tumvi_512_kalibr_equidistant.yaml");
    ADD_FAILURE() << "read a rig without poses";
  } catch (const FileFormatError& e) {
    EXPECT_NE(
        std::string(e.what()).find(":13: cam1.T_cn_cnm1: missing: the pose of cam1 from cam0"),
        std::string::npos)
        << e.what();
  }
  const std::string two = kalibr_camera("cam0", 190.0) + kalibr_camera("cam1", 191.0);
  EXPECT_NE(error_of("scaled.yaml", two + "  T_cn_cnm1:\n    - [2, 0, 0, 0]\n    - [0, 1, 0, 0]\n"
                                          "    - [0, 0, 1, 0]\n    - [0, 0, 0, 1]\n")
                .find("scaled.yaml:14: cam1.T_cn_cnm1: not a rotation: R^T R is 3 away"),
            std::string::npos);
  EXPECT_NE(error_of("mirror.yaml", two + "  T_cn_cnm1:\n    - [-1, 0, 0, 0]\n    - [0, 1, 0, 0]\n"
                                          "    - [0, 0, 1, 0]\n    - [0, 0, 0, 1]\n")
                .find("cam1.T_cn_cnm1: not a rotation: a reflection"),
            std::string::npos);
  EXPECT_NE(error_of("rows.yaml", two + "  T_cn_cnm1:\n    - [1, 0, 0, 0]\n    - [0, 1, 0, 0]\n")
                .find("rows.yaml:14: cam1.T_cn_cnm1: expected a 4x4 matrix"),
            std::string::npos);
  EXPECT_NE(error_of("last_row.yaml", two + "  T_cn_cnm1:\n    - [1, 0, 0, 0]\n    - [0, 1, 0, 0]\n"
                                            "    - [0, 0, 1, 0]\n    - [0, 0, 1, 1]\n")
                .find("cam1.T_cn_cnm1: the last row must be [0, 0, 0, 1]"),
            std::string::npos);
  const std::string missing = error_of(
      "missing_camera.yaml", "rig:\n  cameras:\n    - file: nowhere.txt\n      T_cam_body: []\n");
  EXPECT_NE(missing.find("missing_camera.yaml:3: rig.cameras[0].file: "), std::string::npos);
  EXPECT_NE(missing.find("nowhere.txt: cannot open the camera file"), std::string::npos);
  EXPECT_NE(error_of("no_cameras.yaml", "rig:\n  body: imu\n")
                .find("no_cameras.yaml:2: rig.cameras: expected a list of cameras"),
            std::string::npos);
  // basalt: one pose per camera.
  std::ifstream in(data + "/calib/basalt/t265_kb4_calib.json");
  std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t second = json.find("},", json.find("\"T_imu_cam\""));
  const size_t end = json.find(']', second);
  json.erase(second + 1, end - second - 1);
  EXPECT_NE(error_of("t265.json", json).find("value0.T_imu_cam: expected one pose per camera (2)"),
            std::string::npos)
      << error_of("t265.json", json);
}

}  // namespace
}  // namespace cubemap
