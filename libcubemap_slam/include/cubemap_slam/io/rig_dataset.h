#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cubemap/camera_models/camera_rig.h"
#include "cubemap_slam/io/gray_image.h"
#include "cubemap_slam/io/tum_trajectory.h"

namespace cubemap_slam {

/// One instant of a rig dataset: the image of each camera taken then, where there is one.
struct RigFrame {
  int64_t timestamp_ns = 0;                        ///< cam0's (the first camera's)
  std::vector<std::optional<std::string>> images;  ///< per camera, relative to the folder
};

/// A folder in the EuRoC / TUM-VI layout: `mav0/camN/data.csv` ("#timestamp [ns],filename"
/// per line) with the images in `mav0/camN/data/`, optionally the ground truth of the rig's
/// body in `mav0/state_groundtruth_estimate0/data.csv` (EuRoC) or `mav0/mocap0/data.csv`
/// (TUM-VI): timestamp [ns], position, quaternion w x y z (further columns ignored).
/// The rig's calibration: `calib` when given, else the first of `camchain.yaml`,
/// `dso/camchain.yaml` (as TUM-VI ships it), `rig.yaml` in the folder (read_camera_rig), else
/// every camera's `mav0/camN/sensor.yaml` (as EuRoC ships them; the body is the IMU).
class RigDataset {
 public:
  /// Reads and checks the folder: a calibration with as many cameras as `mav0/cam*` folders
  /// (at least one), every data.csv well formed, the ground truth (if present). Frames are
  /// paired by timestamp: a camera's image belongs to the first camera's frame within a
  /// quarter of its median frame interval; an image with no such frame, and a frame missing
  /// a camera's image, are counted in warnings(). Throws cubemap::FileFormatError naming the
  /// file and line.
  static RigDataset open(const std::string& folder, const std::string& calib = "");

  /// Whether `folder` has the layout (a `mav0/cam0` folder).
  static bool has_layout(const std::string& folder);

  const std::string& folder() const { return folder_; }
  const std::string& calibration_file() const { return calibration_file_; }
  const cubemap::CameraRig& rig() const { return rig_; }
  const std::vector<RigFrame>& frames() const { return frames_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// The body's poses in the world (T_wb), seconds.
  const std::optional<Trajectory>& body_groundtruth() const { return body_groundtruth_; }
  /// Camera `camera`'s poses in the world: T_wc = T_wb * T_bc.
  std::optional<Trajectory> camera_groundtruth(size_t camera) const;

  std::string image_path(size_t frame, size_t camera) const;
  /// Decodes a camera's image of a frame as 8-bit gray. Throws cubemap::FileFormatError
  /// naming the camera's data.csv when the frame has no image of that camera, or it cannot be
  /// read or has the wrong size.
  GrayImage load_gray(size_t frame, size_t camera) const;

 private:
  std::string folder_, calibration_file_;
  cubemap::CameraRig rig_;
  std::vector<RigFrame> frames_;
  std::vector<std::string> warnings_;
  std::optional<Trajectory> body_groundtruth_;
};

/// The rig as our rig YAML at `path` (camera_rig_text), each camera's calibration beside it
/// as <stem>_<camera name>.txt (OCamCalib) or .yaml (Kalibr); the folder is made. Every file
/// is written atomically.
void write_camera_rig(const std::string& path, const cubemap::CameraRig& rig);

/// Writes the text files of a rig dataset: each camera's data.csv, the body's ground truth as
/// mav0/mocap0/data.csv (when given) and the rig as rig.yaml (write_camera_rig); the images
/// are the caller's. Every file is written atomically.
void write_rig_dataset_files(const std::string& folder, const cubemap::CameraRig& rig,
                             const std::vector<RigFrame>& frames,
                             const Trajectory* body_groundtruth);

/// The file name of a camera's image at a time, as EuRoC names them: "<ns>.png".
std::string rig_image_name(int64_t timestamp_ns, const std::string& extension = ".png");

}  // namespace cubemap_slam
