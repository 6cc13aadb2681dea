#include "synthetic_views.h"

#include <Eigen/Geometry>

namespace cubemap_slam::test {

Descriptor random_descriptor(std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  Descriptor d;
  for (auto& b : d) b = static_cast<uint8_t>(byte(rng));
  return d;
}

World random_shell_world(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  World w;
  while (w.points.size() < n) {
    // One draw per statement, in the order GCC gave them as one call's arguments: the same
    // points with every compiler.
    const double z = u(rng), y = u(rng), x = u(rng);
    const Eigen::Vector3d d(x, y, z);
    if (d.norm() < 0.2 || d.norm() > 1.0) continue;
    w.points.push_back(d.normalized() * (3.0 + 1.5 * (u(rng) + 1.0)));
    w.descriptors.push_back(random_descriptor(rng));
  }
  return w;
}

std::shared_ptr<const FrameFeatures> observe(const Rig& rig, const World& world,
                                             const cubemap::Rigid3d& cam_from_world,
                                             std::vector<size_t>* point_of_keypoint,
                                             double max_distance) {
  std::vector<FaceKeypoint> keypoints;
  cv::Mat descriptors(0, 32, CV_8UC1);
  point_of_keypoint->clear();
  for (size_t i = 0; i < world.points.size(); ++i) {
    const Eigen::Vector3d in_cam = cam_from_world * world.points[i];
    if (in_cam.norm() > max_distance) continue;
    const auto at = rig.locate(in_cam.normalized());
    if (!at) continue;
    FaceKeypoint k;
    k.face = at->face;
    k.pixel = at->pixel;
    k.bearing = rig.faces()[k.face].unproject(k.pixel);
    keypoints.push_back(k);
    descriptors.push_back(
        cv::Mat(1, 32, CV_8UC1, const_cast<uint8_t*>(world.descriptors[i].data())));
    point_of_keypoint->push_back(i);
  }
  return std::make_shared<const FrameFeatures>(std::move(keypoints), descriptors,
                                               static_cast<int>(rig.faces().size()),
                                               rig.faces().front().width);
}

cubemap::Rigid3d camera_at(const Eigen::Vector3d& centre, double yaw) {
  const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()));
  return cubemap::Rigid3d(world_from_cam, centre).inverse();
}

}  // namespace cubemap_slam::test
