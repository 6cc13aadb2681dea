#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap/rigid3.h"

namespace cubemap {

/// One camera of a rig: its model and its pose in the rig's body frame.
struct RigCamera {
  CameraModel camera;
  Rigid3d cam_from_body;  ///< x_cam = cam_from_body * x_body
  std::string name;       ///< as its file calls it: "cam0", "Camera2", ...
};

/// Cameras fixed to one body (a stereo pair, a multi-fisheye rig, a 360-degree camera). The
/// body frame is whatever the calibration put there: cam0 itself, or an IMU.
struct CameraRig {
  std::vector<RigCamera> cameras;
  std::string body = "cam0";  ///< what the body frame is ("cam0", "imu")

  size_t size() const { return cameras.size(); }
  /// x_to = cam_from_cam(to, from) * x_from.
  Rigid3d cam_from_cam(size_t to, size_t from) const {
    return cameras.at(to).cam_from_body * cameras.at(from).cam_from_body.inverse();
  }
  /// The distance between two cameras' centres (the calibration's unit: metres).
  double baseline(size_t a, size_t b) const { return cam_from_cam(a, b).translation.norm(); }
};

/// A rig of one camera, its body frame the camera's own.
inline CameraRig single_camera_rig(const CameraModel& camera) {
  CameraRig rig;
  rig.cameras.push_back({camera, Rigid3d(), "cam0"});
  return rig;
}

}  // namespace cubemap
