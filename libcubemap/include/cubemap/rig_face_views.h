#pragma once

#include <cstddef>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/rigid3.h"

namespace cubemap {

/// The faces of every camera of a rig in one list, so that a measurement's `face` also names
/// its camera. Each face is a virtual pinhole of its own camera (its face_from_cam, the
/// measurement's bearing in that camera's frame); each camera sits at cam_from_body in the
/// rig's body frame. A rig of one camera at the body's origin is the central case.
struct RigFaceViews {
  FaceViews faces;
  std::vector<int> camera_of_face;     ///< per face: its camera's index
  std::vector<Rigid3d> cam_from_body;  ///< per camera

  size_t num_cameras() const { return cam_from_body.size(); }
  /// The camera of a face; throws std::out_of_range for a bad face index.
  int camera(int face) const;
  /// cam_from_body of the camera that measured on `face`.
  const Rigid3d& cam_from_body_of_face(int face) const {
    return cam_from_body[static_cast<size_t>(camera(face))];
  }

  /// The same faces (`per_camera`, e.g. cube_face_views) on every camera: face k of camera i
  /// gets index i * per_camera.size() + k.
  static RigFaceViews repeated(const FaceViews& per_camera, std::vector<Rigid3d> cam_from_body);
  /// Throws std::invalid_argument when the lists disagree (sizes, a camera index out of range,
  /// a rotation that is not unit).
  void validate() const;
};

/// Squared pixel error of a world point seen from a rig at `body_from_world` against a
/// measurement on one of the rig's faces; infinity when the point is behind that face or the
/// face index is bad.
double rig_face_reprojection_error_squared(const Rigid3d& body_from_world,
                                           const Eigen::Vector3d& point_in_world,
                                           const BearingMeasurement& measurement,
                                           const RigFaceViews& faces);

}  // namespace cubemap
