#include "cubemap/lens_field_of_view.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "cubemap/builtin_cameras.h"
#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/camera_model.h"
#include "cubemap/ocam_io.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

// Frames through `camera` of a lens that sees `fov_degrees`: texture inside the cone (with a
// dark object near the edge), sensor noise of a few levels outside.
std::vector<cv::Mat> lens_frames(const CameraModel& camera, double fov_degrees, int count) {
  std::mt19937 random(11);
  std::vector<cv::Mat> frames;
  const double half = fov_degrees * M_PI / 360.0;
  const Eigen::Vector2i size = image_size(camera);
  for (int n = 0; n < count; ++n) {
    cv::Mat image(size.y(), size.x(), CV_8UC1);
    for (int v = 0; v < image.rows; ++v) {
      for (int u = 0; u < image.cols; ++u) {
        Eigen::Vector3d ray;
        if (!unproject(camera, Eigen::Vector2d(u, v), &ray)) ray = -Eigen::Vector3d::UnitZ();
        ray.normalize();
        const double angle = std::acos(std::clamp(ray.z(), -1.0, 1.0));
        const bool dark_object = ray.x() > 0.8 && std::abs(ray.y()) < 0.2;  // a black door
        int value = static_cast<int>(random() % 9);                         // outside: noise
        if (angle <= half && !dark_object) value = 40 + static_cast<int>(random() % 180);
        image.at<uint8_t>(v, u) = static_cast<uint8_t>(value);
      }
    }
    frames.push_back(image);
  }
  return frames;
}

TEST(LensFieldOfView, FindsTheLensCircleOfRenderedFrames) {
  // The built-in Lafida camera without its field of view: the corners reach 288 degrees.
  OcamParams params = lafida_cam0_camera().params();
  params.max_angle = 0.0;
  const OcamModel camera(params);
  ASSERT_TRUE(camera.fov_from_image_extent());
  EXPECT_GT(camera.fov_degrees(), 250.0);
  for (double fov : {185.0, 190.0, 200.0}) {
    const std::optional<double> found =
        detect_lens_field_of_view(camera, lens_frames(camera, fov, 3));
    ASSERT_TRUE(found) << fov;
    EXPECT_NEAR(*found, fov, 0.6) << fov;
    const OcamModel lens = std::get<OcamModel>(with_fov_degrees(camera, *found));
    EXPECT_NEAR(lens.fov_degrees(), *found, 1e-9);
    EXPECT_FALSE(lens.fov_from_image_extent());
  }
}

TEST(LensFieldOfView, NothingWhenTheImageIsDarkOrShowsNoCircle) {
  OcamParams params = lafida_cam0_camera().params();
  params.max_angle = 0.0;
  const OcamModel camera(params);
  const cv::Mat black = cv::Mat::zeros(camera.height(), camera.width(), CV_8UC1);
  EXPECT_FALSE(detect_lens_field_of_view(camera, {black, black}));
  EXPECT_FALSE(detect_lens_field_of_view(camera, {}));
  // Frames of another size are ignored.
  EXPECT_FALSE(detect_lens_field_of_view(camera, {cv::Mat(10, 10, CV_8UC1, cv::Scalar(100))}));
  // Lit everywhere: the image lies inside the lens circle.
  const cv::Mat lit(camera.height(), camera.width(), CV_8UC1, cv::Scalar(120));
  EXPECT_FALSE(detect_lens_field_of_view(camera, {lit}));
}

// Kalibr's and basalt's files carry no field of view either: each model's cone runs to the
// image corners (TUM-VI's 512 x 512 Kannala-Brandt camera reads as 230 degrees, its lens
// circle cut by the image at the corners), and the lens circle is read off the frames.
TEST(LensFieldOfView, EveryModelOfKalibrAndBasaltFiles) {
  CUBEMAP_REQUIRE_SHARED_DATA(dir);
  int checked = 0;
  for (const std::string file :
       {"/calib/tumvi_512_kalibr_equidistant.yaml", "/calib/basalt/tumvi_512_ds_calib.json",
        "/calib/basalt/tumvi_512_eucm_calib.json", "/calib/basalt/t265_kb4_calib.json",
        "/calib/basalt/euroc_ds_calib.json"}) {
    const CameraModel camera = read_camera_model(dir + file);
    EXPECT_TRUE(fov_from_image_extent(camera)) << file;
    const double corners = fov_degrees(camera);
    // A lens a little narrower than the corners reach (TUM-VI's: 195 of 230 degrees).
    const double lens = std::floor(0.85 * corners);
    const std::optional<double> found =
        detect_lens_field_of_view(camera, lens_frames(camera, lens, 2));
    ASSERT_TRUE(found) << file << " (" << corners << " degrees to the corners)";
    EXPECT_NEAR(*found, lens, 0.6) << file;
    EXPECT_FALSE(fov_from_image_extent(with_fov_degrees(camera, *found))) << file;
    ++checked;
  }
  EXPECT_EQ(checked, 5);
  // The whole image lit (a lens wider than the corners reach): no edge.
  const CameraModel tumvi = read_camera_model(dir + "/calib/tumvi_512_kalibr_equidistant.yaml");
  EXPECT_NEAR(fov_degrees(tumvi), 230.0, 8.0);
  EXPECT_FALSE(detect_lens_field_of_view(tumvi, lens_frames(tumvi, 300.0, 1)));
}

TEST(LensFieldOfView, CalibrationFilesWithoutTheLineAndRealPhotographs) {
  CUBEMAP_REQUIRE_SHARED_DATA(dir);
  // OCamCalib's files carry no field of view: it comes from the image corners.
  const OcamModel lafida = read_ocam_model(dir + "/calib/lafida_cam0.txt");
  EXPECT_TRUE(lafida.fov_from_image_extent());
  const std::optional<double> found =
      detect_lens_field_of_view(lafida, lens_frames(lafida, 190.0, 2));
  ASSERT_TRUE(found);
  EXPECT_NEAR(*found, 190.0, 0.6);
  // The Ladybug photographs fill the image (no lens circle; dark scene in a corner): none.
  const OcamModel ladybug = read_ocam_model(dir + "/calib/ladybug_fisheye.txt");
  std::vector<cv::Mat> photos;
  for (int i = 1; i <= 9; ++i)
    photos.push_back(cv::imread(dir + "/real/ladybug/Ladybug" + std::to_string(i) + ".jpg",
                                cv::IMREAD_GRAYSCALE));
  ASSERT_FALSE(photos.front().empty());
  EXPECT_FALSE(detect_lens_field_of_view(ladybug, photos));
  // A given field of view beyond the calibrated range is refused.
  EXPECT_THROW(with_fov_degrees(lafida, 400.0), std::invalid_argument);
}

}  // namespace
}  // namespace cubemap
