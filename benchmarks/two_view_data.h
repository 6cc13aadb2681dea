#pragma once

// Synthetic two-view data for the benchmarks: random motions, points all around a 190-degree
// camera, measured on 650-px cube faces with 1 px noise, a share replaced by outliers.

#include <cmath>
#include <random>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/rigid3.h"

namespace cubemap_bench {

constexpr int kFaceSize = 650;

struct Scene {
  cubemap::Rigid3d cam2_from_cam1;
  std::vector<cubemap::BearingCorrespondence> correspondences;
  std::vector<char> is_inlier;
};

inline Scene make_scene(int n, double outlier_ratio, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const cubemap::CubeGeometry cube(kFaceSize);
  const double max_angle = 95.0 * M_PI / 180.0;
  auto direction = [&]() {
    while (true) {
      const Eigen::Vector3d d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      if (std::acos(d.z()) <= max_angle) return d;
    }
  };
  auto measure = [&](const Eigen::Vector3d& ray) {
    cubemap::FacePoint p = cube.to_face(ray.normalized());
    p.pixel += Eigen::Vector2d(normal(rng), normal(rng));
    return cubemap::BearingMeasurement{cube.to_bearing(p), cubemap::index_of(p.face), 0};
  };
  Scene scene;
  const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3 * unit(rng), axis));
  const Eigen::Vector3d centre = 0.5 * Eigen::Vector3d(normal(rng), 0.3 * normal(rng), normal(rng));
  scene.cam2_from_cam1 = cubemap::Rigid3d(q, -(q * centre));
  while (static_cast<int>(scene.correspondences.size()) < n) {
    const Eigen::Vector3d point = (2.0 + 8.0 * unit(rng)) * direction();
    const Eigen::Vector3d in_cam2 = scene.cam2_from_cam1 * point;
    if (std::acos(in_cam2.normalized().z()) > max_angle) continue;
    const bool outlier = unit(rng) < outlier_ratio;
    scene.correspondences.push_back({measure(point), measure(outlier ? direction() : in_cam2)});
    scene.is_inlier.push_back(!outlier);
  }
  return scene;
}

}  // namespace cubemap_bench
