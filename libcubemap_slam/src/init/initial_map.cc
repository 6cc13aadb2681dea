#include "cubemap_slam/init/initial_map.h"

#include <stdexcept>

namespace cubemap_slam {

std::pair<KeyFrameId, KeyFrameId> build_initial_map(Map& map, const TwoViewInitialization& init,
                                                    std::shared_ptr<const FrameFeatures> frame1,
                                                    uint64_t index1, double timestamp1,
                                                    std::shared_ptr<const FrameFeatures> frame2,
                                                    uint64_t index2, double timestamp2,
                                                    uint32_t partner_camera) {
  if (!init.success)
    throw std::invalid_argument("build_initial_map: the initialization failed: " + init.reason);
  const KeyFrameId first =
      map.add_keyframe(index1, timestamp1, cubemap::Rigid3d(), std::move(frame1));
  // A stereo partner is attached to the first keyframe (the world: its pose is cam_from_base).
  const KeyFrameId second =
      partner_camera != 0
          ? map.add_partner_keyframe(first, partner_camera, init.cam2_from_world, std::move(frame2))
          : map.add_keyframe(index2, timestamp2, init.cam2_from_world, std::move(frame2));
  for (size_t i = 0; i < init.points.size(); ++i) {
    const MapPointId point = map.add_map_point(init.points[i], first);
    map.add_observation(point, first, init.matches[i].index1);
    map.add_observation(point, second, init.matches[i].index2);
  }
  map.update_connections(first);
  map.update_connections(second);
  return {first, second};
}

}  // namespace cubemap_slam
