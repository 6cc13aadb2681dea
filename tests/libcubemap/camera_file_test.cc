// Calibration files of every kind through read_camera_models: the shared real files (Kalibr,
// basalt, OCamCalib, CubemapSLAM YAML), what their numbers give, and one-line errors that name
// the file, the line and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap/file_format_error.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

/// The error read_camera_models gives for `text` (empty when it reads).
std::string error_of(const std::string& name, const std::string& text) {
  try {
    read_camera_models(write_temp(name, text));
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(CameraFile, KalibrCamchainOfTumVi) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const auto cameras = read_camera_models(data + "/calib/tumvi_512_kalibr_equidistant.yaml");
  ASSERT_EQ(cameras.size(), 2u);
  const auto& cam0 = std::get<KannalaBrandtModel>(cameras[0]);
  EXPECT_DOUBLE_EQ(cam0.fx, 190.97847715128717);
  EXPECT_DOUBLE_EQ(cam0.cy, 256.8974428996504);
  EXPECT_DOUBLE_EQ(cam0.k4, 0.00020293673591811182);
  EXPECT_EQ(cam0.width, 512);
  EXPECT_EQ(cam0.height, 512);
  // The cone reaches the farthest corner (TUM-VI's lens sees 195 degrees; the corners more).
  EXPECT_GT(cam0.max_angle, 97.5 * kDeg);
  EXPECT_LT(cam0.max_angle, 125 * kDeg);
  EXPECT_DOUBLE_EQ(std::get<KannalaBrandtModel>(cameras[1]).fx, 190.44236969414825);
  EXPECT_EQ(model_name(cameras[1]), "kb4");
}

TEST(CameraFile, BasaltCalibrations) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const auto ds = read_camera_models(data + "/calib/basalt/tumvi_512_ds_calib.json");
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_DOUBLE_EQ(std::get<DoubleSphereModel>(ds[0]).xi, -0.17213086034353243);
  EXPECT_DOUBLE_EQ(std::get<DoubleSphereModel>(ds[1]).alpha, 0.5925543396658507);
  // The cone ends at the image corner farthest off the axis (118.8 deg), inside the model's
  // own bound (125.2 deg): rays beyond it land outside the image.
  EXPECT_NEAR(field_of_view_half_angle(ds[0]) / kDeg, 118.8, 0.1);
  Eigen::Vector3d corner_ray;
  ASSERT_TRUE(unproject(ds[0], Eigen::Vector2d(511, 511), &corner_ray));
  EXPECT_LE(std::acos(corner_ray.normalized().z()), field_of_view_half_angle(ds[0]) + 1e-9);
  const auto eucm = read_camera_models(data + "/calib/basalt/tumvi_512_eucm_calib.json");
  ASSERT_EQ(eucm.size(), 2u);
  EXPECT_DOUBLE_EQ(std::get<ExtendedUnifiedModel>(eucm[0]).beta, 1.0418067381860868);
  const CameraModel t265 = read_camera_model(data + "/calib/basalt/t265_kb4_calib.json", 1);
  EXPECT_EQ(model_name(t265), "kb4");
  EXPECT_EQ(image_size(t265), Eigen::Vector2i(848, 800));
  const CameraModel euroc = read_camera_model(data + "/calib/basalt/euroc_ds_calib.json");
  EXPECT_DOUBLE_EQ(std::get<DoubleSphereModel>(euroc).fx, 349.7560023050409);
  EXPECT_EQ(image_size(euroc), Eigen::Vector2i(752, 480));
}

