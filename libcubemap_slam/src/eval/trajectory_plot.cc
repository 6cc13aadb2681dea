#include "cubemap_slam/eval/trajectory_plot.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace cubemap_slam {
namespace {

cv::Scalar error_colour(double fraction) {
  cv::Mat value(1, 1, CV_8UC1, cv::Scalar(std::clamp(fraction, 0.0, 1.0) * 255.0));
  cv::Mat colour;
  cv::applyColorMap(value, colour, cv::COLORMAP_JET);
  const cv::Vec3b c = colour.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

}  // namespace

cv::Mat plot_trajectories(const Trajectory& estimate, const Trajectory& groundtruth,
                          const TrajectoryEvaluation& ev, int width, int height) {
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  // Axes: the two of largest spread of the ground truth.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const StampedPose& p : groundtruth) {
    lo = lo.cwiseMin(p.world_from_cam.translation);
    hi = hi.cwiseMax(p.world_from_cam.translation);
  }
  std::vector<Eigen::Vector3d> aligned;
  for (const auto& [e, g] : ev.matches)
    aligned.push_back(ev.alignment * estimate[e].world_from_cam.translation);
  for (const Eigen::Vector3d& p : aligned) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d extent = hi - lo;
  int a = 0, b = 1;
  if (extent(2) > std::min(extent(0), extent(1))) {
    if (extent(0) < extent(1))
      a = 2;
    else
      b = 2;
  }
  if (a > b) std::swap(a, b);
  const int margin = 60, bar = 70;
  const double span = std::max({extent(a), extent(b), 1e-9});
  const double pixels = std::min(width - 2 * margin - bar, height - 2 * margin);
  const double s = pixels / span;
  auto to_pixel = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(margin + (p(a) - lo(a)) * s),
                     static_cast<int>(height - margin - (p(b) - lo(b)) * s));
  };
  for (size_t k = 1; k < groundtruth.size(); ++k) {
    cv::line(canvas, to_pixel(groundtruth[k - 1].world_from_cam.translation),
             to_pixel(groundtruth[k].world_from_cam.translation), cv::Scalar(60, 60, 60), 2,
             cv::LINE_AA);
  }
  const double max_error = std::max(ev.ate_max, 1e-12);
  for (size_t k = 1; k < aligned.size(); ++k) {
    cv::line(canvas, to_pixel(aligned[k - 1]), to_pixel(aligned[k]),
             error_colour(ev.errors[k] / max_error), 2, cv::LINE_AA);
  }
  // Colour bar.
  const int x0 = width - bar + 10, y_top = margin, y_bottom = height - margin;
  for (int y = y_top; y <= y_bottom; ++y) {
    cv::line(canvas, cv::Point(x0, y), cv::Point(x0 + 20, y),
             error_colour(1.0 - static_cast<double>(y - y_top) / (y_bottom - y_top)));
  }
  char text[160];
  std::snprintf(text, sizeof(text), "%.3f m", max_error);
  cv::putText(canvas, text, cv::Point(x0 - 25, y_top - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(canvas, "0 m", cv::Point(x0 - 5, y_bottom + 18), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(text, sizeof(text),
                "ATE RMSE %.3f m (%.2f %% of %.1f m), scale %.3f, %zu/%zu poses", ev.ate_rmse,
                ev.ate_rmse_percent_of_path, ev.path_length, ev.alignment.scale, ev.matched,
                ev.estimate_poses);
  cv::putText(canvas, text, cv::Point(margin, 30), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const char* axis_names = "xyz";
  std::snprintf(text, sizeof(text),
                "top view: %c right, %c up (m); grey: ground truth, colour: estimate by error",
                axis_names[a], axis_names[b]);
  cv::putText(canvas, text, cv::Point(margin, height - 20), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  // Scale bar: the longest 1, 2 or 5 x 10^k metres within a quarter of the view.
  const double decade = std::pow(10.0, std::floor(std::log10(span / 4)));
  double length = decade;
  for (double step : {2.0, 5.0}) {
    if (step * decade <= span / 4) length = step * decade;
  }
  const cv::Point start(margin, height - 45);
  cv::line(canvas, start, start + cv::Point(static_cast<int>(length * s), 0), cv::Scalar(0, 0, 0),
           2);
  std::snprintf(text, sizeof(text), "%g m", length);
  cv::putText(canvas, text, start + cv::Point(static_cast<int>(length * s) + 6, 5),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return canvas;
}

}  // namespace cubemap_slam
