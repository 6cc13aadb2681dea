#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "cubemap/virtual_pinhole.h"

namespace cubemap {

/// The six faces of the cube around the camera centre. Each is a 90-degree virtual pinhole
/// whose axis is one of the camera's (x right, y down, z forward) half axes.
enum class CubeFace : int { kFront = 0, kRight = 1, kLeft = 2, kTop = 3, kBottom = 4, kBack = 5 };

inline constexpr std::array<CubeFace, 6> kAllCubeFaces = {CubeFace::kFront,  CubeFace::kRight,
                                                          CubeFace::kLeft,   CubeFace::kTop,
                                                          CubeFace::kBottom, CubeFace::kBack};
inline constexpr int kNumCubeFaces = 6;

inline int index_of(CubeFace face) { return static_cast<int>(face); }

/// "front", "right", "left", "top", "bottom", "back".
std::string_view face_name(CubeFace face);
std::optional<CubeFace> face_from_name(std::string_view name);

/// Rotation from the camera frame into the face's frame (x right, y down, z along the face's
/// axis). Orientations follow the unfolded cross: the top face's lower edge and the bottom
/// face's upper edge meet the front face; left, front, right, back run left to right.
const Eigen::Matrix3d& face_from_cam(CubeFace face);

/// The face a bearing falls on: the one of its largest absolute coordinate.
CubeFace face_of_bearing(const Eigen::Vector3d& bearing);

/// The faces a camera whose field-of-view cone has half angle `max_angle` (radians) sees:
/// the front always, the four side faces past 45 degrees, the back past 135 degrees.
std::vector<CubeFace> faces_for_field_of_view(double max_angle);

/// A point on a cube face: the face and the pixel in that face's own W x W image.
struct FacePoint {
  CubeFace face = CubeFace::kFront;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

/// Cube-face geometry for W x W faces: f = W/2 and principal point (W/2, W/2), so the face's
/// own region [0, W) x [0, W) spans exactly 90 degrees. Faces may be rendered with a margin of
/// m pixels on every side ((W + 2m)^2 images, same focal length), whose pixel p corresponds
/// to face pixel p - m.
class CubeGeometry {
 public:
  explicit CubeGeometry(int face_size, int margin = 0);

  int face_size() const { return face_size_; }
  int margin() const { return margin_; }
  double focal() const { return 0.5 * face_size_; }
  /// Side of a face image with its margin: W + 2m.
  int padded_size() const { return face_size_ + 2 * margin_; }

  /// The intrinsics of a face's own W x W region.
  Eigen::Matrix3d K() const;
  /// The face as a virtual pinhole of its own W x W region.
  VirtualPinhole face_view(CubeFace face) const;
  /// The face as a virtual pinhole of its (W + 2m)^2 image with margin.
  VirtualPinhole padded_face_view(CubeFace face) const;

  /// Face and face pixel of a bearing (face of the largest coordinate).
  FacePoint to_face(const Eigen::Vector3d& bearing) const;
  /// Face pixel of a bearing on a given face; false when the bearing does not point into that
  /// face's half space. The pixel may lie outside [0, W).
  bool to_face_pixel(const Eigen::Vector3d& bearing, CubeFace face, Eigen::Vector2d* pixel) const;
  /// Unit bearing of a face pixel.
  Eigen::Vector3d to_bearing(const FacePoint& point) const;

 private:
  int face_size_;
  int margin_;
};

}  // namespace cubemap