TEST(CameraFile, OcamCalibAndCubemapSlamFilesByContent) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const CameraModel txt = read_camera_model(data + "/calib/lafida_cam0.txt");
  const CameraModel yaml = read_camera_model(data + "/calib/lafida_cam0_cubemapslam.yaml");
  EXPECT_EQ(model_name(txt), "ocam");
  EXPECT_EQ(model_name(yaml), "ocam");
  EXPECT_EQ(image_size(txt), Eigen::Vector2i(754, 480));
  // The same camera (the two files' conventions differ by up to about a pixel at the border).
  const Eigen::Vector3d ray = std::get<OcamModel>(txt).unproject(Eigen::Vector2d(400, 250));
  const auto pixel = std::get<OcamModel>(yaml).project(ray);
  ASSERT_TRUE(pixel);
  EXPECT_LT((*pixel - Eigen::Vector2d(400, 250)).norm(), 1.0);
  // By content, not by name: a Kalibr file called calib_results.txt is read as Kalibr.
  std::ifstream in(data + "/calib/tumvi_512_kalibr_equidistant.yaml");
  const std::string kalibr((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(model_name(read_camera_model(write_temp("calib_results.txt", kalibr))), "kb4");
}

TEST(CameraFile, EveryKalibrModel) {
  const auto cameras = read_camera_models(write_temp("camchain.yaml", R"(cam0:
  camera_model: pinhole
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  resolution: [752, 480]
cam1:
  camera_model: omni
  distortion_model: radtan
  intrinsics: [1.6, 420.0, 421.0, 640.3, 478.9]
  distortion_coeffs: [-0.08, 0.01, 0.0004, -0.0003]
  resolution: [1280, 960]
cam2:
  camera_model: ds
  intrinsics: [-0.172, 0.593, 158.3, 158.3, 255.0, 256.9]
  resolution: [512, 512]
cam3:
  camera_model: eucm
  intrinsics: [0.629, 1.042, 191.1, 191.1, 255.0, 256.9]
  resolution: [512, 512]
cam4:
  camera_model: pinhole
  intrinsics: [300, 300, 320, 240]
  resolution: [640, 480]
)"));
  ASSERT_EQ(cameras.size(), 5u);
  EXPECT_EQ(model_name(cameras[0]), "pinhole-radtan");
  EXPECT_DOUBLE_EQ(std::get<PinholeRadtanModel>(cameras[0]).distortion.p2, 1.76187114e-05);
  EXPECT_DOUBLE_EQ(std::get<UnifiedModel>(cameras[1]).xi, 1.6);
  EXPECT_DOUBLE_EQ(std::get<UnifiedModel>(cameras[1]).distortion.k2, 0.01);
  EXPECT_DOUBLE_EQ(std::get<DoubleSphereModel>(cameras[2]).alpha, 0.593);
  EXPECT_DOUBLE_EQ(std::get<ExtendedUnifiedModel>(cameras[3]).beta, 1.042);
  // A pinhole's cone: its farthest corner, atan(400 / 300).
  EXPECT_NEAR(field_of_view_half_angle(cameras[4]), std::atan(400.0 / 300.0), 1e-9);
}

TEST(CameraFile, ErrorsNameTheFileTheLineAndTheKey) {
  EXPECT_EQ(error_of("short.yaml", "cam0:\n  camera_model: pinhole\n  distortion_model: equidistant\n"
                                   "  intrinsics: [190, 190, 255]\n  resolution: [512, 512]\n"),
            (std::filesystem::temp_directory_path() / "short.yaml").string() +
                ":4: cam0.intrinsics: expected a list of 4 numbers");
  EXPECT_NE(error_of("word.yaml", "cam0:\n  camera_model: ds\n  intrinsics: [0.1, 0.5, f, 1, 2, 3]\n"
                                  "  resolution: [512, 512]\n")
                .find("word.yaml:3: cam0.intrinsics: expected a number, not 'f'"),
            std::string::npos);
  EXPECT_NE(error_of("model.yaml", "cam0:\n  camera_model: fov\n  intrinsics: [1, 2, 3, 4]\n"
                                   "  resolution: [512, 512]\n")
                .find("model.yaml:2: cam0.camera_model: 'fov' with distortion_model 'none' is not "
                      "supported"),
            std::string::npos);
  EXPECT_NE(error_of("size.yaml", "cam0:\n  camera_model: eucm\n  intrinsics: [0.6, 1, 190, 190, 255, 256]\n"
                                  "  resolution: [512, 0]\n")
                .find("size.yaml:4: cam0.resolution: expected two whole sizes"),
            std::string::npos);
  EXPECT_NE(error_of("missing.json", R"({"value0": {"intrinsics": [{"camera_type": "ds",
      "intrinsics": {"fx": 1, "fy": 1, "cx": 1, "cy": 1, "alpha": 0.5}}], "resolution": [[512, 512]]}})")
                .find("missing.json: value0.intrinsics[0].intrinsics.xi: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of("broken.json", "{\n  \"value0\": {\n    \"intrinsics\": [,]\n}")
                .find("broken.json:3: not valid JSON"),
            std::string::npos);
  // Found by the camera_file fuzzer: a number beyond a double's range escaped as nlohmann's
  // own exception.
  EXPECT_NE(error_of("huge.json", "{\"value0\": {\"x\": 1E024293795397}}")
                .find("huge.json: not valid JSON: "),
            std::string::npos);
  EXPECT_NE(error_of("type.json", R"({"value0": {"intrinsics": [{"camera_type": "bal",
      "intrinsics": {"fx": 1, "fy": 1, "cx": 1, "cy": 1}}], "resolution": [[512, 512]]}})")
                .find("value0.intrinsics[0].camera_type: 'bal' is not supported"),
            std::string::npos);
  EXPECT_NE(error_of("no_size.yaml", "cam0:\n  camera_model: pinhole\n  intrinsics: [1, 1, 1, 1]\n")
                .find("no_size.yaml:2: cam0.resolution: missing"),
            std::string::npos);
  // Found by the camera_file fuzzer: a camera without camera_model aborted (yaml-cpp threw
  // reaching for the missing key's line).
  EXPECT_NE(error_of("no_model.yaml", "cam0:\n  camera_mod0l: pinhole\n  resolution: [4, 4]\n"
                                      "cam1:\n  camera_model: pinhole\n")
                .find("no_model.yaml:2: cam0.camera_model: missing"),
            std::string::npos);
  // Found by the camera_file fuzzer: a Kalibr camera key whose number is beyond an int's
  // range escaped as std::out_of_range.
  EXPECT_EQ(error_of("many.yaml",
                     "cam0:\n  camera_model: ds\ncam55555555555555555555:\n"
                     "  camera_model: eucm\n"),
            (std::filesystem::temp_directory_path() / "many.yaml").string() +
                ":3: cam55555555555555555555: camera numbers have at most 4 digits");
  EXPECT_NE(error_of("nothing.txt", "hello\n").find("nothing.txt"), std::string::npos);
  try {
    read_camera_model(write_temp("two.yaml", "cam0:\n  camera_model: pinhole\n  intrinsics: [1, 1, 1, 1]\n"
                                             "  resolution: [4, 4]\n"),
                      3);
    ADD_FAILURE() << "camera 3 of a file with one";
  } catch (const FileFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("has 1 camera, no camera 3"), std::string::npos);
  }
  EXPECT_NE(error_of("../no/such/dir/x.yaml", "").find("cannot open"), std::string::npos);
}

