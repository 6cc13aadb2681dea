#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap_slam/io/gray_image.h"
#include "cubemap_slam/io/tum_trajectory.h"

namespace cubemap_cli {

/// Thrown by FrameSource::load for a frame past the end of the source: a video that holds
/// fewer frames than its container announced (a recording cut short).
class EndOfStream : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A sequence of gray fisheye frames with timestamps, whatever it is stored as.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Number of frames (for a video its container's count, which may be more than it holds).
  virtual size_t size() const = 0;
  virtual double timestamp(size_t index) const = 0;
  /// Frame `index` as 8-bit gray of the camera's size, with the format it was stored in.
  /// Throws std::runtime_error naming the file and the problem when it cannot be read;
  /// frames are asked for in increasing order. EndOfStream: the source ends before `index`.
  virtual cubemap_slam::GrayImage load(size_t index) = 0;
  virtual const cubemap::CameraModel& camera() const = 0;
  virtual std::optional<cubemap_slam::Trajectory> groundtruth() const { return std::nullopt; }
  /// A partner camera of the camera: another camera of a rig, where it sits
  /// (partner_from_cam) and its name.
  struct Partner {
    cubemap::CameraModel camera;
    cubemap::Rigid3d partner_from_cam;
    std::string name;
  };
  virtual std::vector<Partner> partners() const { return {}; }
  /// The partners' images of frame `index` (8-bit gray of their sizes), one per partner;
  /// empty where the frame has none. Throws as load().
  virtual std::vector<cv::Mat> load_partners(size_t /*index*/) { return {}; }
};

/// A dataset folder (calib_results.txt, images.txt, optional groundtruth.txt).
std::unique_ptr<FrameSource> open_dataset_source(const std::string& folder);

/// One camera of a rig dataset in the EuRoC / TUM-VI layout (cubemap_slam::RigDataset; the
/// rig's calibration `calib`, or found in the folder): the frames that have its image, its
/// ground truth from the body's. `description` gets "camera N of a K-camera rig (FILE)" and
/// `warnings` the pairing's (frames missing a camera's image). Throws
/// cubemap::FileFormatError naming the file, std::runtime_error for a camera the rig lacks.
/// `partners`: other cameras of the rig as partner cameras (FrameSource::partners), each
/// with a baseline to `camera`.
std::unique_ptr<FrameSource> open_rig_dataset_source(const std::string& folder, size_t camera,
                                                     const std::string& calib,
                                                     std::string* description,
                                                     std::vector<std::string>* warnings,
                                                     const std::vector<size_t>& partners = {});

/// An image folder (images in name order) with a timestamps file (one time in seconds per
/// line, '#' comments) or, without one, frame i at i / fps.
std::unique_ptr<FrameSource> open_image_folder_source(const std::string& folder,
                                                      const std::string& timestamps, double fps,
                                                      const cubemap::CameraModel& camera);

/// A video file decoded by OpenCV (FFmpeg first); frame i at i / fps (fps 0: the
/// container's rate). Throws std::runtime_error naming the file when it cannot be opened, has
/// no frame rate, or its frames are not of the camera's size (the first frame is read here).
std::unique_ptr<FrameSource> open_video_source(const std::string& path, double fps,
                                               const cubemap::CameraModel& camera);

}  // namespace cubemap_cli
