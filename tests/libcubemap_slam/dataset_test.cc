#include "cubemap_slam/io/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "cubemap/builtin_cameras.h"
#include "cubemap/file_format_error.h"

namespace cubemap_slam {
namespace {
namespace fs = std::filesystem;

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("dataset_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "images");
    const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
    Trajectory gt;
    for (int i = 0; i < 3; ++i) {
      const std::string name = "images/" + std::to_string(i) + ".png";
      cv::imwrite((dir_ / name).string(),
                  cv::Mat(camera.height(), camera.width(), CV_8UC1, cv::Scalar(i)));
      frames_.push_back({0.1 * i, name, 0});
      gt.push_back(
          {0.1 * i, cubemap::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0, 0))});
    }
    write_dataset_files(dir_.string(), camera, frames_, &gt);
  }

  std::string error_of_open() const {
    try {
      Dataset::open(dir_.string());
    } catch (const cubemap::FileFormatError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  std::vector<DatasetFrame> frames_;
};

TEST_F(DatasetTest, WrittenFolderReadsBack) {
  const Dataset dataset = Dataset::open(dir_.string());
  ASSERT_EQ(dataset.size(), 3u);
  EXPECT_DOUBLE_EQ(dataset.frames()[2].timestamp, 0.2);
  ASSERT_TRUE(dataset.groundtruth());
  EXPECT_EQ(dataset.groundtruth()->size(), 3u);
  EXPECT_NEAR(dataset.camera().fov_degrees(), 190.0, 1e-6);  // kept in calib_results.txt
  const cv::Mat image = dataset.load_gray(1);
  EXPECT_EQ(image.cols, 754);
  EXPECT_EQ(image.at<uint8_t>(10, 10), 1);
}

TEST_F(DatasetTest, BadFoldersGiveErrorsNamingFileAndLine) {
  const std::string list = (dir_ / "images.txt").string();
  std::ofstream(list) << "# t image\n0.0 images/0.png\n0.0 images/1.png\n";
  EXPECT_EQ(error_of_open(), list + ":3: timestamps must increase");
  std::ofstream(list) << "0.0 images/0.png\n0.1 images/missing.png\n";
  EXPECT_EQ(error_of_open(), list + ":2: image 'images/missing.png' does not exist");
  std::ofstream(list) << "0.0\n";
  EXPECT_EQ(error_of_open(), list + ":1: expected 'timestamp_s relative/path.png'");
  std::ofstream(list) << "# empty\n";
  EXPECT_EQ(error_of_open(), list + ": no images listed");
  fs::remove(list);
  EXPECT_EQ(error_of_open(), list + ": cannot open the image list");
  fs::remove(dir_ / "calib_results.txt");
  EXPECT_EQ(error_of_open(), (dir_ / "calib_results.txt").string() + ": missing calibration file");
  EXPECT_THROW(Dataset::open("/nonexistent"), cubemap::FileFormatError);
}

TEST_F(DatasetTest, UnreadableOrWrongSizedImagesAreReportedWhenLoaded) {
  cv::imwrite((dir_ / "images/1.png").string(), cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)));
  std::ofstream((dir_ / "images/2.png").string()) << "not a png";
  const Dataset dataset = Dataset::open(dir_.string());
  const std::string list = (dir_ / "images.txt").string();
  try {
    dataset.load_gray(1);
    FAIL();
  } catch (const cubemap::FileFormatError& e) {
    EXPECT_EQ(std::string(e.what()),
              list + ":3: image 'images/1.png' is 100x100, the camera is 754x480");
  }
  try {
    dataset.load_gray(2);
    FAIL();
  } catch (const cubemap::FileFormatError& e) {
    EXPECT_EQ(std::string(e.what()), list + ":4: cannot read image 'images/2.png'");
  }
}

}  // namespace
}  // namespace cubemap_slam
