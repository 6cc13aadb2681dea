#include "cubemap_slam/init/stereo_initializer.h"

#include <algorithm>
#include <string>
#include <unordered_map>

namespace cubemap_slam {

TwoViewInitialization initialize_stereo(const FrameFeatures& cam, const cubemap::FaceViews& faces,
                                        const FrameFeatures& partner,
                                        const cubemap::FaceViews& partner_faces,
                                        const cubemap::Rigid3d& partner_from_cam,
                                        const StereoInitializerOptions& options) {
  const std::vector<StereoMatch> matches =
      match_stereo(cam, faces, partner, partner_faces, partner_from_cam, options.matching);
  TwoViewInitialization init;
  init.candidate_matches = matches.size();
  if (matches.size() < options.min_points) {
    init.reason = "too few stereo points (" + std::to_string(matches.size()) + " < " +
                  std::to_string(options.min_points) + ")";
    return init;
  }
  init.success = true;
  init.cam2_from_world = partner_from_cam;
  for (const StereoMatch& m : matches) {
    init.matches.push_back({m.keypoint0, m.keypoint1});
    init.points.push_back(m.point);
  }
  return init;
}

std::optional<double> metric_scale(const TwoViewInitialization& init,
                                   const std::vector<StereoDepth>& depths, size_t min_points) {
  if (!init.success) return std::nullopt;
  // Per frame, its keypoints' points (in the world: frame 1's camera).
  std::unordered_map<size_t, size_t> of_keypoint[2];
  for (size_t j = 0; j < init.matches.size(); ++j) {
    of_keypoint[0][init.matches[j].index1] = j;
    of_keypoint[1][init.matches[j].index2] = j;
  }
  std::vector<double> ratios;
  for (const StereoDepth& d : depths) {
    if (d.frame != 1 && d.frame != 2) continue;
    const auto& index = of_keypoint[d.frame - 1];
    const auto it = index.find(d.keypoint);
    if (it == index.end()) continue;
    const Eigen::Vector3d& world = init.points[it->second];
    const double distance = (d.frame == 1 ? world : init.cam2_from_world * world).norm();
    if (distance > 0.0 && d.depth_m > 0.0) ratios.push_back(d.depth_m / distance);
  }
  if (ratios.size() < std::max<size_t>(min_points, 1)) return std::nullopt;
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  return ratios[ratios.size() / 2];
}

void scale_initialization(TwoViewInitialization& init, double factor) {
  for (Eigen::Vector3d& p : init.points) p *= factor;
  init.cam2_from_world.translation *= factor;
}

}  // namespace cubemap_slam
