#include "cubemap_slam/map/map_elements.h"

#include <algorithm>
#include <cmath>

namespace cubemap_slam {

int TrackingPointView::predicted_level(double distance, double scale_factor, int num_levels) const {
  if (!(distance > 0.0) || !(level_distance > 0.0)) return level;
  const double shift = std::log(level_distance / distance) / std::log(scale_factor);
  return std::clamp(level + static_cast<int>(std::lround(shift)), 0, num_levels - 1);
}

cubemap::Rigid3d place_relative(cubemap::Rigid3d cam_from_keyframe, double shrink,
                                const cubemap::Rigid3d& keyframe_cam_from_world) {
  cam_from_keyframe.translation /= shrink;
  return cam_from_keyframe * keyframe_cam_from_world;
}

cubemap::Rigid3d KeyframePlacement::place(const cubemap::Rigid3d& cam_from_keyframe,
                                          double scale_then) const {
  return place_relative(cam_from_keyframe, scale / scale_then, cam_from_world);
}

std::vector<MapPointId> linked_points(const std::vector<MapPointId>& per_keypoint) {
  std::vector<MapPointId> ids;
  for (MapPointId p : per_keypoint)
    if (p != kNoMapPoint) ids.push_back(p);
  return ids;
}

std::vector<char> linked_mask(const std::vector<MapPointId>& per_keypoint) {
  std::vector<char> mask(per_keypoint.size(), 0);
  for (size_t i = 0; i < per_keypoint.size(); ++i) mask[i] = per_keypoint[i] != kNoMapPoint;
  return mask;
}

}  // namespace cubemap_slam
