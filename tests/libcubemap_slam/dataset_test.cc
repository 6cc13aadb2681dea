#include "cubemap_slam/io/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "cubemap/builtin_cameras.h"
#include "cubemap/file_format_error.h"
#include "cubemap_slam/io/image_header.h"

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
  void TearDown() override { fs::remove_all(dir_); }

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
  EXPECT_NEAR(cubemap::fov_degrees(dataset.camera()), 190.0, 1e-6);  // kept in calib_results.txt
  EXPECT_TRUE(std::holds_alternative<cubemap::OcamModel>(dataset.camera()));
  const GrayImage image = dataset.load_gray(1);
  EXPECT_EQ(image.image.cols, 754);
  EXPECT_EQ(image.image.at<uint8_t>(10, 10), 1);
  EXPECT_EQ(image.format, "8-bit gray");
}

// A camera of another model is written as a Kalibr camera.yaml, replacing calib_results.txt,
// and read back to the same numbers.
TEST_F(DatasetTest, AnotherCameraModelIsWrittenAsCameraYamlAndReadBack) {
  cubemap::KannalaBrandtModel kb;
  kb.fx = 190.0, kb.fy = 191.0, kb.cx = 376.5, kb.cy = 240.25;
  kb.k1 = 0.01, kb.k2 = -0.002, kb.k3 = 0.0004, kb.k4 = -0.00002;
  kb.width = 754, kb.height = 480;
  kb.max_angle = 95.0 * M_PI / 180.0;
  write_dataset_files(dir_.string(), kb, frames_, nullptr);
  EXPECT_FALSE(fs::exists(dir_ / "calib_results.txt"));
  EXPECT_EQ(dataset_camera_file(dir_.string()), (dir_ / "camera.yaml").string());
  const Dataset dataset = Dataset::open(dir_.string());
  const auto* read = std::get_if<cubemap::KannalaBrandtModel>(&dataset.camera());
  ASSERT_NE(read, nullptr);
  EXPECT_DOUBLE_EQ(read->fx, 190.0);
  EXPECT_DOUBLE_EQ(read->cy, 240.25);
  EXPECT_DOUBLE_EQ(read->k4, -0.00002);
  EXPECT_NEAR(cubemap::fov_degrees(dataset.camera()), 190.0, 1e-9);
  EXPECT_EQ(dataset.load_gray(2).image.at<uint8_t>(5, 5), 2);
}

// A colour or 16-bit frame is read as 8-bit gray and says what it was.
TEST_F(DatasetTest, ColourAndSixteenBitFramesAreReadAsGray) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  cv::imwrite((dir_ / "images/1.png").string(),
              cv::Mat(camera.height(), camera.width(), CV_8UC3, cv::Scalar(30, 60, 90)));
  cv::imwrite((dir_ / "images/2.png").string(),
              cv::Mat(camera.height(), camera.width(), CV_16UC1, cv::Scalar(257 * 200)));
  const Dataset dataset = Dataset::open(dir_.string());
  const GrayImage colour = dataset.load_gray(1);
  EXPECT_EQ(colour.format, "8-bit colour");
  ASSERT_EQ(colour.image.type(), CV_8UC1);
  // Luminance of BGR (30, 60, 90): 0.114 B + 0.587 G + 0.299 R.
  EXPECT_NEAR(colour.image.at<uint8_t>(5, 5), 0.114 * 30 + 0.587 * 60 + 0.299 * 90, 1.0);
  const GrayImage deep = dataset.load_gray(2);
  EXPECT_EQ(deep.format, "16-bit gray");
  ASSERT_EQ(deep.image.type(), CV_8UC1);
  EXPECT_EQ(deep.image.at<uint8_t>(5, 5), 200);
}

TEST_F(DatasetTest, BadFoldersGiveErrorsNamingFileAndLine) {
  const std::string list = (dir_ / "images.txt").string();
  std::ofstream(list) << "0.0 images/gone.png\n0.1 images/missing.png\n";
  EXPECT_EQ(error_of_open(),
            list + ": none of the 2 images listed exists (the first: 'images/gone.png')");
  std::ofstream(list) << "0.0 images/0.png\nnan images/1.png\n";
  EXPECT_EQ(error_of_open(), list + ":2: 'nan' is not a timestamp");
  std::ofstream(list) << "0.0\n";
  EXPECT_EQ(error_of_open(), list + ":1: expected 'timestamp_s relative/path.png'");
  std::ofstream(list) << "# empty\n";
  EXPECT_EQ(error_of_open(), list + ": no images listed");
  fs::remove(list);
  EXPECT_EQ(error_of_open(), list + ": cannot open the image list");
  fs::remove(dir_ / "calib_results.txt");
  EXPECT_EQ(error_of_open(), (dir_ / "calib_results.txt").string() +
                                 ": missing calibration file (nor camera.yaml nor camera.json)");
  EXPECT_THROW(Dataset::open("/nonexistent"), cubemap::FileFormatError);
}

