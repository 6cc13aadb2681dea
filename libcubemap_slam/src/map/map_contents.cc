#include "cubemap_slam/map/map_contents.h"

#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace cubemap_slam {

void check_map_contents(const MapContents& contents) {
  auto fail = [](const std::string& problem) { throw std::invalid_argument(problem); };
  const auto keyframe_name = [](KeyFrameId id) { return "keyframe " + std::to_string(id); };
  // Per keyframe: its index, and which keypoints a point observes already.
  std::unordered_map<KeyFrameId, size_t> index;
  std::vector<std::vector<char>> taken(contents.keyframes.size());
  for (size_t i = 0; i < contents.keyframes.size(); ++i) {
    const KeyFrame& kf = contents.keyframes[i];
    if (kf.id >= contents.next_keyframe_id)
      fail(keyframe_name(kf.id) + " is at or past the next keyframe id");
    if (!index.emplace(kf.id, i).second) fail(keyframe_name(kf.id) + " is listed twice");
    taken[i].assign(kf.features ? kf.features->size() : 0, 0);
  }
  // Links stay inside a keyframe's own map of the atlas.
  const auto known = [&](KeyFrameId id, MapId map) {
    const auto it = index.find(id);
    return it != index.end() && contents.keyframes[it->second].map == map;
  };
  for (const KeyFrame& kf : contents.keyframes) {
    if (kf.parent && (*kf.parent == kf.id || !known(*kf.parent, kf.map)))
      fail(keyframe_name(kf.id) + ": its parent " + std::to_string(*kf.parent) +
           " is not in its map");
    for (const auto& [other, weight] : kf.covisibility)
      if (other == kf.id || !known(other, kf.map) || weight <= 0)
        fail(keyframe_name(kf.id) + ": covisibility with " + std::to_string(other) +
             " is not valid");
    for (KeyFrameId other : kf.loop_edges)
      if (other == kf.id || !known(other, kf.map))
        fail(keyframe_name(kf.id) + ": its loop edge to " + std::to_string(other) +
             " is not in its map");
    if (kf.relocalized_against &&
        (*kf.relocalized_against == kf.id || !known(*kf.relocalized_against, kf.map)))
      fail(keyframe_name(kf.id) + ": the keyframe it was relocalized against, " +
           std::to_string(*kf.relocalized_against) + ", is not in its map");
    std::vector<KeyFrameId> links = kf.rig_partners;
    if (kf.rig_base) links.push_back(*kf.rig_base);
    for (KeyFrameId link : links)
      if (link == kf.id || !known(link, kf.map))
        fail(keyframe_name(kf.id) + ": its rig partner " + std::to_string(link) +
             " is not in its map");
    if ((kf.camera != 0) != kf.rig_base.has_value() || (kf.rig_base && !kf.rig_partners.empty()))
      fail(keyframe_name(kf.id) +
           ": a partner's keyframe (camera > 0) has a base, a camera-0 one "
           "may have partners");
  }
  std::unordered_set<MapPointId> seen;
  for (const MapPoint& p : contents.points) {
    const auto name = [&] { return "map point " + std::to_string(p.id); };
    if (p.id >= contents.next_point_id) fail(name() + " is at or past the next point id");
    if (!seen.insert(p.id).second) fail(name() + " is listed twice");
    const auto reference = index.find(p.reference);
    if (reference == index.end()) fail(name() + ": its reference keyframe is not in the map");
    const MapId map = contents.keyframes[reference->second].map;
    if (p.observations.empty()) fail(name() + " has no observation");
    for (const auto& [kf_id, keypoint] : p.observations) {
      const auto it = index.find(kf_id);
      if (it == index.end())
        fail(name() + ": observed by keyframe " + std::to_string(kf_id) + ", not in the map");
      if (contents.keyframes[it->second].map != map)
        fail(name() + ": observed by keyframe " + std::to_string(kf_id) + " of another map");
      std::vector<char>& slots = taken[it->second];
      if (keypoint >= slots.size())
        fail(name() + ": keypoint " + std::to_string(keypoint) + " of keyframe " +
             std::to_string(kf_id) + " is out of range");
      if (slots[keypoint])
        fail(name() + ": keypoint " + std::to_string(keypoint) + " of keyframe " +
             std::to_string(kf_id) + " already observes a point");
      slots[keypoint] = 1;
    }
  }
}

}  // namespace cubemap_slam
