#include "live_viewer.h"

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "cubemap_slam/tracking/tracked_frame.h"

namespace cubemap_cli {
using namespace cubemap_slam;

namespace {

const char* const kWindow = "cubemap_slam";
constexpr int kCrossFace = 220;                      // face size of the drawn cross
constexpr int kTopView = 3 * kCrossFace;             // the top view's side
constexpr int kStatus = 56;                          // the status lines' height
constexpr size_t kMaxDrawnPoints = 30000;            // map points in the top view
constexpr std::chrono::milliseconds kFrameTime(33);  // at most 30 drawings per second

/// Whether an X display can be opened (Qt, behind highgui, aborts the process when it cannot).
/// libX11 is opened at run time, so the tool does not link it.
bool display_available(std::string* why) {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    *why = "DISPLAY is not set";
    return false;
  }
  void* x11 = dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
  if (x11 == nullptr) {
    *why = "libX11 is not installed";
    return false;
  }
  using Open = void* (*)(const char*);
  using Close = int (*)(void*);
  const auto open = reinterpret_cast<Open>(dlsym(x11, "XOpenDisplay"));
  const auto close = reinterpret_cast<Close>(dlsym(x11, "XCloseDisplay"));
  void* connection = open && close ? open(nullptr) : nullptr;
  if (connection) close(connection);
  dlclose(x11);
  if (connection == nullptr) *why = std::string("cannot open the display ") + display;
  return connection != nullptr;
}

double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const cv::Scalar kMatched(60, 200, 60), kOutlier(40, 40, 230), kFree(230, 150, 40);

}  // namespace

std::unique_ptr<LiveViewer> LiveViewer::open(const cubemap::CameraModel& camera, const Rig& rig,
                                             const Map& map) {
  std::string why;
  if (!display_available(&why)) {
    std::cerr << "run: --viewer: no display (" << why << "): running without the viewer"
              << std::endl;
    return nullptr;
  }
  return std::unique_ptr<LiveViewer>(new LiveViewer(camera, rig, map));
}

LiveViewer::LiveViewer(const cubemap::CameraModel& camera, const Rig& rig, const Map& map)
    : rig_(rig), map_(map) {
  if (rig.is_cube()) {
    face_size_ = kCrossFace;
    remapper_ = std::make_unique<cubemap::CubemapRemapper>(camera, face_size_);
    keypoint_scale_ = static_cast<double>(face_size_) / rig.faces().front().width;
  }
  thread_ = std::thread([this] { loop(); });
}

LiveViewer::~LiveViewer() {
  stop_ = true;
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void LiveViewer::publish(ViewerFrame frame) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    latest_ = std::move(frame);
  }
  changed_.notify_all();
}

void LiveViewer::wait_while_paused() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !paused_ || step_ || quit_ || stop_; });
  step_ = false;
}

void LiveViewer::refresh_map() {
  const double now = seconds_now();
  if (now - last_refresh_ < 0.5) return;
  last_refresh_ = now;
  keyframes_.clear();
  // The active map of the atlas: the others are in frames of their own.
  const MapId active = map_.active_map();
  maps_ = map_.map_ids().size();
  for (KeyFrameId id : map_.keyframe_ids(active))
    if (const auto pose = map_.keyframe_pose(id)) keyframes_.push_back(pose->inverse().translation);
  std::vector<MapPointId> ids = map_.map_point_ids(active);
  if (ids.size() > kMaxDrawnPoints) {
    std::vector<MapPointId> some;
    const size_t step = (ids.size() + kMaxDrawnPoints - 1) / kMaxDrawnPoints;
    for (size_t i = 0; i < ids.size(); i += step) some.push_back(ids[i]);
    ids.swap(some);
  }
  points_.clear();
  for (const auto& [id, p] : map_.positions(ids)) points_.push_back(p);
}

void LiveViewer::draw_top_view(cv::Mat& panel, const std::optional<Eigen::Vector3d>& centre) const {
  panel.setTo(cv::Scalar(28, 24, 20));
  // Looking down the map's y axis (the first camera's down): x to the right, z up the panel.
  Eigen::Vector2d low(1e300, 1e300), high(-1e300, -1e300);
  for (const Eigen::Vector3d& k : keyframes_) {
    low = low.cwiseMin(Eigen::Vector2d(k.x(), k.z()));
    high = high.cwiseMax(Eigen::Vector2d(k.x(), k.z()));
  }
  if (keyframes_.empty()) return;
  const Eigen::Vector2d mid = 0.5 * (low + high);
  const double extent = std::max(1e-3, 1.6 * (high - low).maxCoeff() + 1e-3);
  const double scale = panel.cols / extent;
  const auto to_pixel = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(panel.cols / 2 + scale * (p.x() - mid.x())),
                     static_cast<int>(panel.rows / 2 - scale * (p.z() - mid.y())));
  };
  const cv::Rect inside(0, 0, panel.cols, panel.rows);
  for (const Eigen::Vector3d& p : points_) {
    const cv::Point q = to_pixel(p);
    if (inside.contains(q)) panel.at<cv::Vec3b>(q) = cv::Vec3b(200, 200, 200);
  }
  for (size_t i = 1; i < path_.size(); ++i)
    cv::line(panel, to_pixel(path_[i - 1]), to_pixel(path_[i]), cv::Scalar(255, 170, 70), 1,
             cv::LINE_AA);
  for (const Eigen::Vector3d& k : keyframes_)
    cv::circle(panel, to_pixel(k), 3, cv::Scalar(60, 60, 255), cv::FILLED, cv::LINE_AA);
  if (centre) cv::circle(panel, to_pixel(*centre), 6, cv::Scalar(80, 255, 255), 2, cv::LINE_AA);
}

