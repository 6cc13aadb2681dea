#pragma once

#include <memory>
#include <utility>

#include "cubemap_slam/init/two_view_initializer.h"
#include "cubemap_slam/map/map.h"

namespace cubemap_slam {

/// Puts a successful two-view initialization into `map`: two keyframes (the first at the
/// world origin), one map point per triangulated match observed by both, covisibility and
/// spanning tree. `partner_camera` > 0: frame 2 is that camera of the rig, frame 1's partner at
/// the same instant (a stereo initialization), its keyframe attached to frame 1's
/// (Map::add_partner_keyframe; index2 and timestamp2 are frame 1's); 0: a keyframe of its own.
/// Returns the two keyframe ids. Throws
/// std::invalid_argument if `initialization` did not succeed.
std::pair<KeyFrameId, KeyFrameId> build_initial_map(Map& map,
                                                    const TwoViewInitialization& initialization,
                                                    std::shared_ptr<const FrameFeatures> frame1,
                                                    uint64_t index1, double timestamp1,
                                                    std::shared_ptr<const FrameFeatures> frame2,
                                                    uint64_t index2, double timestamp2,
                                                    uint32_t partner_camera = 0);

}  // namespace cubemap_slam
