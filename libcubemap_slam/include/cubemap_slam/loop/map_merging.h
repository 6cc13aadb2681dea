#pragma once

#include <cstddef>
#include <vector>

#include "cubemap_slam/loop/loop_matching.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/point_fusion.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct MapMergeOptions {
  FeatureNoise noise;
  FusionOptions fusion;  ///< the other side's points into the seam's keyframes
  /// The welding window: the two keyframes of the match and this many best covisible
  /// keyframes of each move in a local BA; the other observers of their points hold.
  size_t weld_neighbours = 10;
  size_t weld_max_fixed = 60;
  BundleOptions weld_bundle;
  MapMergeOptions() {
    fusion.radius_px = 4.0;
    weld_bundle.max_iterations = 10;
  }
};

struct MapMergeStats {
  bool applied = false;  ///< false when a keyframe of the match is gone or both share a map
  MapId moved = 0;       ///< the map moved into the other's frame...
  MapId into = 0;        ///< ...and this one's from now on
  size_t moved_keyframes = 0;
  size_t fused = 0;  ///< observations added or points merged at the seam
  /// The welding window (weld_merged_maps): the seam's keyframes, and the other observers of
  /// their points (with the merged map's oldest keyframe, its gauge).
  std::vector<KeyFrameId> weld_free, weld_fixed;
  double seconds = 0.0;
};

/// Merges the maps of a match between two keyframes of different maps of the atlas (a loop
/// verified across maps, match_loop; ORB-SLAM3's map merging without inertial data): the map
/// with fewer keyframes (or the one without scale, where only the other is metric:
/// Map::is_metric) moves into the other's frame by the match's Sim(3) (SE(3) between metric
/// maps, LoopMatch::rigid), keyframes
/// (removed ones with their parents) and points alike, and joins it; the keyframe's matched
/// points replace its own and the other side's points are fused into its covisible
/// keyframes; connections are updated across the seam and a loop edge links the two
/// keyframes. Tracking must not run (the caller holds the map for update) and local mapping
/// must be paused. Returns the welding window for weld_merged_maps.
MapMergeStats merge_maps(Map& map, const Rig& rig, const LoopMatch& match,
                         const MapMergeOptions& options = {});

/// The local BA that welds a merge's seam (MapMergeStats::weld_free move, weld_fixed hold),
/// on a snapshot: the caller must not hold the map for update (the BA's write-back takes it)
/// and keeps local mapping paused. Returns whether the solver succeeded.
bool weld_merged_maps(Map& map, const Rig& rig, const MapMergeStats& merged,
                      const MapMergeOptions& options = {});

}  // namespace cubemap_slam
