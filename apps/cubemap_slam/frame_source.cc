#include "frame_source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "cubemap/file_format_error.h"
#include "cubemap_slam/io/dataset.h"
#include "cubemap_slam/io/rig_dataset.h"
#include "image_files.h"

namespace cubemap_cli {
namespace {

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
std::string size_text(const cubemap::CameraModel& camera) {
  const Eigen::Vector2i size = cubemap::image_size(camera);
  return size_text(size.x(), size.y());
}
bool same_size(const cv::Mat& image, const cubemap::CameraModel& camera) {
  return image.cols == cubemap::image_size(camera).x() &&
         image.rows == cubemap::image_size(camera).y();
}

void check_size(const cv::Mat& image, const cubemap::CameraModel& camera, const std::string& what) {
  if (!same_size(image, camera)) {
    throw std::runtime_error(what + ": the image is " + size_text(image.cols, image.rows) +
                             ", the camera is " + size_text(camera));
  }
}

class DatasetSource final : public FrameSource {
 public:
  explicit DatasetSource(cubemap_slam::Dataset d) : dataset_(std::move(d)) {}
  size_t size() const override { return dataset_.size(); }
  double timestamp(size_t i) const override { return dataset_.frames()[i].timestamp; }
  cubemap_slam::GrayImage load(size_t i) override { return dataset_.load_gray(i); }
  const cubemap::CameraModel& camera() const override { return dataset_.camera(); }
  std::optional<cubemap_slam::Trajectory> groundtruth() const override {
    return dataset_.groundtruth();
  }

 private:
  cubemap_slam::Dataset dataset_;
};

/// The frames of a rig dataset that hold one camera's image.
class RigCameraSource final : public FrameSource {
 public:
  RigCameraSource(cubemap_slam::RigDataset d, size_t camera, std::vector<size_t> partners)
      : dataset_(std::move(d)), camera_(camera), partners_(std::move(partners)) {
    for (size_t i = 0; i < dataset_.frames().size(); ++i)
      if (dataset_.frames()[i].images.at(camera_)) frames_.push_back(i);
  }
  size_t size() const override { return frames_.size(); }
  double timestamp(size_t i) const override {
    return static_cast<double>(dataset_.frames()[frames_[i]].timestamp_ns) * 1e-9;
  }
  cubemap_slam::GrayImage load(size_t i) override {
    return dataset_.load_gray(frames_[i], camera_);
  }
  const cubemap::CameraModel& camera() const override {
    return dataset_.rig().cameras[camera_].camera;
  }
  std::optional<cubemap_slam::Trajectory> groundtruth() const override {
    return dataset_.camera_groundtruth(camera_);
  }
  std::vector<Partner> partners() const override {
    const cubemap::CameraRig& rig = dataset_.rig();
    std::vector<Partner> out;
    for (size_t p : partners_)
      out.push_back({rig.cameras[p].camera, rig.cam_from_cam(p, camera_), rig.cameras[p].name});
    return out;
  }
  std::vector<cv::Mat> load_partners(size_t i) override {
    std::vector<cv::Mat> images(partners_.size());
    for (size_t k = 0; k < partners_.size(); ++k)
      if (dataset_.frames()[frames_[i]].images.at(partners_[k]))
        images[k] = dataset_.load_gray(frames_[i], partners_[k]).image;
    return images;
  }

 private:
  cubemap_slam::RigDataset dataset_;
  size_t camera_;
  std::vector<size_t> partners_;
  std::vector<size_t> frames_;
};

class ImageFolderSource final : public FrameSource {
 public:
  ImageFolderSource(std::vector<std::filesystem::path> files, std::vector<double> times,
                    cubemap::CameraModel camera)
      : files_(std::move(files)), times_(std::move(times)), camera_(std::move(camera)) {}
  size_t size() const override { return files_.size(); }
  double timestamp(size_t i) const override { return times_[i]; }
  cubemap_slam::GrayImage load(size_t i) override {
    cubemap_slam::GrayImage gray = cubemap_slam::read_gray_image(files_[i].string());
    check_size(gray.image, camera_, files_[i].string());
    return gray;
  }
  const cubemap::CameraModel& camera() const override { return camera_; }

 private:
  std::vector<std::filesystem::path> files_;
  std::vector<double> times_;
  cubemap::CameraModel camera_;
};

/// Opens `path` with FFmpeg, else any backend OpenCV has. The backends that fail print
/// their own errors through OpenCV's log, several lines for one file that is not a video:
/// silenced here, the caller says it in one line.
/// FFmpeg's own messages on a damaged stream ("overread 8") go too, unless the user set
/// OPENCV_FFMPEG_LOGLEVEL: the run says where a video ends.
void open_video(cv::VideoCapture& capture, const std::string& path) {
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET; read when FFmpeg is first used
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  bool opened = false;
  try {
    opened = capture.open(path, cv::CAP_FFMPEG) || capture.open(path, cv::CAP_ANY);
  } catch (const cv::Exception&) {
    opened = false;
  }
  cv::utils::logging::setLogLevel(level);
  if (!opened) throw std::runtime_error(path + ": cannot open the video");
}

class VideoSource final : public FrameSource {
 public:
  VideoSource(const std::string& path, double fps, cubemap::CameraModel camera)
      : path_(path), camera_(std::move(camera)) {
    if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
    open_video(capture_, path);
    fps_ = fps > 0 ? fps : capture_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0)) throw std::runtime_error(path + ": the video has no frame rate; give --fps");
    frames_ = static_cast<size_t>(std::max(0.0, capture_.get(cv::CAP_PROP_FRAME_COUNT)));
    // Every frame of a video has one size: a wrong one is the video's error, not a frame's.
    cv::Mat first;
    if (!capture_.read(first) || first.empty())
      throw std::runtime_error(path + ": cannot decode the video's first frame");
    if (!same_size(first, camera_)) {
      throw std::runtime_error(path + ": the video is " + size_text(first.cols, first.rows) +
                               ", the camera is " + size_text(camera_));
    }
    cubemap_slam::GrayImage gray = cubemap_slam::gray_image_of(first, path_);
    last_ = {gray.image, gray.format};
    next_ = 1;
  }
  size_t size() const override { return frames_; }
  double timestamp(size_t i) const override { return i / fps_; }
  cubemap_slam::GrayImage load(size_t i) override {
    cv::Mat frame;
    if (i + 1 < next_) {  // back to an earlier frame: read again from the start
      capture_.release();
      open_video(capture_, path_);
      next_ = 0;
    }
    if (i + 1 == next_ && !last_.image.empty()) return {last_.image.clone(), last_.format};
    while (next_ <= i) {
      if (!capture_.read(frame) || frame.empty()) {
        throw EndOfStream(path_ + ": the video ends after " + std::to_string(next_) +
                          " frames (its container announced " + std::to_string(frames_) + ")");
      }
      ++next_;
    }
    cubemap_slam::GrayImage gray = cubemap_slam::gray_image_of(frame, path_);
    check_size(gray.image, camera_, path_ + " frame " + std::to_string(i));
    last_ = {gray.image.clone(), gray.format};
    return gray;
  }
  const cubemap::CameraModel& camera() const override { return camera_; }

