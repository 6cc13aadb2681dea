#include "cubemap/cubemap_remapper.h"

#include <gtest/gtest.h>

#include <cmath>

#include "cubemap/builtin_cameras.h"

namespace cubemap {
namespace {

// Intensity as a smooth function of the ray direction.
double intensity_of_ray(const Eigen::Vector3d& ray) {
  const Eigen::Vector3d b = ray.normalized();
  return 128.0 + 60.0 * std::sin(2.0 * b.x() + 0.5) * std::cos(1.5 * b.y()) + 40.0 * b.z();
}

cv::Mat render_function_image(const OcamModel& camera) {
  cv::Mat image(camera.height(), camera.width(), CV_8UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      image.at<uint8_t>(v, u) =
          cv::saturate_cast<uint8_t>(intensity_of_ray(camera.unproject(Eigen::Vector2d(u, v))));
    }
  }
  return image;
}

class CubemapRemapperTest : public ::testing::Test {
 protected:
  OcamModel camera_ = lafida_cam0_camera();
  CubemapRemapper remapper_{camera_, 200, 4};
};

TEST_F(CubemapRemapperTest, RendersTheFacesTheFieldOfViewNeeds) {
  EXPECT_EQ(remapper_.faces().size(), 5u);
  EXPECT_FALSE(remapper_.renders(CubeFace::kBack));
  for (CubeFace face : remapper_.faces()) {
    EXPECT_EQ(remapper_.mask(face).rows, 208);
    EXPECT_GT(cv::countNonZero(remapper_.mask(face)), 4000) << face_name(face);
  }
  // The front face is seen whole; side faces partly (the 190-degree cone, the cropped image).
  EXPECT_EQ(cv::countNonZero(remapper_.mask(CubeFace::kFront)), 208 * 208);
  EXPECT_LT(cv::countNonZero(remapper_.mask(CubeFace::kTop)), 208 * 208 / 2);
}

// Each face pixel samples the fisheye pixel its ray projects to.
TEST_F(CubemapRemapperTest, LookupSamplesTheProjectionOfEachFaceRay) {
  const CubeGeometry& cube = remapper_.geometry();
  for (CubeFace face : remapper_.faces()) {
    const VirtualPinhole view = cube.padded_face_view(face);
    int checked = 0;
    for (int y = 0; y < view.height; y += 3) {
      for (int x = 0; x < view.width; x += 3) {
        const auto sampled = remapper_.sampled_position(face, x, y);
        const auto projected = camera_.project(view.unproject(Eigen::Vector2d(x, y)));
        EXPECT_EQ(sampled.has_value(), projected.has_value() &&
                                           projected->x() < camera_.width() - 1 &&
                                           projected->y() < camera_.height() - 1)
            << face_name(face) << " " << x << "," << y;
        if (sampled && projected) {
          EXPECT_LT((*sampled - *projected).norm(), 0.5 / 256 * std::sqrt(2.0) + 1e-4);
          ++checked;
        }
        EXPECT_EQ(remapper_.mask(face).at<uint8_t>(y, x) != 0, sampled.has_value());
      }
    }
    EXPECT_GT(checked, 100);
  }
}

TEST_F(CubemapRemapperTest, RemapsAKnownFunctionOfTheRayOnEveryFace) {
  const cv::Mat fisheye = render_function_image(camera_);
  CubemapImages images;
  remapper_.remap(fisheye, images);
  const CubeGeometry& cube = remapper_.geometry();
  for (CubeFace face : remapper_.faces()) {
    const VirtualPinhole view = cube.padded_face_view(face);
    const cv::Mat& image = images.faces[index_of(face)];
    const cv::Mat mask = remapper_.mask(face);
    double worst = 0.0;
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        if (!mask.at<uint8_t>(y, x)) {
          EXPECT_EQ(image.at<uint8_t>(y, x), 0);
          continue;
        }
        const double expected = intensity_of_ray(view.unproject(Eigen::Vector2d(x, y)));
        worst = std::max(worst, std::abs(image.at<uint8_t>(y, x) - expected));
      }
    }
    // 8-bit quantisation of the source (0.5) plus interpolation and rounding.
    EXPECT_LT(worst, 1.6) << face_name(face);
  }
}

// With a margin, the first margin column of one face holds the ray of the neighbour's edge.
TEST_F(CubemapRemapperTest, AdjacentFacesAgreeAlongSharedEdges) {
  const cv::Mat fisheye = render_function_image(camera_);
  CubemapImages images;
  remapper_.remap(fisheye, images);
  const int w = 200, m = 4;
  const cv::Mat& front = images.faces[index_of(CubeFace::kFront)];
  const cv::Mat& right = images.faces[index_of(CubeFace::kRight)];
  const cv::Mat& bottom = images.faces[index_of(CubeFace::kBottom)];
  int compared = 0;
  for (int s = 0; s < w; ++s) {
    // Front's column W (its right edge) is right's column 0; both at padded column + m.
    if (remapper_.mask(CubeFace::kFront).at<uint8_t>(s + m, w + m) &&
        remapper_.mask(CubeFace::kRight).at<uint8_t>(s + m, m)) {
      EXPECT_LE(std::abs(front.at<uint8_t>(s + m, w + m) - right.at<uint8_t>(s + m, m)), 1);
      ++compared;
    }
    // Front's row W (its lower edge) is bottom's row 0.
    if (remapper_.mask(CubeFace::kBottom).at<uint8_t>(m, s + m)) {
      EXPECT_LE(std::abs(front.at<uint8_t>(w + m, s + m) - bottom.at<uint8_t>(m, s + m)), 1);
      ++compared;
    }
  }
  EXPECT_GT(compared, 300);
}

