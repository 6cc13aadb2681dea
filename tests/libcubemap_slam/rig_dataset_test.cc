// Rig datasets in the EuRoC / TUM-VI layout: written and read back, frames paired by
// timestamp with warnings for the unpaired, each camera's ground truth from the body's, the
// calibration found where TUM-VI keeps it, and errors naming the file and line.
#include "cubemap_slam/io/rig_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "cubemap/builtin_cameras.h"
#include "cubemap/file_format_error.h"

namespace cubemap_slam {
namespace {
namespace fs = std::filesystem;

constexpr int64_t kPeriodNs = 50000000;  // 20 frames/s

cubemap::Rigid3d pose(double yaw, const Eigen::Vector3d& t) {
  return cubemap::Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY())), t);
}

/// Two Lafida cameras on an IMU body: cam0 forward, cam1 turned to the right and 10 cm over.
cubemap::CameraRig imu_rig() {
  cubemap::CameraRig rig;
  rig.body = "imu";
  const cubemap::CameraModel camera = cubemap::lafida_cam0_camera();
  rig.cameras.push_back({camera, pose(0.1, Eigen::Vector3d(0.02, -0.03, 0.01)), "cam0"});
  rig.cameras.push_back({camera, pose(1.5, Eigen::Vector3d(-0.08, -0.03, 0.02)), "cam1"});
  return rig;
}

class RigDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("rig_dataset_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Four frames of both cameras (images of gray level i), the body moving along x.
  void write_dataset(const cubemap::CameraRig& rig) {
    std::vector<RigFrame> frames;
    Trajectory body;
    for (int i = 0; i < 4; ++i) {
      RigFrame f;
      f.timestamp_ns = 1000000000000 + i * kPeriodNs;
      for (size_t c = 0; c < rig.size(); ++c) {
        const std::string name =
            "mav0/cam" + std::to_string(c) + "/data/" + rig_image_name(f.timestamp_ns);
        f.images.push_back(name);
      }
      frames.push_back(f);
      body.push_back({f.timestamp_ns * 1e-9, pose(0.2 * i, Eigen::Vector3d(0.5 * i, 0, 0))});
    }
    write_rig_dataset_files(dir_.string(), rig, frames, &body);
    const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
    for (const RigFrame& f : frames)
      for (const auto& image : f.images)
        cv::imwrite((dir_ / *image).string(),
                    cv::Mat(camera.height(), camera.width(), CV_8UC1, cv::Scalar(7)));
  }

  void write(const std::string& relative, const std::string& text) {
    fs::create_directories((dir_ / relative).parent_path());
    std::ofstream(dir_ / relative) << text;
  }

  std::string error_of_open() const {
    try {
      RigDataset::open(dir_.string());
    } catch (const cubemap::FileFormatError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(RigDatasetTest, WrittenAndReadBackWithEachCamerasGroundTruth) {
  const cubemap::CameraRig rig = imu_rig();
  write_dataset(rig);
  ASSERT_TRUE(RigDataset::has_layout(dir_.string()));
  const RigDataset d = RigDataset::open(dir_.string());
  EXPECT_EQ(d.calibration_file(), (dir_ / "rig.yaml").string());
  ASSERT_EQ(d.rig().size(), 2u);
  EXPECT_EQ(d.rig().body, "imu");
  ASSERT_EQ(d.frames().size(), 4u);
  EXPECT_TRUE(d.warnings().empty());
  EXPECT_EQ(d.frames()[3].timestamp_ns, 1000000000000 + 3 * kPeriodNs);
  EXPECT_EQ(*d.frames()[2].images[1], "mav0/cam1/data/" + rig_image_name(1000100000000));
  EXPECT_EQ(d.load_gray(1, 1).image.at<uint8_t>(5, 5), 7);
  ASSERT_TRUE(d.body_groundtruth());
  ASSERT_EQ(d.body_groundtruth()->size(), 4u);
  const auto cam1 = d.camera_groundtruth(1);
  ASSERT_TRUE(cam1);
  // T_w_cam1 = T_w_body * T_body_cam1, and the camera's centre where the rig puts it.
  const cubemap::Rigid3d expected =
      pose(0.4, Eigen::Vector3d(1.0, 0, 0)) * rig.cameras[1].cam_from_body.inverse();
  EXPECT_LT(((*cam1)[2].world_from_cam.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT(cubemap::rotation_angle_between((*cam1)[2].world_from_cam.rotation, expected.rotation),
            1e-12);
  EXPECT_NEAR((*cam1)[2].timestamp, 1000.1, 1e-6);
}

TEST_F(RigDatasetTest, FramesPairedByTimestampAndTheRestCounted) {
  write_dataset(imu_rig());
  // cam1 1 ms late (within a quarter of the 50 ms period), its third image missing, and one
  // image 20 ms off any frame of cam0.
  write("mav0/cam1/data.csv",
        "#timestamp [ns],filename\n"
        "1000001000000,a.png\n1000051000000,b.png\n1000150000000,d.png\n1000170000000,e.png\n");
  const RigDataset d = RigDataset::open(dir_.string());
  ASSERT_EQ(d.frames().size(), 4u);
  EXPECT_EQ(*d.frames()[0].images[1], "mav0/cam1/data/a.png");
  EXPECT_EQ(*d.frames()[1].images[1], "mav0/cam1/data/b.png");
  EXPECT_FALSE(d.frames()[2].images[1]);
  EXPECT_EQ(*d.frames()[3].images[1], "mav0/cam1/data/d.png");
  ASSERT_EQ(d.warnings().size(), 2u);
  EXPECT_EQ(d.warnings()[0], "cam1: 1 frame(s) of cam0 without its image");
  EXPECT_NE(d.warnings()[1].find("cam1: 1 image(s) with no frame of cam0 within 12.5"),
            std::string::npos)
      << d.warnings()[1];
  EXPECT_NE(std::string([&] {
              try {
                d.load_gray(2, 1);
              } catch (const cubemap::FileFormatError& e) {
                return std::string(e.what());
              }
              return std::string();
            }())
                .find("mav0/cam1/data.csv: no image at 1000100000000 ns"),
            std::string::npos);
}

TEST_F(RigDatasetTest, TumViCamchainInDsoAndEurocGroundTruth) {
  write_dataset(imu_rig());
  fs::remove(dir_ / "rig.yaml");
  // TUM-VI keeps a Kalibr camchain-imucam in dso/; EuRoC's ground truth has 17 columns.
  const auto matrix = [](const cubemap::Rigid3d& t) {
    const Eigen::Matrix3d r = t.rotation_matrix();
    std::ostringstream out;
    out.precision(17);
    for (int i = 0; i < 3; ++i)
      out << "    - [" << r(i, 0) << ", " << r(i, 1) << ", " << r(i, 2) << ", " << t.translation[i]
          << "]\n";
    return out.str() + "    - [0, 0, 0, 1]\n";
  };
  const cubemap::CameraRig rig = imu_rig();
  std::string camchain;
  for (size_t c = 0; c < 2; ++c)
    camchain += "cam" + std::to_string(c) +
                ":\n  camera_model: pinhole\n  distortion_model: equidistant\n"
                "  intrinsics: [190.9, 190.9, 376.5, 239.5]\n"
                "  distortion_coeffs: [0.0035, 0.0007, -0.002, 0.0002]\n"
                "  resolution: [754, 480]\n  T_cam_imu:\n" +
                matrix(rig.cameras[c].cam_from_body);
  write("dso/camchain.yaml", camchain);
  fs::remove_all(dir_ / "mav0" / "mocap0");
  write("mav0/state_groundtruth_estimate0/data.csv",
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
        "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x, "
        "b_w_RS_S_y, b_w_RS_S_z, b_a_RS_S_x, b_a_RS_S_y, b_a_RS_S_z\n"
        "1000000000000,1.0,2.0,3.0,1,0,0,0,0,0,0,0,0,0,0,0,0\n"
        "1000050000000,1.5,2.0,3.0,1,0,0,0,0,0,0,0,0,0,0,0,0\n");
  const RigDataset d = RigDataset::open(dir_.string());
  EXPECT_EQ(d.calibration_file(), (dir_ / "dso" / "camchain.yaml").string());
  EXPECT_EQ(d.rig().body, "imu");
  EXPECT_EQ(cubemap::model_name(d.rig().cameras[1].camera), "kb4");
  ASSERT_TRUE(d.body_groundtruth());
  ASSERT_EQ(d.body_groundtruth()->size(), 2u);
  EXPECT_DOUBLE_EQ((*d.body_groundtruth())[1].world_from_cam.translation.x(), 1.5);
  // cam0's centre: the body's position plus where the rig puts the camera.
  const Eigen::Vector3d centre = rig.cameras[0].cam_from_body.inverse().translation;
  EXPECT_LT(((*d.camera_groundtruth(0))[0].world_from_cam.translation -
             (Eigen::Vector3d(1.0, 2.0, 3.0) + centre))
                .norm(),
            1e-12);
}

TEST_F(RigDatasetTest, EurocSensorFilesWhenNoRigFile) {
  const cubemap::CameraRig rig = imu_rig();
  write_dataset(rig);
  fs::remove(dir_ / "rig.yaml");
  for (size_t c = 0; c < 2; ++c) {
    // T_BS: the body (IMU) from the sensor, as EuRoC's sensor.yaml holds it.
    const cubemap::Rigid3d body_from_cam = rig.cameras[c].cam_from_body.inverse();
    const Eigen::Matrix3d r = body_from_cam.rotation_matrix();
    std::ostringstream data;
    data.precision(17);
    for (int i = 0; i < 3; ++i)
      data << r(i, 0) << ", " << r(i, 1) << ", " << r(i, 2) << ", " << body_from_cam.translation[i]
           << ", ";
    write("mav0/cam" + std::to_string(c) + "/sensor.yaml",
          "sensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [" + data.str() +
              "0, 0, 0, 1]\nrate_hz: 20\nresolution: [754, 480]\ncamera_model: pinhole\n"
              "intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
              "distortion_model: radial-tangential\n"
              "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n");
  }
  const RigDataset d = RigDataset::open(dir_.string());
  EXPECT_EQ(d.calibration_file(), (dir_ / "mav0" / "cam*" / "sensor.yaml").string());
  EXPECT_EQ(d.rig().body, "imu");
  ASSERT_EQ(d.rig().size(), 2u);
  EXPECT_EQ(d.rig().cameras[1].name, "cam1");
  EXPECT_EQ(cubemap::model_name(d.rig().cameras[1].camera), "pinhole-radtan");
  EXPECT_NEAR(d.rig().baseline(0, 1), rig.baseline(0, 1), 1e-12);
}

TEST_F(RigDatasetTest, ErrorsNameTheFileAndLine) {
  write_dataset(imu_rig());
  write("mav0/cam1/data.csv", "#timestamp [ns],filename\n1000000000000,a.png\nsoon,b.png\n");
  EXPECT_NE(error_of_open().find("mav0/cam1/data.csv:3: expected 'timestamp [ns],filename'"),
            std::string::npos)
      << error_of_open();
  write("mav0/cam1/data.csv",
        "#timestamp [ns],filename\n1000050000000,a.png\n1000000000000,b.png\n");
  EXPECT_NE(error_of_open().find("mav0/cam1/data.csv:3: timestamps must increase"),
            std::string::npos);
  fs::create_directories(dir_ / "mav0" / "cam2");
  EXPECT_NE(error_of_open().find("rig.yaml: 2 camera(s), the folder 3 (mav0/cam0 ... mav0/cam2)"),
            std::string::npos)
      << error_of_open();
  fs::remove_all(dir_);
  write_dataset(imu_rig());
  write("mav0/mocap0/data.csv", "#t\n1000000000000,1,2,3,0,0,0,0\n");
  EXPECT_NE(error_of_open().find("mav0/mocap0/data.csv:2: the quaternion is not a rotation"),
            std::string::npos);
  fs::remove(dir_ / "rig.yaml");
  EXPECT_NE(error_of_open().find(
                "no camchain.yaml, dso/camchain.yaml, rig.yaml or mav0/camN/sensor.yaml"),
            std::string::npos);
}

}  // namespace
}  // namespace cubemap_slam