 private:
  std::string path_;
  cubemap::CameraModel camera_;
  cv::VideoCapture capture_;
  double fps_ = 0;
  size_t frames_ = 0;
  size_t next_ = 0;
  cubemap_slam::GrayImage last_;  ///< frame next_ - 1
};

std::vector<double> read_timestamps(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw cubemap::FileFormatError(path, 0, "cannot open the file");
  std::vector<double> times;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    size_t used = 0;
    double t = 0;
    try {
      t = std::stod(line.substr(start), &used);
    } catch (const std::exception&) {
      throw cubemap::FileFormatError(path, number, "expected a timestamp in seconds");
    }
    if (!std::isfinite(t))
      throw cubemap::FileFormatError(path, number, "expected a finite timestamp in seconds");
    times.push_back(t);  // one that does not increase: the run skips its frame
  }
  return times;
}

}  // namespace

std::unique_ptr<FrameSource> open_dataset_source(const std::string& folder) {
  return std::make_unique<DatasetSource>(cubemap_slam::Dataset::open(folder));
}

std::unique_ptr<FrameSource> open_rig_dataset_source(const std::string& folder, size_t camera,
                                                     const std::string& calib,
                                                     std::string* description,
                                                     std::vector<std::string>* warnings,
                                                     const std::vector<size_t>& partners) {
  cubemap_slam::RigDataset d = cubemap_slam::RigDataset::open(folder, calib);
  std::vector<size_t> cameras{camera};
  cameras.insert(cameras.end(), partners.begin(), partners.end());
  for (size_t i = 0; i < cameras.size(); ++i) {
    const size_t c = cameras[i];
    if (c >= d.rig().size())
      throw std::runtime_error("--cameras " + std::to_string(c) + ": the rig of " +
                               d.calibration_file() + " has " + std::to_string(d.rig().size()) +
                               " camera(s)");
    if (std::find(cameras.begin(), cameras.begin() + i, c) != cameras.begin() + i)
      throw std::runtime_error("--cameras: camera " + std::to_string(c) + " twice");
    if (i > 0 && !(d.rig().baseline(camera, c) > 0.0))
      throw std::runtime_error("--cameras: cameras " + std::to_string(camera) + " and " +
                               std::to_string(c) + " of " + d.calibration_file() +
                               " share their centre (no stereo baseline)");
  }
  if (description) {
    *description = "camera " + std::to_string(camera) + " (" + d.rig().cameras[camera].name +
                   ") of a " + std::to_string(d.rig().size()) + "-camera rig (" +
                   d.calibration_file() + ")";
    for (size_t p : partners) {
      char baseline[32];
      std::snprintf(baseline, sizeof(baseline), "%.3f", d.rig().baseline(camera, p));
      *description += ", partner camera " + std::to_string(p) + " (" + d.rig().cameras[p].name +
                      ", " + baseline + " m away)";
    }
  }
  if (warnings) *warnings = d.warnings();
  return std::make_unique<RigCameraSource>(std::move(d), camera, partners);
}

std::unique_ptr<FrameSource> open_image_folder_source(const std::string& folder,
                                                      const std::string& timestamps, double fps,
                                                      const cubemap::CameraModel& camera) {
  std::vector<std::filesystem::path> files = collect_image_files({folder});
  if (files.empty()) throw std::runtime_error(folder + ": no image files in the folder");
  std::vector<double> times;
  if (!timestamps.empty()) {
    times = read_timestamps(timestamps);
    if (times.size() != files.size()) {
      throw std::runtime_error(timestamps + ": " + std::to_string(times.size()) +
                               " timestamps for " + std::to_string(files.size()) + " images in " +
                               folder);
    }
  } else {
    if (!(fps > 0)) throw std::runtime_error("--images needs --timestamps or --fps");
    for (size_t i = 0; i < files.size(); ++i) times.push_back(i / fps);
  }
  return std::make_unique<ImageFolderSource>(std::move(files), std::move(times), camera);
}

std::unique_ptr<FrameSource> open_video_source(const std::string& path, double fps,
                                               const cubemap::CameraModel& camera) {
  return std::make_unique<VideoSource>(path, fps, camera);
}

}  // namespace cubemap_cli
