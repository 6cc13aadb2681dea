#pragma once

#include <Eigen/Core>
#include <optional>

namespace cubemap {

/// A virtual pinhole camera that shares the fisheye's optical centre: a rotation
/// `face_from_cam` into its own frame (x right, y down, z along its axis) and the intrinsics
/// K = [f 0 cx; 0 f cy; 0 0 1] of a width x height image. Cube faces and the single
/// rectified view are both of this kind.
struct VirtualPinhole {
  Eigen::Matrix3d face_from_cam = Eigen::Matrix3d::Identity();
  double focal = 1.0;
  Eigen::Vector2d principal_point = Eigen::Vector2d::Zero();
  int width = 0;
  int height = 0;

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << focal, 0.0, principal_point.x(), 0.0, focal, principal_point.y(), 0.0, 0.0, 1.0;
    return k;
  }

  /// Face pixel of a point or ray in the camera frame, without any bounds check. Returns
  /// false when the ray does not point into the view's half space (z <= 0 in its frame).
  template <typename T>
  bool project(const Eigen::Matrix<T, 3, 1>& ray_in_cam, Eigen::Matrix<T, 2, 1>* pixel) const {
    const Eigen::Matrix<T, 3, 1> ray = face_from_cam.cast<T>() * ray_in_cam;
    if (!(ray.z() > T(0.0))) return false;
    pixel->x() = T(focal) * ray.x() / ray.z() + T(principal_point.x());
    pixel->y() = T(focal) * ray.y() / ray.z() + T(principal_point.y());
    return true;
  }

  /// Unit bearing in the camera frame of a pixel of this view.
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel) const {
    const Eigen::Vector3d ray((pixel.x() - principal_point.x()) / focal,
                              (pixel.y() - principal_point.y()) / focal, 1.0);
    return (face_from_cam.transpose() * ray).normalized();
  }

  bool contains(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0.0 && pixel.y() >= 0.0 && pixel.x() < width && pixel.y() < height;
  }

  /// A view looking along the camera's axis with a full field of view `fov_degrees` across
  /// its width, focal length `focal` (the paper's ORB-Rect: 100 degrees, the cube faces' f).
  static VirtualPinhole centered(double fov_degrees, double focal);
};

}  // namespace cubemap
