#pragma once

#include <memory>
#include <utility>

#include "cubemap_slam/init/rig_initializer.h"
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

/// Puts a rig's two-view initialization into `map`: camera 0's keyframe of each frame (the
/// first at the world origin), each partner's keyframe of each frame attached to it
/// (partners[k - 1]: camera k from camera 0) where it sees at least `min_partner_points` of the
/// points, the points observed twice or more in those keyframes, covisibility and spanning
/// tree. frame1 / frame2: per camera (0, then the partners) its features, null where missing.
/// Returns camera 0's two keyframe ids. Throws std::invalid_argument if `initialization` did
/// not succeed.
std::pair<KeyFrameId, KeyFrameId> build_rig_initial_map(
    Map& map, const RigTwoViewInitialization& initialization, const RigFrameFeatures& frame1,
    uint64_t index1, double timestamp1, const RigFrameFeatures& frame2, uint64_t index2,
    double timestamp2, const std::vector<cubemap::Rigid3d>& partners, size_t min_partner_points);

}  // namespace cubemap_slam
