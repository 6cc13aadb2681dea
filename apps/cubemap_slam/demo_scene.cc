#include "demo_scene.h"

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace cubemap_cli {
namespace {

// Room half extents (metres) around the camera: x right, y down, z forward.
const Eigen::Vector3d kRoomHalfSize(2.5, 1.3, 3.0);
constexpr double kCheckerSize = 0.25;

// Colour of the room surface hit by the ray, as BGR in [0, 255].
Eigen::Vector3d shade(const Eigen::Vector3d& ray) {
  // Nearest wall: the axis whose plane the ray reaches first.
  double t = std::numeric_limits<double>::infinity();
  int axis = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(ray(a)) < 1e-12) continue;
    const double ta = kRoomHalfSize(a) / std::abs(ray(a));
    if (ta < t) {
      t = ta;
      axis = a;
    }
  }
  const Eigen::Vector3d hit = t * ray;
  const int side = ray(axis) > 0 ? 1 : 0;
  const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
  const double u = hit(u_axis) / kCheckerSize, v = hit(v_axis) / kCheckerSize;
  const bool dark = (static_cast<long>(std::floor(u)) + static_cast<long>(std::floor(v))) % 2 != 0;
  static const std::array<Eigen::Vector3d, 6> kTints = {
      Eigen::Vector3d(60, 90, 200),  Eigen::Vector3d(200, 120, 60), Eigen::Vector3d(80, 180, 90),
      Eigen::Vector3d(180, 80, 170), Eigen::Vector3d(90, 200, 220), Eigen::Vector3d(200, 200, 200)};
  Eigen::Vector3d colour = kTints[2 * axis + side] * (dark ? 0.35 : 1.0);
  // A disc per wall, to break the grid's symmetry.
  const double du = hit(u_axis) - 0.6 * (side ? 1 : -1), dv = hit(v_axis) - 0.3;
  if (du * du + dv * dv < 0.16) colour = Eigen::Vector3d(30, 30, 30) + 0.2 * colour;
  return colour;
}

}  // namespace

cv::Mat render_demo_fisheye(const cubemap::CameraModel& camera) {
  cv::Mat image(cubemap::image_size(camera).y(), cubemap::image_size(camera).x(), CV_8UC3);
  cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (double dy : {-0.25, 0.25}) {
          for (double dx : {-0.25, 0.25}) {
            Eigen::Vector3d ray;
            if (cubemap::unproject(camera, Eigen::Vector2d(x + dx, y + dy), &ray) &&
                cubemap::in_field_of_view(camera, ray))
              sum += shade(ray);
          }
        }
        const Eigen::Vector3d c = 0.25 * sum;
        image.at<cv::Vec3b>(y, x) =
            cv::Vec3b(cv::saturate_cast<uchar>(c(0)), cv::saturate_cast<uchar>(c(1)),
                      cv::saturate_cast<uchar>(c(2)));
      }
    }
  });
  return image;
}

}  // namespace cubemap_cli