TEST_F(CubemapRemapperTest, CrossLayoutPlacesFacesAndKeepsColour) {
  cv::Mat fisheye(camera_.height(), camera_.width(), CV_8UC3, cv::Scalar(10, 100, 200));
  cv::Mat cross;
  remapper_.remap_cross(fisheye, cross);
  ASSERT_EQ(cross.cols, 800);
  ASSERT_EQ(cross.rows, 600);
  EXPECT_EQ(cross.type(), CV_8UC3);
  EXPECT_EQ(cross.at<cv::Vec3b>(300, 300), cv::Vec3b(10, 100, 200));  // front centre
  EXPECT_EQ(cross.at<cv::Vec3b>(300, 700), cv::Vec3b(0, 0, 0));       // back: not rendered
  EXPECT_EQ(cross.at<cv::Vec3b>(50, 50), cv::Vec3b(0, 0, 0));         // outside the cross
  const cv::Mat mask = remapper_.cross_mask();
  EXPECT_EQ(mask.at<uint8_t>(300, 300), 255);
  EXPECT_EQ(mask.at<uint8_t>(300, 700), 0);
  EXPECT_EQ(CubemapRemapper::cross_origin(CubeFace::kTop, 200), cv::Point(200, 0));
  EXPECT_EQ(CubemapRemapper::cross_origin(CubeFace::kBack, 200), cv::Point(600, 200));
}

TEST_F(CubemapRemapperTest, RejectsFramesOfTheWrongSizeOrType) {
  CubemapImages images;
  EXPECT_THROW(remapper_.remap(cv::Mat(100, 100, CV_8UC1), images), std::invalid_argument);
  EXPECT_THROW(remapper_.remap(cv::Mat(480, 754, CV_32FC1), images), std::invalid_argument);
}

TEST(FisheyeValidMask, MarksTheLensCircleInsideTheImage) {
  const OcamModel camera = lafida_cam0_camera();
  const cv::Mat mask = fisheye_valid_mask(camera);
  EXPECT_EQ(mask.at<uint8_t>(240, 392), 255);  // the centre
  EXPECT_EQ(mask.at<uint8_t>(0, 0), 0);        // a corner: past 95 degrees
  EXPECT_EQ(mask.at<uint8_t>(0, 392), 255);    // top middle: the circle is cut by the frame
  // The 190-degree circle is about 2 * 300 px wide on this lens.
  EXPECT_GT(cv::countNonZero(mask.row(243)), 560);
  EXPECT_LT(cv::countNonZero(mask.row(243)), 680);
}

TEST(PinholeRectifier, RectifiesTheCentralHundredDegrees) {
  const OcamModel camera = lafida_cam0_camera();
  const PinholeRectifier rectifier(camera, VirtualPinhole::centered(100.0, 325.0));
  EXPECT_EQ(rectifier.mask().cols, 775);
  const cv::Mat fisheye = render_function_image(camera);
  cv::Mat rectified;
  rectifier.rectify(fisheye, rectified);
  double worst = 0.0;
  for (int y = 0; y < rectified.rows; y += 5) {
    for (int x = 0; x < rectified.cols; x += 5) {
      if (!rectifier.mask().at<uint8_t>(y, x)) continue;
      worst = std::max(
          worst, std::abs(rectified.at<uint8_t>(y, x) -
                          intensity_of_ray(rectifier.view().unproject(Eigen::Vector2d(x, y)))));
    }
  }
  EXPECT_LT(worst, 1.6);
  // Lafida's image is cropped above and below: the corners of the 100-degree view are seen,
  // its central column is whole.
  EXPECT_EQ(cv::countNonZero(rectifier.mask().col(387)), 775);
}

}  // namespace
}  // namespace cubemap

namespace cubemap {
namespace {

// Gray frames go through the vector kernel, colour frames through the scalar one: both must
// give the same value per channel, pixel for pixel.
TEST(PixelWarp, GrayVectorKernelMatchesScalarColourKernel) {
  const OcamModel camera = lafida_cam0_camera();
  const CubemapRemapper remapper(camera, 160, 3);
  cv::Mat gray(camera.height(), camera.width(), CV_8UC1);
  cv::randu(gray, 0, 256);
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{gray, gray, gray}, colour);
  CubemapImages gray_faces, colour_faces;
  remapper.remap(gray, gray_faces);
  remapper.remap(colour, colour_faces);
  std::vector<cv::Mat> channels;
  cv::split(colour_faces.stacked, channels);
  for (const cv::Mat& channel : channels) {
    EXPECT_EQ(cv::countNonZero(channel != gray_faces.stacked), 0);
  }
  // Remapping again into the same buffer (after scribbling on it) gives the same faces, with
  // masked pixels back at zero.
  const cv::Mat first = gray_faces.stacked.clone();
  gray_faces.stacked.setTo(77);
  remapper.remap(gray, gray_faces);
  EXPECT_EQ(cv::countNonZero(gray_faces.stacked != first), 0);
  EXPECT_EQ(cv::countNonZero(gray_faces.stacked & ~remapper.warp().mask()), 0);
}

}  // namespace
}  // namespace cubemap
