#include "cubemap_slam/mapping/point_fusion.h"

#include <cmath>
#include <limits>

namespace cubemap_slam {

size_t fuse_points_into(Map& map, const Rig& rig, KeyFrameId target,
                        const std::vector<MapPointId>& points, const FeatureNoise& noise,
                        const FusionOptions& options) {
  const auto kf = map.keyframe(target);
  if (!kf || !kf->features) return 0;
  const FrameFeatures& features = *kf->features;
  size_t fused = 0;
  for (const TrackingPointView& point : map.tracking_views(points)) {
    const Eigen::Vector3d in_cam = kf->cam_from_world * point.position;
    if (!(in_cam.norm() > 0.0)) continue;
    const Eigen::Vector3d bearing = in_cam.normalized();
    if (!rig.locate(bearing)) continue;
    const int level =
        point.predicted_level(in_cam.norm(), noise.level_scale_factor, options.num_levels);
    const double radius = options.radius_px * noise.sigma(level) / noise.sigma_px;
    int best = std::numeric_limits<int>::max();
    long best_index = -1;
    for (size_t k : search_by_bearing(rig, features, bearing, radius, level - 1, level + 1)) {
      // The reprojection error on the keypoint's own face.
      const FaceKeypoint& key = features.keypoints()[k];
      Eigen::Vector2d projected;
      if (!rig.faces()[key.face].project(bearing, &projected)) continue;
      const double sigma = noise.sigma(key.level);
      if ((projected - key.pixel).squaredNorm() > options.reprojection_chi2 * sigma * sigma)
        continue;
      const int d = hamming_distance(point.descriptor.data(), features.descriptor(k));
      if (d < best) best = d, best_index = static_cast<long>(k);
    }
    if (best_index < 0 || best > options.max_descriptor_distance) continue;
    if (map.fuse_observation(point.id, target, static_cast<size_t>(best_index))) ++fused;
  }
  return fused;
}

size_t fuse_with_neighbours(Map& map, const Rig& rig, KeyFrameId kf,
                            const std::vector<KeyFrameId>& neighbours, const FeatureNoise& noise,
                            const FusionOptions& options) {
  size_t fused = 0;
  for (KeyFrameId n : neighbours)
    fused += fuse_points_into(map, rig, n, map.points_of({kf}), noise, options);
  fused += fuse_points_into(map, rig, kf, map.points_of(neighbours), noise, options);
  return fused;
}

}  // namespace cubemap_slam
