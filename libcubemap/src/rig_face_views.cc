#include "cubemap/rig_face_views.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace cubemap {

int RigFaceViews::camera(int face) const {
  if (face < 0 || face >= static_cast<int>(camera_of_face.size()))
    throw std::out_of_range("RigFaceViews: face " + std::to_string(face) + " out of range");
  return camera_of_face[static_cast<size_t>(face)];
}

RigFaceViews RigFaceViews::repeated(const FaceViews& per_camera,
                                    std::vector<Rigid3d> cam_from_body) {
  RigFaceViews views;
  for (size_t camera = 0; camera < cam_from_body.size(); ++camera) {
    for (const VirtualPinhole& face : per_camera) {
      views.faces.push_back(face);
      views.camera_of_face.push_back(static_cast<int>(camera));
    }
  }
  views.cam_from_body = std::move(cam_from_body);
  return views;
}

void RigFaceViews::validate() const {
  if (faces.size() != camera_of_face.size())
    throw std::invalid_argument("RigFaceViews: " + std::to_string(faces.size()) + " faces but " +
                                std::to_string(camera_of_face.size()) + " camera indices");
  for (int camera : camera_of_face)
    if (camera < 0 || camera >= static_cast<int>(cam_from_body.size()))
      throw std::invalid_argument("RigFaceViews: camera index " + std::to_string(camera) + " of " +
                                  std::to_string(cam_from_body.size()) + " cameras");
  for (const Rigid3d& pose : cam_from_body)
    if (!pose.translation.allFinite() || std::abs(pose.rotation.norm() - 1.0) > 1e-9)
      throw std::invalid_argument("RigFaceViews: a camera pose is not a rigid transform");
}

double rig_face_reprojection_error_squared(const Rigid3d& body_from_world,
                                           const Eigen::Vector3d& point_in_world,
                                           const BearingMeasurement& measurement,
                                           const RigFaceViews& faces) {
  const int face = measurement.face;
  if (face < 0 || face >= static_cast<int>(faces.faces.size()))
    return std::numeric_limits<double>::infinity();
  const VirtualPinhole& view = faces.faces[static_cast<size_t>(face)];
  const Eigen::Vector3d in_cam =
      faces.cam_from_body_of_face(face) * (body_from_world * point_in_world);
  Eigen::Vector2d predicted, measured;
  if (!view.project(in_cam, &predicted) || !view.project(measurement.bearing, &measured))
    return std::numeric_limits<double>::infinity();
  return (predicted - measured).squaredNorm();
}

}  // namespace cubemap
