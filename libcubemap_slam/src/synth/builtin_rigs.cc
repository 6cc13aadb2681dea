#include "cubemap_slam/synth/builtin_rigs.h"

#include <cmath>
#include <string>

#include "cubemap/builtin_cameras.h"

namespace cubemap_slam::synth {
namespace {

/// TUM-VI cam0's published Kannala-Brandt intrinsics (512x512).
cubemap::KannalaBrandtModel tumvi_like_camera(double fov_degrees) {
  cubemap::KannalaBrandtModel m;
  m.fx = 190.97847715128717, m.fy = 190.9733070521226;
  m.cx = 254.93170605935475, m.cy = 256.8974428996504;
  m.k1 = 0.0034823894022493434, m.k2 = 0.0007150348452162257;
  m.k3 = -0.0020532361418706202, m.k4 = 0.00020293673591811182;
  m.width = 512, m.height = 512;
  m.max_angle = fov_degrees / 2.0 * M_PI / 180.0;
  return m;
}

/// A camera at `centre` in the body frame, turned `yaw_degrees` about the body's y axis (down):
/// 90 looks right (+x), -90 left, 180 back.
cubemap::RigCamera placed(const cubemap::CameraModel& camera, double yaw_degrees,
                          const Eigen::Vector3d& centre, const std::string& name) {
  const Eigen::Quaterniond body_from_cam(
      Eigen::AngleAxisd(yaw_degrees * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  return {camera, cubemap::Rigid3d(body_from_cam, centre).inverse(), name};
}

}  // namespace

std::optional<cubemap::CameraRig> builtin_rig(std::string_view name) {
  cubemap::CameraRig rig;
  rig.body = "cam0";
  if (name == "stereo") {
    rig.cameras = {placed(tumvi_like_camera(195.0), 0.0, Eigen::Vector3d::Zero(), "cam0"),
                   placed(tumvi_like_camera(195.0), 0.0, Eigen::Vector3d(0.10, 0.0, 0.0), "cam1")};
  } else if (name == "lafida3") {
    const cubemap::CameraModel lafida = cubemap::lafida_cam0_camera();
    rig.cameras = {placed(lafida, 0.0, Eigen::Vector3d::Zero(), "cam0"),
                   placed(lafida, -90.0, Eigen::Vector3d(-0.05, 0.0, -0.04), "cam1"),
                   placed(lafida, 90.0, Eigen::Vector3d(0.05, 0.0, -0.04), "cam2")};
  } else if (name == "dual360") {
    rig.cameras = {
        placed(tumvi_like_camera(200.0), 0.0, Eigen::Vector3d::Zero(), "cam0"),
        placed(tumvi_like_camera(200.0), 180.0, Eigen::Vector3d(0.0, 0.0, -0.03), "cam1")};
  } else {
    return std::nullopt;
  }
  return rig;
}

}  // namespace cubemap_slam::synth
