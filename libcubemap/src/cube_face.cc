#include "cubemap/cube_face.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cubemap {
namespace {

constexpr double kQuarterPi = 0.7853981633974483;

Eigen::Matrix3d rows(double a, double b, double c, double d, double e, double f, double g, double h,
                     double i) {
  Eigen::Matrix3d m;
  m << a, b, c, d, e, f, g, h, i;
  return m;
}

}  // namespace

std::string_view face_name(CubeFace face) {
  static constexpr std::array<std::string_view, 6> kNames = {"front", "right",  "left",
                                                             "top",   "bottom", "back"};
  return kNames[index_of(face)];
}

std::optional<CubeFace> face_from_name(std::string_view name) {
  for (CubeFace face : kAllCubeFaces) {
    if (face_name(face) == name) return face;
  }
  return std::nullopt;
}

const Eigen::Matrix3d& face_from_cam(CubeFace face) {
  // Rows are the face's x, y, z axes written in the camera frame.
  static const std::array<Eigen::Matrix3d, 6> kRotations = {
      Eigen::Matrix3d::Identity(),         // front: axis +z
      rows(0, 0, -1, 0, 1, 0, 1, 0, 0),    // right: axis +x, its right is -z
      rows(0, 0, 1, 0, 1, 0, -1, 0, 0),    // left: axis -x, its right is +z
      rows(1, 0, 0, 0, 0, 1, 0, -1, 0),    // top: axis -y, its down is +z
      rows(1, 0, 0, 0, 0, -1, 0, 1, 0),    // bottom: axis +y, its down is -z
      rows(-1, 0, 0, 0, 1, 0, 0, 0, -1)};  // back: axis -z, its right is -x
  return kRotations[index_of(face)];
}

CubeFace face_of_bearing(const Eigen::Vector3d& b) {
  const double ax = std::abs(b.x()), ay = std::abs(b.y()), az = std::abs(b.z());
  if (az >= ax && az >= ay) return b.z() >= 0.0 ? CubeFace::kFront : CubeFace::kBack;
  if (ax >= ay) return b.x() >= 0.0 ? CubeFace::kRight : CubeFace::kLeft;
  return b.y() >= 0.0 ? CubeFace::kBottom : CubeFace::kTop;
}

std::vector<CubeFace> faces_for_field_of_view(double max_angle) {
  std::vector<CubeFace> faces = {CubeFace::kFront};
  if (max_angle > kQuarterPi) {
    faces.insert(faces.end(),
                 {CubeFace::kRight, CubeFace::kLeft, CubeFace::kTop, CubeFace::kBottom});
  }
  if (max_angle > 3.0 * kQuarterPi) faces.push_back(CubeFace::kBack);
  return faces;
}

VirtualPinhole VirtualPinhole::centered(double fov_degrees, double focal) {
  if (!(fov_degrees > 0.0 && fov_degrees < 180.0) || !(focal > 0.0)) {
    throw std::invalid_argument("a pinhole view needs 0 < fov < 180 degrees and focal > 0");
  }
  VirtualPinhole view;
  view.focal = focal;
  const int size =
      static_cast<int>(std::lround(2.0 * focal * std::tan(0.5 * fov_degrees * M_PI / 180.0)));
  view.width = size;
  view.height = size;
  view.principal_point = Eigen::Vector2d(0.5 * size, 0.5 * size);
  return view;
}

CubeGeometry::CubeGeometry(int face_size, int margin) : face_size_(face_size), margin_(margin) {
  if (face_size <= 0) {
    throw std::invalid_argument("cube face size must be positive, got " +
                                std::to_string(face_size));
  }
  if (margin < 0 || margin > face_size / 2) {
    throw std::invalid_argument("cube face margin must lie in [0, face size / 2], got " +
                                std::to_string(margin));
  }
}

Eigen::Matrix3d CubeGeometry::K() const { return face_view(CubeFace::kFront).K(); }

VirtualPinhole CubeGeometry::face_view(CubeFace face) const {
  VirtualPinhole view;
  view.face_from_cam = face_from_cam(face);
  view.focal = focal();
  view.principal_point = Eigen::Vector2d(0.5 * face_size_, 0.5 * face_size_);
  view.width = face_size_;
  view.height = face_size_;
  return view;
}

VirtualPinhole CubeGeometry::padded_face_view(CubeFace face) const {
  VirtualPinhole view = face_view(face);
  view.principal_point += Eigen::Vector2d(margin_, margin_);
  view.width = padded_size();
  view.height = padded_size();
  return view;
}

bool CubeGeometry::to_face_pixel(const Eigen::Vector3d& bearing, CubeFace face,
                                 Eigen::Vector2d* pixel) const {
  return face_view(face).project(bearing, pixel);
}

FacePoint CubeGeometry::to_face(const Eigen::Vector3d& bearing) const {
  FacePoint point;
  point.face = face_of_bearing(bearing);
  to_face_pixel(bearing, point.face, &point.pixel);
  return point;
}

Eigen::Vector3d CubeGeometry::to_bearing(const FacePoint& point) const {
  return face_view(point.face).unproject(point.pixel);
}

}  // namespace cubemap