cv::Mat LiveViewer::draw(const ViewerFrame& frame, bool paused) {
  const int cross_width = 4 * kCrossFace, cross_height = 3 * kCrossFace;
  cv::Mat canvas(cross_height + kStatus, cross_width + kTopView, CV_8UC3, cv::Scalar(20, 20, 20));
  cv::Mat cross_area = canvas(cv::Rect(0, 0, cross_width, cross_height));
  if (remapper_ && !frame.fisheye.empty()) {
    cv::Mat cross;
    remapper_->remap_cross(frame.fisheye, cross);
    cv::cvtColor(cross, cross_area, cv::COLOR_GRAY2BGR);
    // The seams: each rendered face's square.
    for (cubemap::CubeFace face : remapper_->faces()) {
      const cv::Point origin = cubemap::CubemapRemapper::cross_origin(face, face_size_);
      cv::rectangle(cross_area, cv::Rect(origin, cv::Size(face_size_, face_size_)),
                    cv::Scalar(0, 200, 255), 1);
    }
    for (const ViewerFrame::Keypoint& k : frame.keypoints) {
      const cv::Point origin = cubemap::CubemapRemapper::cross_origin(
          static_cast<cubemap::CubeFace>(k.face), face_size_);
      const cv::Point at(origin.x + static_cast<int>(k.x * keypoint_scale_),
                         origin.y + static_cast<int>(k.y * keypoint_scale_));
      const cv::Scalar colour = k.state == kKeypointMatched   ? kMatched
                                : k.state == kKeypointOutlier ? kOutlier
                                                              : kFree;
      cv::circle(cross_area, at, 2, colour, 1, cv::LINE_AA);
    }
  } else if (!frame.fisheye.empty()) {
    // One rectified view: the fisheye frame as it came.
    cv::Mat bgr, fitted;
    cv::cvtColor(frame.fisheye, bgr, cv::COLOR_GRAY2BGR);
    const double s = std::min(static_cast<double>(cross_width) / bgr.cols,
                              static_cast<double>(cross_height) / bgr.rows);
    cv::resize(bgr, fitted, cv::Size(), s, s);
    fitted.copyTo(cross_area(cv::Rect(0, 0, fitted.cols, fitted.rows)));
  }
  cv::Mat top = canvas(cv::Rect(cross_width, 0, kTopView, cross_height));
  draw_top_view(top, frame.centre);
  char line[256];
  std::snprintf(line, sizeof(line),
                "frame %llu  %s  %zu map points tracked  %.1f ms per frame  %zu keyframes  "
                "%zu map points  active map %zu of %zu maps%s",
                static_cast<unsigned long long>(frame.index), frame.state.c_str(),
                frame.tracked_points, frame.frame_ms, keyframes_.size(), points_.size(),
                static_cast<size_t>(map_.active_map()), maps_, paused ? "  [paused]" : "");
  cv::putText(canvas, line, cv::Point(10, cross_height + 22), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  cv::putText(canvas,
              "green: matched map point   red: outlier   blue: free   |   space: pause   s: "
              "step   q: quit",
              cv::Point(10, cross_height + 46), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(170, 170, 170), 1, cv::LINE_AA);
  return canvas;
}

void LiveViewer::loop() {
  try {
    cv::namedWindow(kWindow, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
    cv::moveWindow(kWindow, 0, 0);
    uint64_t drawn = ~0ull;
    bool was_paused = false;
    while (!stop_) {
      const auto start = std::chrono::steady_clock::now();
      std::optional<ViewerFrame> frame;
      bool paused = false;
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (latest_ && latest_->index != drawn) frame = latest_;
        paused = paused_;
      }
      if (frame || paused != was_paused) {
        refresh_map();
        if (frame) {
          drawn = frame->index;
          if (frame->centre) path_.push_back(*frame->centre);
        } else {
          const std::lock_guard<std::mutex> lock(mutex_);
          frame = latest_;
        }
        if (frame) cv::imshow(kWindow, draw(*frame, paused));
        was_paused = paused;
      }
      const auto spent = std::chrono::steady_clock::now() - start;
      const int wait_ms = static_cast<int>(std::max<int64_t>(
          1, std::chrono::duration_cast<std::chrono::milliseconds>(kFrameTime - spent).count()));
      const int key = cv::waitKey(wait_ms) & 0xff;
      const std::lock_guard<std::mutex> lock(mutex_);
      if (key == ' ') paused_ = !paused_;
      if (key == 's' && paused_) step_ = true;
      if (key == 'q' || key == 27) quit_ = true;
      if (key == ' ' || key == 's' || key == 'q' || key == 27) changed_.notify_all();
    }
    cv::destroyWindow(kWindow);
  } catch (const cv::Exception& e) {
    std::cerr << "run: --viewer: " << e.what() << ": running without the viewer" << std::endl;
    const std::lock_guard<std::mutex> lock(mutex_);
    paused_ = false;
    changed_.notify_all();
  }
}

}  // namespace cubemap_cli
