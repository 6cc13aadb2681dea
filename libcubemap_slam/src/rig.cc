#include "cubemap_slam/rig.h"

#include <algorithm>
#include <stdexcept>

namespace cubemap_slam {

Rig Rig::cube(const cubemap::CameraModel& camera, int face_size, int margin) {
  Rig rig;
  const cubemap::CubeGeometry geometry(face_size, margin);
  rig.faces_ = cubemap::cube_face_views(geometry);
  rig.margin_ = margin;
  rig.cube_remapper_ = std::make_shared<cubemap::CubemapRemapper>(camera, face_size, margin);
  for (cubemap::CubeFace face : rig.cube_remapper_->faces())
    rig.active_.push_back(cubemap::index_of(face));
  std::sort(rig.active_.begin(), rig.active_.end());
  return rig;
}

Rig Rig::rectified(const cubemap::CameraModel& camera, double fov_degrees, double focal,
                   int margin) {
  if (margin < 0) throw std::invalid_argument("Rig::rectified: the margin must not be negative");
  Rig rig;
  const cubemap::VirtualPinhole view = cubemap::VirtualPinhole::centered(fov_degrees, focal);
  rig.faces_ = {view};
  rig.active_ = {0};
  rig.margin_ = margin;
  cubemap::VirtualPinhole padded = view;
  padded.width += 2 * margin;
  padded.height += 2 * margin;
  padded.principal_point += Eigen::Vector2d(margin, margin);
  rig.rectifier_ = std::make_shared<cubemap::PinholeRectifier>(camera, padded);
  return rig;
}

bool Rig::is_active(int face) const {
  return std::binary_search(active_.begin(), active_.end(), face);
}

cv::Mat Rig::mask(int face) const {
  if (!is_active(face)) return cv::Mat();
  return cube_remapper_ ? cube_remapper_->mask(static_cast<cubemap::CubeFace>(face))
                        : rectifier_->mask();
}

void Rig::render(const cv::Mat& fisheye_gray, RigImages& out) const {
  out.faces.resize(faces_.size());
  out.masks.resize(faces_.size());
  if (cube_remapper_) {
    cubemap::CubemapImages images;
    cube_remapper_->remap(fisheye_gray, images);
    for (size_t f = 0; f < faces_.size(); ++f) {
      out.faces[f] = images.faces[f];
      out.masks[f] = mask(static_cast<int>(f));
    }
    return;
  }
  rectifier_->rectify(fisheye_gray, out.faces[0]);
  out.masks[0] = mask(0);
}

std::optional<RigPoint> Rig::locate(const Eigen::Vector3d& bearing) const {
  if (cube_remapper_) {
    const int face = cubemap::index_of(cubemap::face_of_bearing(bearing));
    if (!is_active(face)) return std::nullopt;
    RigPoint point{face, Eigen::Vector2d::Zero()};
    if (!faces_[face].project(bearing, &point.pixel)) return std::nullopt;
    return point;
  }
  RigPoint point{0, Eigen::Vector2d::Zero()};
  if (!faces_[0].project(bearing, &point.pixel) || !faces_[0].contains(point.pixel))
    return std::nullopt;
  return point;
}

unsigned cube_directions(const Rig& rig, const cubemap::Rigid3d& cam_from_camera0) {
  unsigned directions = 0;
  for (int f : rig.active_faces()) {
    const Eigen::Vector3d axis_in_cam =
        rig.faces()[static_cast<size_t>(f)].face_from_cam.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d axis = cam_from_camera0.rotation.conjugate() * axis_in_cam;
    int largest = 0;
    axis.cwiseAbs().maxCoeff(&largest);
    directions |= 1u << (2 * largest + (axis[largest] < 0.0 ? 1 : 0));
  }
  return directions;
}

}  // namespace cubemap_slam