// Found by the gray_image fuzzer: bytes ending in "DICM" sent OpenCV to its DICOM decoder,
// whose assertion aborted the process. Formats other than a frame's are refused first.
TEST(GrayImage, BytesOfAnotherFormatAreRefusedNotDecoded) {
  const uchar tail[] = {0xD8, 0x00, 0xFF, 0x76, 0xFF, 0xFF, 0xD9, 'D', 'I', 'C', 'M'};
  std::vector<uchar> dicom_like(121 + std::size(tail), 0xFF);
  std::copy(std::begin(tail), std::end(tail), dicom_like.begin() + 121);
  try {
    decode_gray_image(dicom_like, "frame.png");
    FAIL();
  } catch (const ImageFileError& e) {
    EXPECT_EQ(e.reason(), "not a PNG, JPEG, TIFF, BMP, PNM or WebP image");
  }
  const std::vector<uchar> jpeg2000 = {0x00, 0x00, 0x00, 0x0C, 'j', 'P', ' ', ' ', 0x0D, 0x0A};
  EXPECT_THROW(decode_gray_image(jpeg2000, "frame.jp2"), ImageFileError);
  // Bytes OpenCV's GDAL decoder would claim ("DTED" at 140) once the decoder of the format
  // their first bytes name declines them: GDAL read them from a temporary file and printed
  // its errors. And first bytes that only begin a signature as OpenCV checks it.
  std::vector<uchar> webp_then_dted = {'R', 'I', 'F', 'F', 200, 0, 0, 0, 'W', 'E', 'B', 'P'};
  webp_then_dted.resize(208, 0);
  std::copy_n("DTED", 4, webp_then_dted.begin() + 140);
  for (const std::vector<uchar>& bytes :
       {webp_then_dted, std::vector<uchar>{0x89, 'P', 'N', 'G', 0, 0, 0, 0, 'I', 'E', 'N', 'D'},
        std::vector<uchar>{'P', '5', '5', ' ', '5', ' ', '9'}}) {
    try {
      decode_gray_image(bytes, "frame.png");
      ADD_FAILURE() << bytes.size() << " bytes decoded";
    } catch (const ImageFileError& e) {
      EXPECT_EQ(e.reason(), "not a PNG, JPEG, TIFF, BMP, PNM or WebP image");
    }
  }
  // A PGM is a frame format.
  const std::string pgm = "P5\n2 2\n255\n\x01\x02\x03\x04";
  const GrayImage small = decode_gray_image(std::vector<uchar>(pgm.begin(), pgm.end()), "f.pgm");
  EXPECT_EQ(small.image.at<uint8_t>(1, 1), 4);
}

// The size each frame format declares is read from its header without decoding.
TEST(GrayImage, DeclaredSizeIsReadFromEachFormatsHeader) {
  const cv::Mat frame(23, 37, CV_8UC1, cv::Scalar(90));
  for (const char* extension : {".png", ".jpg", ".bmp", ".pgm", ".tiff", ".webp"}) {
    std::vector<uchar> bytes;
    ASSERT_TRUE(cv::imencode(extension, frame, bytes)) << extension;
    const auto size = declared_image_size(bytes);
    ASSERT_TRUE(size.has_value()) << extension;
    EXPECT_EQ(size->width, 37u) << extension;
    EXPECT_EQ(size->height, 23u) << extension;
  }
  // Lossless WebP stores the size in other bits than lossy WebP.
  std::vector<uchar> lossless;
  ASSERT_TRUE(cv::imencode(".webp", frame, lossless, {cv::IMWRITE_WEBP_QUALITY, 101}));
  ASSERT_GE(lossless.size(), 16u);
  EXPECT_EQ(std::string(lossless.begin() + 12, lossless.begin() + 16), "VP8L");
  ASSERT_TRUE(declared_image_size(lossless).has_value());
  EXPECT_EQ(declared_image_size(lossless)->width, 37u);
  EXPECT_EQ(declared_image_size({'P', '5', ' ', '#', 'c', '\n', '4', ' ', '6'})->height, 6u);
  EXPECT_FALSE(declared_image_size({0xFF, 0xD8, 0xFF, 0xD9}).has_value());
  EXPECT_FALSE(declared_image_size({'G', 'I', 'F', '8'}).has_value());
}

// Formats are told by their signatures as OpenCV's decoders check them, once for the check and
// the header read alike: a part of a signature is not enough.
TEST(GrayImage, FormatIsToldByTheWholeSignature) {
  const cv::Mat frame(5, 7, CV_8UC1, cv::Scalar(90));
  const std::pair<const char*, ImageFormat> encodings[] = {
      {".png", ImageFormat::kPng}, {".jpg", ImageFormat::kJpeg}, {".tiff", ImageFormat::kTiff},
      {".bmp", ImageFormat::kBmp}, {".pgm", ImageFormat::kPnm},  {".webp", ImageFormat::kWebp}};
  for (const auto& [extension, format] : encodings) {
    std::vector<uchar> bytes;
    ASSERT_TRUE(cv::imencode(extension, frame, bytes)) << extension;
    EXPECT_EQ(image_format(bytes), format) << extension;
  }
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", frame, png));
  png[5] = 'x';  // "\x89PNG\r" and a wrong byte: not a PNG, and no size read from it
  EXPECT_FALSE(image_format(png).has_value());
  EXPECT_FALSE(declared_image_size(png).has_value());
  EXPECT_FALSE(image_format({'P', '5', 'x', '4', ' ', '6'}).has_value());
  EXPECT_FALSE(declared_image_size({'P', '5', 'x', '4', ' ', '6'}).has_value());
  EXPECT_FALSE(image_format({0xFF, 0xD8, 0x00}).has_value());
  EXPECT_FALSE(image_format({}).has_value());
}

