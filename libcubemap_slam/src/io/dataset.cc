#include "cubemap_slam/io/dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap/file_format_error.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/text_records.h"

namespace cubemap_slam {
namespace fs = std::filesystem;

namespace {

std::vector<DatasetFrame> read_images_txt(const std::string& path, const std::string& folder) {
  std::ifstream in(path);
  if (!in) throw cubemap::FileFormatError(path, 0, "cannot open the image list");
  const std::vector<DatasetFrame> frames = parse_image_list(in, path);
  const bool any = std::any_of(frames.begin(), frames.end(), [&](const DatasetFrame& f) {
    std::error_code error;
    return fs::is_regular_file(fs::path(folder) / f.relative_path, error);
  });
  if (!any) {
    throw cubemap::FileFormatError(path, 0,
                                   "none of the " + std::to_string(frames.size()) +
                                       " images listed exists (the first: '" +
                                       frames.front().relative_path + "')");
  }
  return frames;
}

// The camera file names a dataset folder may hold, in the order they are looked for.
constexpr const char* kCameraFileNames[] = {"calib_results.txt", "camera.yaml", "camera.json"};

}  // namespace

std::string dataset_camera_file(const std::string& folder) {
  for (const char* name : kCameraFileNames) {
    const fs::path path = fs::path(folder) / name;
    std::error_code error;
    if (fs::exists(path, error)) return path.string();
  }
  return (fs::path(folder) / kCameraFileNames[0]).string();
}

std::vector<DatasetFrame> parse_image_list(std::istream& in, const std::string& path) {
  std::vector<DatasetFrame> frames;
  for_each_record(in, [&](int number, std::istringstream& fields) {
    std::string stamp, image, extra;
    if (!(fields >> stamp >> image) || (fields >> extra)) {
      throw cubemap::FileFormatError(path, number, "expected 'timestamp_s relative/path.png'");
    }
    double t = 0.0;
    if (!parse_number(stamp, &t)) {
      throw cubemap::FileFormatError(path, number, "'" + stamp + "' is not a timestamp");
    }
    if (!std::isfinite(t)) {
      throw cubemap::FileFormatError(path, number, "'" + stamp + "' is not a finite timestamp");
    }
    // Timestamps that do not increase and missing images are the run's to skip, frame by
    // frame: a long recording with one bad frame is still worth running.
    frames.push_back({t, image, number});
  });
  if (frames.empty()) throw cubemap::FileFormatError(path, 0, "no images listed");
  return frames;
}

Dataset Dataset::open(const std::string& folder) {
  if (!fs::is_directory(folder))
    throw cubemap::FileFormatError(folder, 0, "no such dataset folder");
  const std::string calib = dataset_camera_file(folder);
  if (!fs::exists(calib)) {
    throw cubemap::FileFormatError(calib, 0,
                                   "missing calibration file (nor camera.yaml nor camera.json)");
  }
  Dataset dataset(folder, cubemap::read_camera_model(calib));
  dataset.frames_ = read_images_txt((fs::path(folder) / "images.txt").string(), folder);
  const std::string gt = (fs::path(folder) / "groundtruth.txt").string();
  if (fs::exists(gt)) dataset.groundtruth_ = read_tum_trajectory(gt);
  return dataset;
}

std::string Dataset::image_path(size_t index) const {
  return (fs::path(folder_) / frames_.at(index).relative_path).string();
}

GrayImage Dataset::load_gray(size_t index) const {
  const DatasetFrame& frame = frames_.at(index);
  const std::string list = (fs::path(folder_) / "images.txt").string();
  GrayImage gray;
  try {
    gray = read_gray_image(image_path(index));
  } catch (const ImageFileError& e) {
    throw cubemap::FileFormatError(list, frame.line,
                                   "image '" + frame.relative_path + "': " + e.reason());
  }
  const cv::Mat& image = gray.image;
  const Eigen::Vector2i size = cubemap::image_size(camera_);
  if (image.cols != size.x() || image.rows != size.y()) {
    throw cubemap::FileFormatError(list, frame.line,
                                   "image '" + frame.relative_path + "' is " +
                                       std::to_string(image.cols) + "x" +
                                       std::to_string(image.rows) + ", the camera is " +
                                       std::to_string(size.x()) + "x" + std::to_string(size.y()));
  }
  return gray;
}

void write_dataset_files(const std::string& folder, const cubemap::CameraModel& camera,
                         const std::vector<DatasetFrame>& frames, const Trajectory* groundtruth) {
  // OCamCalib's calib_results.txt for an OCamCalib camera, a Kalibr camchain otherwise; a
  // camera file of the other name left from an earlier dataset would be read first.
  const bool ocam = std::holds_alternative<cubemap::OcamModel>(camera);
  const char* name = ocam ? "calib_results.txt" : "camera.yaml";
  for (const char* other : kCameraFileNames) {
    std::error_code error;
    if (std::string(other) != name) fs::remove(fs::path(folder) / other, error);
  }
  write_file_atomically((fs::path(folder) / name).string(), cubemap::camera_file_text(camera));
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
