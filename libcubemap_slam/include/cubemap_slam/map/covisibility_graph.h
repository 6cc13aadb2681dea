#pragma once

#include <optional>
#include <vector>

#include "cubemap_slam/map/map_store.h"

namespace cubemap_slam {

// The graph over a MapStore's keyframes: covisibility edges weighted by shared points, the
// spanning tree (each keyframe's parent is the best earlier neighbour it had when connected),
// loop edges, and the links of a relocalized keyframe. Edges stay symmetric and inside one
// map of the atlas. Unlocked: Map calls these under its mutex.

/// Recomputes kf's covisibility edges (both ways) from shared points: edges with at least
/// `min_shared` points, or the single best when none reaches it; a keyframe without parent
/// gets the best neighbour created before it as parent.
void update_connections(MapStore& store, KeyFrameId kf, int min_shared);
/// For each listed keyframe (unknown ones skipped), up to n neighbours with the largest
/// weights, best first, concatenated (duplicates kept).
std::vector<KeyFrameId> best_covisible_of(const MapStore& store, const std::vector<KeyFrameId>& kfs,
                                          size_t n);
/// Links two keyframes by a loop edge (both ways).
void add_loop_edge(MapStore& store, KeyFrameId a, KeyFrameId b);
/// Takes kf out of the graph before it is removed: its covisibility and loop edges go, its
/// children move to its parent (or become roots), keyframes relocalized against it go on from
/// its parent, and if it was relocalized the next keyframe made takes its link. kf's own
/// parent stays set (its retired pose is kept relative to it).
void detach_keyframe(MapStore& store, KeyFrameId kf);
/// The pose graph of the keyframes (of one map, or all), ascending ids.
std::vector<KeyframeNode> pose_graph_nodes(const MapStore& store,
                                           std::optional<MapId> map = std::nullopt);

}  // namespace cubemap_slam