// Found by the gray_image fuzzer: a 50-byte JPEG whose header declares 55551 x 18770 pixels
// made the decoder allocate 3 GB. Such frames are refused from their header.
TEST(GrayImage, FramesDeclaringMorePixelsThanAnyCameraAreRefusedBeforeDecoding) {
  const std::vector<uchar> jpeg = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x0B, 0x08, 0x09, 0xF4, 0x0A,
                                   0x0A, 0x0A, 0x0A, 0x0A, 0x0A, 0x0A, 0xFF, 0xC0, 0x00, 0x11,
                                   0x08, 0xD8, 0xFF, 0x49, 0x52, 0x03, 0x01, 0x22, 0x00, 0x02,
                                   0x11, 0x01, 0x03, 0x11, 0x00, 0x00, 0xFF, 0xDA, 0x00, 0x0C,
                                   0x03, 0x01, 0x00, 0x02, 0x11, 0x03, 0x11, 0x00, 0xFF, 0xD9};
  try {
    decode_gray_image(jpeg, "frame.jpg");
    FAIL();
  } catch (const ImageFileError& e) {
    EXPECT_EQ(e.reason(), "the header declares 18770 x 55551 pixels, more than any camera's frame");
  }
  // Found next: a PPM whose numbers end in bytes other than whitespace ("5655[65555\v"),
  // which OpenCV's reader skips; read the same way here.
  const std::string ppm =
      "P6\n\n5655[65555\x0b"
      "556\n";
  EXPECT_EQ(declared_image_size(std::vector<uchar>(ppm.begin(), ppm.end()))->height, 65555u);
  EXPECT_THROW(decode_gray_image(std::vector<uchar>(ppm.begin(), ppm.end()), "f.ppm"),
               ImageFileError);
  // A header that gives no size is refused too: a decoder might read one.
  try {
    decode_gray_image({'P', '5', ' ', 'x'}, "f.pgm");
    FAIL();
  } catch (const ImageFileError& e) {
    EXPECT_EQ(e.reason(), "the header gives no image size");
  }
  // A PNG declaring 40000 x 4: a side over the limit.
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), png));
  png[18] = 0x9C, png[19] = 0x40;  // width 40000
  EXPECT_THROW(decode_gray_image(png, "frame.png"), ImageFileError);
  png[18] = 0x00, png[19] = 0x00;  // width 0
  try {
    decode_gray_image(png, "frame.png");
    FAIL();
  } catch (const ImageFileError& e) {
    EXPECT_EQ(e.reason(), "the header declares an empty image");
  }
}

// Frames a run skips one by one: the folder still opens.
TEST_F(DatasetTest, RepeatedTimestampsAndMissingImagesAreKeptForTheRunToSkip) {
  const std::string list = (dir_ / "images.txt").string();
  std::ofstream(list) << "0.0 images/0.png\n0.0 images/1.png\n-0.5 images/missing.png\n";
  const Dataset dataset = Dataset::open(dir_.string());
  ASSERT_EQ(dataset.size(), 3u);
  EXPECT_DOUBLE_EQ(dataset.frames()[2].timestamp, -0.5);
  try {
    dataset.load_gray(2);
    FAIL();
  } catch (const cubemap::FileFormatError& e) {
    EXPECT_EQ(std::string(e.what()), list + ":3: image 'images/missing.png': no such image file");
  }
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
    EXPECT_EQ(std::string(e.what()),
              list + ":4: image 'images/2.png': not a PNG, JPEG, TIFF, BMP, PNM or WebP image");
  }
  // Cut short: the first half of a real PNG; empty: zero bytes.
  const std::string whole = (dir_ / "images/0.png").string();
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream((dir_ / "images/2.png").string(), std::ios::binary)
      << bytes.substr(0, bytes.size() / 2);
  try {
    dataset.load_gray(2);
    FAIL();
  } catch (const cubemap::FileFormatError& e) {
    EXPECT_EQ(std::string(e.what()), list + ":4: image 'images/2.png': the file is cut short");
  }
  std::ofstream((dir_ / "images/2.png").string(), std::ios::trunc);
  try {
    dataset.load_gray(2);
    FAIL();
  } catch (const cubemap::FileFormatError& e) {
    EXPECT_EQ(std::string(e.what()), list + ":4: image 'images/2.png': the file is empty");
  }
}

}  // namespace
}  // namespace cubemap_slam
