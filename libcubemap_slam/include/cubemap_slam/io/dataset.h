#pragma once

#include <istream>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap_slam/io/gray_image.h"
#include "cubemap_slam/io/tum_trajectory.h"

namespace cubemap_slam {

/// One line of images.txt: "timestamp_s relative/path.png".
struct DatasetFrame {
  double timestamp = 0.0;
  std::string relative_path;
  int line = 0;  ///< in images.txt, for error messages
};

/// The lines of an images.txt read from `in` (`name` is the file errors name): well formed,
/// finite timestamps, at least one. Throws cubemap::FileFormatError naming the line.
std::vector<DatasetFrame> parse_image_list(std::istream& in, const std::string& name);

/// The camera file of a dataset folder: calib_results.txt, or else camera.yaml or
/// camera.json, the first that exists (calib_results.txt's path when none does). Any of them
/// may hold any calibration cubemap::read_camera_models reads: it goes by content.
std::string dataset_camera_file(const std::string& folder);

/// A dataset folder: the camera file (dataset_camera_file: OCamCalib's calib_results.txt or
/// another calibration as camera.yaml / camera.json), images.txt (timestamp and image path
/// per line, '#' comments), the images, and optionally groundtruth.txt (TUM, T_wc of the
/// fisheye camera).
class Dataset {
 public:
  /// Reads and checks the folder: the calibration parses, images.txt exists, its lines are
  /// well formed with finite timestamps, at least one image file exists, the ground truth
  /// (if present) parses. Throws cubemap::FileFormatError naming the file and line.
  /// Timestamps that do not increase and missing images are kept: load_gray reports a
  /// missing image, and a run skips both frame by frame.
  static Dataset open(const std::string& folder);

  const std::string& folder() const { return folder_; }
  const cubemap::CameraModel& camera() const { return camera_; }
  const std::vector<DatasetFrame>& frames() const { return frames_; }
  size_t size() const { return frames_.size(); }
  const std::optional<Trajectory>& groundtruth() const { return groundtruth_; }
  std::string image_path(size_t index) const;

  /// Decodes frame `index` as 8-bit gray (read_gray_image). Throws cubemap::FileFormatError
  /// naming images.txt's line and the image when it cannot be read or has the wrong size.
  GrayImage load_gray(size_t index) const;

 private:
  Dataset(std::string folder, cubemap::CameraModel camera)
      : folder_(std::move(folder)), camera_(std::move(camera)) {}

  std::string folder_;
  cubemap::CameraModel camera_;
  std::vector<DatasetFrame> frames_;
  std::optional<Trajectory> groundtruth_;
};

/// Writes the text files of a dataset folder (the camera as calib_results.txt for an
/// OCamCalib camera, as a Kalibr camera.yaml for the others; images.txt and, when given,
/// groundtruth.txt); the images are the caller's. Every file is written atomically.
void write_dataset_files(const std::string& folder, const cubemap::CameraModel& camera,
                         const std::vector<DatasetFrame>& frames, const Trajectory* groundtruth);

}  // namespace cubemap_slam
