#include "cubemap_slam/tracking/map_reset.h"

#include <vector>

namespace cubemap_slam {

bool discard_active_map(Map& map, LocalMapper& mapper, KeyframeDatabase* database,
                        bool keep_other_maps) {
  mapper.reset();  // waits until mapping is idle: nothing touches the map meanwhile
  const MapId young = map.active_map();
  const bool others = keep_other_maps && map.num_keyframes(young) < map.num_keyframes();
  const std::vector<KeyFrameId> gone = others ? map.keyframe_ids(young) : std::vector<KeyFrameId>{};
  {
    const auto update = map.hold_for_update();  // nor a loop correction
    if (others)
      map.remove_map(young);
    else
      map.clear();
  }
  if (database) {
    if (others)
      for (KeyFrameId kf : gone) database->erase(kf);
    else
      database->clear();
  }
  return others;
}

}  // namespace cubemap_slam