// TUM-VI cam0 as ORB-SLAM3 configures it (its TUM-VI settings), an OpenCV fisheye file and a
// stella_vslam configuration of the same camera: the Kalibr file's camera, to the bit.
TEST(CameraFile, OrbSlam3OpenCvAndStellaFiles) {
  const std::string orbslam3 = write_temp("tumvi_orbslam3.yaml", R"(%YAML:1.0

File.version: "1.0"
Camera.type: "KannalaBrandt8"
Camera1.fx: 190.97847715128717
Camera1.fy: 190.9733070521226
Camera1.cx: 254.93170605935475
Camera1.cy: 256.8974428996504
Camera1.k1: 0.0034823894022493434
Camera1.k2: 0.0007150348452162257
Camera1.k3: -0.0020532361418706202
Camera1.k4: 0.00020293673591811182
Camera.width: 512
Camera.height: 512
Camera.fps: 20
Stereo.T_c1_c2: !!opencv-matrix
  rows: 4
  cols: 4
  dt: f
  data: [1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
)");
  const std::string opencv = write_temp("tumvi_opencv_fisheye.yml", R"(%YAML:1.0
---
image_width: 512
image_height: 512
K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 190.97847715128717, 0., 254.93170605935475, 0., 190.9733070521226,
       256.8974428996504, 0., 0., 1. ]
D: !!opencv-matrix
   rows: 4
   cols: 1
   dt: d
   data: [ 0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202,
       0.00020293673591811182 ]
)");
  const std::string stella = write_temp("tumvi_stella.yaml", R"(Camera:
  name: "TUM-VI cam0"
  setup: "monocular"
  model: "fisheye"
  fx: 190.97847715128717
  fy: 190.9733070521226
  cx: 254.93170605935475
  cy: 256.8974428996504
  k1: 0.0034823894022493434
  k2: 0.0007150348452162257
  k3: -0.0020532361418706202
  k4: 0.00020293673591811182
  fps: 20.0
  cols: 512
  rows: 512
  color_order: "Gray"
Feature:
  name: "default ORB feature extraction setting"
)");
  for (const std::string& file : {orbslam3, opencv, stella}) {
    const auto kb = std::get<KannalaBrandtModel>(read_camera_model(file));
    EXPECT_EQ(kb.fx, 190.97847715128717) << file;
    EXPECT_EQ(kb.fy, 190.9733070521226) << file;
    EXPECT_EQ(kb.cx, 254.93170605935475) << file;
    EXPECT_EQ(kb.cy, 256.8974428996504) << file;
    EXPECT_EQ(kb.k1, 0.0034823894022493434) << file;
    EXPECT_EQ(kb.k4, 0.00020293673591811182) << file;
    EXPECT_EQ(kb.width, 512) << file;
    EXPECT_GT(kb.max_angle, 97.5 * kDeg) << file;
  }
  // Pinholes: ORB-SLAM's older Camera.fx keys with k3, stella's perspective model.
  const auto euroc = std::get<PinholeRadtanModel>(read_camera_model(write_temp("euroc.yaml", R"(%YAML:1.0
Camera.type: "PinHole"
Camera.fx: 458.654
Camera.fy: 457.296
Camera.cx: 367.215
Camera.cy: 248.375
Camera.k1: -0.28340811
Camera.k2: 0.07395907
Camera.p1: 0.00019359
Camera.p2: 1.76187114e-05
Camera.k3: 0.01
Camera.width: 752
Camera.height: 480
)")));
  EXPECT_EQ(euroc.distortion.k3, 0.01);
  EXPECT_EQ(euroc.distortion.p2, 1.76187114e-05);
  const auto perspective = std::get<PinholeRadtanModel>(read_camera_model(write_temp(
      "stella_perspective.yaml",
      "Camera:\n  model: perspective\n  fx: 300\n  fy: 300\n  cx: 320\n  cy: 240\n"
      "  k1: 0.1\n  k2: 0.0\n  p1: 0.0\n  p2: 0.0\n  k3: 0.0\n  cols: 640\n  rows: 480\n")));
  EXPECT_EQ(perspective.distortion.k1, 0.1);
}

TEST(CameraFile, ErrorsOfOrbSlam3OpenCvAndStellaFiles) {
  EXPECT_NE(error_of("rectified.yaml", "%YAML:1.0\nCamera.type: \"Rectified\"\nCamera1.fx: 1\n"
                                       "Camera1.fy: 1\nCamera1.cx: 1\nCamera1.cy: 1\n"
                                       "Camera.width: 4\nCamera.height: 4\n")
                .find("rectified.yaml:2: Camera.type: 'Rectified' is not supported"),
            std::string::npos);
  EXPECT_NE(error_of("no_fy.yaml", "%YAML:1.0\nCamera.type: \"KannalaBrandt8\"\nCamera1.fx: 1\n"
                                   "Camera.width: 4\nCamera.height: 4\n")
                .find("no_fy.yaml:2: Camera1.fy: missing"),
            std::string::npos);
  EXPECT_NE(error_of("k8.yml", "%YAML:1.0\nimage_width: 4\nimage_height: 4\nK: !!opencv-matrix\n"
                               "  rows: 3\n  cols: 3\n  dt: d\n  data: [1, 0, 2, 0, 1, 2, 0, 0]\n"
                               "D: !!opencv-matrix\n  rows: 4\n  cols: 1\n  dt: d\n"
                               "  data: [0, 0, 0, 0]\n")
                .find("k8.yml:8: K.data: expected a list of 9 numbers"),
            std::string::npos);
  EXPECT_NE(error_of("stella_rows.yaml", "Camera:\n  model: fisheye\n  fx: 1\n  cols: 640\n")
                .find("stella_rows.yaml:2: Camera.rows: missing"),
            std::string::npos);
  EXPECT_NE(error_of("stella_model.yaml", "Camera:\n  model: equirectangular\n  fx: 1\n  fy: 1\n"
                                          "  cx: 1\n  cy: 1\n  cols: 640\n  rows: 320\n")
                .find("stella_model.yaml:2: Camera.model: 'equirectangular' is not supported"),
            std::string::npos);
  EXPECT_NE(error_of("unknown.yaml", "%YAML:1.0\nSomething.else: 1\n")
                .find("unknown.yaml: no camera of a known kind"),
            std::string::npos);
}

// What camera_file_text writes reads back to the same camera (and calib_results.txt to the
// same projections: it is written with 15 significant digits).
TEST(CameraFile, WrittenFilesReadBackToTheSameCamera) {
  KannalaBrandtModel kb;
  kb.fx = 190.97847715128717, kb.fy = 190.9733070521226, kb.cx = 254.93170605935475;
  kb.cy = 256.8974428996504, kb.k1 = 0.0034823894022493434, kb.k2 = 0.0007150348452162257;
  kb.k3 = -0.0020532361418706202, kb.k4 = 0.00020293673591811182;
  kb.width = kb.height = 512, kb.max_angle = 97.5 * kDeg;
  DoubleSphereModel ds;
  ds.fx = 158.286, ds.fy = 158.274, ds.cx = 254.96, ds.cy = 256.89, ds.xi = -0.172, ds.alpha = 0.593;
  ds.width = ds.height = 512;
  ExtendedUnifiedModel eucm;
  eucm.fx = 191.1, eucm.fy = 191.2, eucm.cx = 255, eucm.cy = 256, eucm.alpha = 0.63, eucm.beta = 1.04;
  eucm.width = eucm.height = 512;
  const std::vector<CameraModel> cameras = {kb, ds, eucm};
  for (const CameraModel& camera : cameras) {
    const std::string file = write_temp("written_" + std::string(model_name(camera)) + ".yaml",
                                        camera_file_text(camera));
    const CameraModel back = read_camera_model(file);
    ASSERT_EQ(model_name(back), model_name(camera));
    EXPECT_NEAR(field_of_view_half_angle(back), field_of_view_half_angle(camera), 1e-9);
    for (double theta : {0.0, 30.0, 60.0, 95.0}) {
      const Eigen::Vector3d ray(std::sin(theta * kDeg) * 0.6, std::sin(theta * kDeg) * 0.8,
                                std::cos(theta * kDeg));
      const auto pixel = [&](const CameraModel& c) {
        return std::visit([&](const auto& m) -> Eigen::Vector2d { return m.project_unchecked(ray); }, c);
      };
      EXPECT_LT((pixel(back) - pixel(camera)).norm(), 1e-9) << model_name(camera) << " " << theta;
    }
  }
  EXPECT_EQ(std::get<KannalaBrandtModel>(read_camera_model(write_temp("kb_again.yaml",
                                                                      camera_file_text(kb)))).k4,
            kb.k4);
}

}  // namespace
}  // namespace cubemap
