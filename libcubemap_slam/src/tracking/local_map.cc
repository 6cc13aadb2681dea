#include "cubemap_slam/tracking/local_map.h"

#include <algorithm>
#include <map>
#include <set>

namespace cubemap_slam {

LocalMap build_local_map(const Map& map, const Frame& frame, std::optional<KeyFrameId> fallback,
                         const LocalMapOptions& options) {
  const std::vector<MapPointId> matched = linked_points(frame.points);
  // Keyframes by the number of the frame's points they observe.
  std::vector<std::pair<int, KeyFrameId>> ranked;
  for (const auto& [kf, n] : map.observation_counts(matched)) ranked.emplace_back(-n, kf);
  std::sort(ranked.begin(), ranked.end());
  LocalMap local;
  std::set<KeyFrameId> chosen;
  auto add = [&](KeyFrameId kf) {
    if (chosen.size() < options.max_keyframes && chosen.insert(kf).second)
      local.keyframes.push_back(kf);
  };
  if (!ranked.empty()) local.reference = ranked.front().second;
  for (const auto& [n, kf] : ranked) add(kf);
  if (fallback && map.keyframe(*fallback)) {
    if (!local.reference) local.reference = fallback;
    add(*fallback);
  }
  if (chosen.size() < options.max_keyframes)
    for (KeyFrameId n : map.best_covisible_of(local.keyframes, options.neighbours_per_keyframe))
      add(n);
  local.points = map.points_of(local.keyframes);
  return local;
}

}  // namespace cubemap_slam
