#include "cubemap_slam/init/stereo_initializer.h"

#include <string>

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

}  // namespace cubemap_slam
