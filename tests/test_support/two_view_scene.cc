#include "test_support/two_view_scene.h"

#include <cmath>
#include <random>

namespace cubemap_test {

using cubemap::BearingMeasurement;
using cubemap::CubeGeometry;

namespace {

// One draw per statement, so that every compiler makes the same scene; the order (last
// coordinate first) is the one GCC gave the draws when they were arguments of one call.
Eigen::Vector3d random_direction_in_cone(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> normal;
  while (true) {
    const double z = normal(rng), y = normal(rng), x = normal(rng);
    const Eigen::Vector3d d = Eigen::Vector3d(x, y, z).normalized();
    if (std::acos(std::clamp(d.z(), -1.0, 1.0)) <= max_angle) return d;
  }
}

BearingMeasurement measure(const Eigen::Vector3d& ray, const CubeGeometry& cube, double noise_px,
                           std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, noise_px);
  cubemap::FacePoint point = cube.to_face(ray.normalized());
  const double dy = noise(rng), dx = noise(rng);
  point.pixel += Eigen::Vector2d(dx, dy);
  return BearingMeasurement{cube.to_bearing(point), cubemap::index_of(point.face), 0};
}

}  // namespace

TwoViewScene make_two_view_scene(const cubemap::Rigid3d& cam2_from_cam1,
                                 const TwoViewSceneOptions& options) {
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> depth(options.min_depth, options.max_depth);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const CubeGeometry cube(options.face_size);
  const double max_angle = options.max_angle_deg * M_PI / 180.0;
  TwoViewScene scene;
  scene.cam2_from_cam1 = cam2_from_cam1;
  while (static_cast<int>(scene.points.size()) < options.num_points) {
    const Eigen::Vector3d direction = random_direction_in_cone(rng, max_angle);
    const Eigen::Vector3d point = depth(rng) * direction;
    const Eigen::Vector3d in_cam2 = cam2_from_cam1 * point;
    if (std::acos(std::clamp(in_cam2.normalized().z(), -1.0, 1.0)) > max_angle) continue;
    cubemap::BearingCorrespondence c;
    c.view1 = measure(point, cube, options.noise_px, rng);
    const bool outlier = unit(rng) < options.outlier_ratio;
    c.view2 = measure(outlier ? random_direction_in_cone(rng, max_angle) : in_cam2, cube,
                      options.noise_px, rng);
    scene.correspondences.push_back(c);
    scene.points.push_back(point);
    scene.is_inlier.push_back(!outlier);
  }
  return scene;
}

}  // namespace cubemap_test
