#pragma once

#include <Eigen/Core>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap/cubemap_remapper.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/rig.h"

namespace cubemap_cli {

/// What the viewer shows of one frame: handed over by the tracking loop, drawn later.
struct ViewerFrame {
  uint64_t index = 0;
  cv::Mat fisheye;  ///< the frame as read (8-bit gray), shared, not copied
  /// Keypoints of the rig's faces: face, pixel, and state (cubemap_slam::kKeypoint*).
  struct Keypoint {
    int face = 0;
    float x = 0, y = 0;
    uint8_t state = 0;
  };
  std::vector<Keypoint> keypoints;
  std::string state;  ///< the tracking state's name
  double frame_ms = 0.0;
  size_t tracked_points = 0;
  std::optional<Eigen::Vector3d> centre;  ///< camera centre in the map, when tracked
};

/// `run --viewer`: a window (OpenCV highgui) with the unfolded cube cross of the current
/// frame, its features coloured by state (green: matched map point, red: outlier, blue:
/// free), the face seams, a top view of the map points, keyframes and trajectory, and a status
/// line (state, time per frame). Its own thread does all the drawing, at most 30 times a
/// second; tracking only hands frames over (publish: the newest wins). Keys: space pauses
/// and resumes, s steps one frame while paused, q or Esc quits (the run then ends as after
/// Ctrl-C, writing its outputs).
class LiveViewer {
 public:
  /// Opens the window; without a display it says so in one line on stderr and returns null.
  static std::unique_ptr<LiveViewer> open(const cubemap::CameraModel& camera,
                                          const cubemap_slam::Rig& rig,
                                          const cubemap_slam::Map& map);
  ~LiveViewer();
  LiveViewer(const LiveViewer&) = delete;
  LiveViewer& operator=(const LiveViewer&) = delete;

  void publish(ViewerFrame frame);
  bool quit_requested() const { return quit_; }
  /// Blocks the caller while paused (a step lets one frame through); returns at once when
  /// running or when quit.
  void wait_while_paused();

 private:
  LiveViewer(const cubemap::CameraModel& camera, const cubemap_slam::Rig& rig,
             const cubemap_slam::Map& map);
  void loop();
  cv::Mat draw(const ViewerFrame& frame, bool paused);
  void refresh_map();
  void draw_top_view(cv::Mat& panel, const std::optional<Eigen::Vector3d>& centre) const;

  const cubemap_slam::Rig& rig_;
  const cubemap_slam::Map& map_;
  std::unique_ptr<cubemap::CubemapRemapper> remapper_;  ///< small faces for the cross
  int face_size_ = 0;                                   ///< of the cross' faces
  double keypoint_scale_ = 1.0;                         ///< rig face pixels -> cross pixels

  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<ViewerFrame> latest_;
  bool paused_ = false;
  bool step_ = false;
  std::atomic<bool> quit_{false};
  std::atomic<bool> stop_{false};
  std::thread thread_;

  // The viewer thread's own copies of the map (refreshed twice a second) and the path.
  std::vector<Eigen::Vector3d> points_, keyframes_, path_;  ///< of the active map
  size_t maps_ = 1;                                         ///< in the atlas
  double last_refresh_ = -1.0;
};

}  // namespace cubemap_cli
