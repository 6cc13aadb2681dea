#include "cubemap_slam/init/initial_map.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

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

std::pair<KeyFrameId, KeyFrameId> build_rig_initial_map(
    Map& map, const RigTwoViewInitialization& init, const RigFrameFeatures& frame1, uint64_t index1,
    double timestamp1, const RigFrameFeatures& frame2, uint64_t index2, double timestamp2,
    const std::vector<cubemap::Rigid3d>& partners, size_t min_partner_points) {
  if (!init.success)
    throw std::invalid_argument("build_rig_initial_map: the initialization failed: " + init.reason);
  const size_t cameras = partners.size() + 1;
  if (frame1.size() != cameras || frame2.size() != cameras || !frame1[0] || !frame2[0])
    throw std::invalid_argument("build_rig_initial_map: one entry per camera, camera 0's set");
  const KeyFrameId first = map.add_keyframe(index1, timestamp1, cubemap::Rigid3d(), frame1[0]);
  const KeyFrameId second = map.add_keyframe(index2, timestamp2, init.body2_from_body1, frame2[0]);
  // Per frame and camera: its keyframe, where it has one.
  std::vector<std::vector<std::optional<KeyFrameId>>> keyframe(
      2, std::vector<std::optional<KeyFrameId>>(cameras));
  keyframe[0][0] = first;
  keyframe[1][0] = second;
  std::vector<std::vector<size_t>> seen(2, std::vector<size_t>(cameras, 0));
  for (const RigInitialPoint& p : init.points)
    for (const RigKeypoint& v : p.views) ++seen[static_cast<size_t>(v.frame)][v.camera];
  for (int f = 0; f < 2; ++f)
    for (uint32_t k = 1; k < cameras; ++k) {
      const auto& features = (f == 0 ? frame1 : frame2)[k];
      if (!features || seen[static_cast<size_t>(f)][k] < min_partner_points) continue;
      keyframe[static_cast<size_t>(f)][k] =
          map.add_partner_keyframe(f == 0 ? first : second, k, partners[k - 1], features);
    }
  for (const RigInitialPoint& p : init.points) {
    std::vector<const RigKeypoint*> kept;
    for (const RigKeypoint& v : p.views)
      if (keyframe[static_cast<size_t>(v.frame)][v.camera]) kept.push_back(&v);
    if (kept.size() < 2) continue;
    // The first observation gives the point its descriptor and pyramid level, what tracking
    // searches camera 0 for: camera 0's latest where it has one (a partner may see the point
    // at its lens's edge, on another level); it is the point's reference too.
    std::stable_sort(kept.begin(), kept.end(), [](const RigKeypoint* a, const RigKeypoint* b) {
      return std::make_pair(a->camera, -a->frame) < std::make_pair(b->camera, -b->frame);
    });
    const MapPointId point = map.add_map_point(
        p.position, *keyframe[static_cast<size_t>(kept[0]->frame)][kept[0]->camera]);
    for (const RigKeypoint* v : kept)
      map.add_observation(point, *keyframe[static_cast<size_t>(v->frame)][v->camera], v->keypoint);
  }
  for (const auto& per_frame : keyframe)
    for (const std::optional<KeyFrameId>& kf : per_frame)
      if (kf) map.update_connections(*kf);
  return {first, second};
}

}  // namespace cubemap_slam
