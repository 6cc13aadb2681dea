#pragma once

#include <Eigen/Core>
#include <cmath>

#include "cubemap/camera_models/image_bounds.h"
#include "cubemap/camera_models/radial_tangential.h"

namespace cubemap {

/// Pinhole camera with radial-tangential distortion (OpenCV's default model, Kalibr's
/// `pinhole-radtan`): pixel = (fx, fy) * distort(x / z, y / z) + (cx, cy). Rays project with
/// z > 0 inside max_angle (set it to the lens' field of view: a polynomial distortion folds
/// back far outside the region it was calibrated on).
struct PinholeRadtanModel {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  RadialTangential distortion;
  int width = 0, height = 0;
  double max_angle = 1.5707963267948966;  ///< half angle (radians), below 90 degrees in effect
  /// The cone above is where the image corners reach, not the lens' own field of view (the
  /// file gave none): detect_lens_field_of_view can read that off the frames.
  bool fov_from_image_extent = false;

  template <typename T>
  Eigen::Matrix<T, 2, 1> project_unchecked(const Eigen::Matrix<T, 3, 1>& p) const {
    const Eigen::Matrix<T, 2, 1> m(p.x() / p.z(), p.y() / p.z());
    const Eigen::Matrix<T, 2, 1> d = distortion.distort(m);
    return Eigen::Matrix<T, 2, 1>(T(fx) * d.x() + T(cx), T(fy) * d.y() + T(cy));
  }

  template <typename T>
  bool project(const Eigen::Matrix<T, 3, 1>& p, Eigen::Matrix<T, 2, 1>* pixel) const {
    using std::cos;
    const T norm = p.norm();
    if (!(p.z() > T(0.0)) || !(p.z() >= T(cos(max_angle)) * norm)) return false;
    *pixel = project_unchecked(p);
    return in_image(*pixel);
  }

  template <typename T>
  bool unproject(const Eigen::Matrix<T, 2, 1>& pixel, Eigen::Matrix<T, 3, 1>* ray) const {
    const Eigen::Matrix<T, 2, 1> distorted((pixel.x() - T(cx)) / T(fx),
                                           (pixel.y() - T(cy)) / T(fy));
    Eigen::Matrix<T, 2, 1> m = distorted;
    if (!distortion.is_zero() && !distortion.undistort(distorted, &m)) return false;
    Eigen::Matrix<T, 3, 1> v(m.x(), m.y(), T(1.0));
    *ray = v / v.norm();
    return true;
  }

  template <typename T>
  bool in_image(const Eigen::Matrix<T, 2, 1>& p) const {
    return within_image(p, width, height);
  }
};

}  // namespace cubemap
