#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/camera_models/camera_model.h"
#include "cubemap/cubemap_remapper.h"
#include "cubemap/rigid3.h"

namespace cubemap_slam {

/// The per-face images of one frame: face f's (W + 2m)-wide image with margin m, and its
/// validity mask (255: the ray is seen by the fisheye). Empty for faces not rendered.
struct RigImages {
  std::vector<cv::Mat> faces;
  std::vector<cv::Mat> masks;
};

/// A point on a face of the rig: face index and pixel in that face's own region.
struct RigPoint {
  int face = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

/// The set of virtual pinhole faces the SLAM works on: the cube's faces the lens needs (the
/// default), or one rectified pinhole (the paper's ORB-Rect baseline). Everything downstream
/// (features, matching, optimisation) is written against faces(), so both cost the same.
class Rig {
 public:
  /// Cube faces of W x W rendered with margin m (W = face_size).
  static Rig cube(const cubemap::CameraModel& camera, int face_size, int margin);
  /// One view looking along the axis, `fov_degrees` wide, focal `focal` (ORB-Rect: 100
  /// degrees, the focal of 650-px faces, i.e. 325), rendered with margin m.
  static Rig rectified(const cubemap::CameraModel& camera, double fov_degrees, double focal,
                       int margin);

  /// Each face's own region as a virtual pinhole (no margin), indexed by face id. For the
  /// cube the ids are index_of(CubeFace) and all six are listed; only active ones are rendered.
  const cubemap::FaceViews& faces() const { return faces_; }
  const std::vector<int>& active_faces() const { return active_; }
  bool is_active(int face) const;
  int margin() const { return margin_; }
  bool is_cube() const { return static_cast<bool>(cube_remapper_); }

  /// The validity mask of an active face's (W + 2m)-wide image (fixed per camera).
  cv::Mat mask(int face) const;

  /// Renders a gray fisheye frame into the active faces (with margins) and their masks.
  void render(const cv::Mat& fisheye_gray, RigImages& out) const;

  /// The active face a bearing is measured on and its pixel there (the face of the largest
  /// axis for the cube; the single view when the bearing falls inside it). Empty when no
  /// active face sees the bearing inside its own region.
  std::optional<RigPoint> locate(const Eigen::Vector3d& bearing) const;

 private:
  Rig() = default;
  cubemap::FaceViews faces_;
  std::vector<int> active_;
  int margin_ = 0;
  std::shared_ptr<const cubemap::CubemapRemapper> cube_remapper_;
  std::shared_ptr<const cubemap::PinholeRectifier> rectifier_;
};

/// The directions of camera 0's cube (its frame's +x, -x, +y, -y, +z, -z: bits 0-5) that the
/// active faces of `rig`, a camera at cam_from_camera0, look along (each face's axis taken to
/// the nearest of them).
unsigned cube_directions(const Rig& rig, const cubemap::Rigid3d& cam_from_camera0 = {});

}  // namespace cubemap_slam
