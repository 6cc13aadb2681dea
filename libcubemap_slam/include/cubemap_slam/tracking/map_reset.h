#pragma once

#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/place/keyframe_database.h"

namespace cubemap_slam {

/// Discards the active map, lost too young to relocalize in (the tracker's reset): with
/// `keep_other_maps` and other maps of the atlas holding keyframes, only the active map's
/// keyframes and points go, with their entries in the database (if any); otherwise the map
/// and the database are cleared. Waits until mapping is idle and holds the map's update gate
/// meanwhile, so that neither mapping nor a loop correction touches what goes. Returns
/// whether other maps were kept.
bool discard_active_map(Map& map, LocalMapper& mapper, KeyframeDatabase* database,
                        bool keep_other_maps);

}  // namespace cubemap_slam
