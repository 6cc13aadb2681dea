#include "cubemap_slam/io/dataset.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cubemap/file_format_error.h"
#include "cubemap/ocam_io.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/text_records.h"

namespace cubemap_slam {
namespace fs = std::filesystem;

namespace {

std::vector<DatasetFrame> read_images_txt(const std::string& path, const std::string& folder) {
  std::vector<DatasetFrame> frames;
  for_each_record(path, "image list", [&](int number, std::istringstream& fields) {
    std::string stamp, image, extra;
    if (!(fields >> stamp >> image) || (fields >> extra)) {
      throw cubemap::FileFormatError(path, number, "expected 'timestamp_s relative/path.png'");
    }
    double t = 0.0;
    if (!parse_number(stamp, &t)) {
      throw cubemap::FileFormatError(path, number, "'" + stamp + "' is not a timestamp");
    }
    if (!frames.empty() && !(t > frames.back().timestamp)) {
      throw cubemap::FileFormatError(path, number, "timestamps must increase");
    }
    if (!fs::is_regular_file(fs::path(folder) / image)) {
      throw cubemap::FileFormatError(path, number, "image '" + image + "' does not exist");
    }
    frames.push_back({t, image, number});
  });
  if (frames.empty()) throw cubemap::FileFormatError(path, 0, "no images listed");
  return frames;
}

}  // namespace

Dataset Dataset::open(const std::string& folder) {
  if (!fs::is_directory(folder))
    throw cubemap::FileFormatError(folder, 0, "no such dataset folder");
  const std::string calib = (fs::path(folder) / "calib_results.txt").string();
  if (!fs::exists(calib)) throw cubemap::FileFormatError(calib, 0, "missing calibration file");
  Dataset dataset(folder, cubemap::read_ocam_model(calib));
  dataset.frames_ = read_images_txt((fs::path(folder) / "images.txt").string(), folder);
  const std::string gt = (fs::path(folder) / "groundtruth.txt").string();
  if (fs::exists(gt)) dataset.groundtruth_ = read_tum_trajectory(gt);
  return dataset;
}

std::string Dataset::image_path(size_t index) const {
  return (fs::path(folder_) / frames_.at(index).relative_path).string();
}

cv::Mat Dataset::load_gray(size_t index) const {
  const DatasetFrame& frame = frames_.at(index);
  const std::string list = (fs::path(folder_) / "images.txt").string();
  const cv::Mat image = cv::imread(image_path(index), cv::IMREAD_GRAYSCALE);
  if (image.empty()) {
    throw cubemap::FileFormatError(list, frame.line,
                                   "cannot read image '" + frame.relative_path + "'");
  }
  if (image.cols != camera_.width() || image.rows != camera_.height()) {
    throw cubemap::FileFormatError(
        list, frame.line,
        "image '" + frame.relative_path + "' is " + std::to_string(image.cols) + "x" +
            std::to_string(image.rows) + ", the camera is " + std::to_string(camera_.width()) +
            "x" + std::to_string(camera_.height()));
  }
  return image;
}

void write_dataset_files(const std::string& folder, const cubemap::OcamModel& camera,
                         const std::vector<DatasetFrame>& frames, const Trajectory* groundtruth) {
  std::ostringstream calib;
  cubemap::write_ocam_calib_txt(camera, calib);
  write_file_atomically((fs::path(folder) / "calib_results.txt").string(), calib.str());
  std::ostringstream list;
  list << "# timestamp_s image\n";
  list.precision(9);
  for (const DatasetFrame& frame : frames) {
    list << std::fixed << frame.timestamp << ' ' << frame.relative_path << '\n';
  }
  write_file_atomically((fs::path(folder) / "images.txt").string(), list.str());
  if (groundtruth)
    write_tum_trajectory((fs::path(folder) / "groundtruth.txt").string(), *groundtruth);
}

}  // namespace cubemap_slam
