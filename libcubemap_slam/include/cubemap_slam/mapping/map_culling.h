#pragma once

#include <cstdint>
#include <vector>

#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/optim/residual_metric.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

/// A point created by local mapping, watched for a few keyframes (ORB-SLAM's recent points).
struct RecentPoint {
  MapPointId id = 0;
  KeyFrameId created_at = 0;  ///< the keyframe being processed when it was created
};

struct PointCullingOptions {
  double min_found_ratio = 0.25;  ///< found / visible by tracking
  size_t min_observations = 3;    ///< needed once `observation_grace` keyframes have passed
  uint64_t observation_grace = 2;
  uint64_t watch_keyframes = 3;  ///< after this many keyframes a point is no longer watched
};

/// Removes recent points that tracking rarely finds where it expects them, or that too few
/// keyframes observe a while after their creation; points watched long enough leave the
/// list. `keyframes_processed` counts the keyframes mapping has handled, as `created_at`.
/// Returns the number removed.
size_t cull_recent_points(Map& map, std::vector<RecentPoint>& recent, uint64_t keyframes_processed,
                          const PointCullingOptions& options = {});

/// Removes the observations, among `kfs`, of points observed by them whose whitened error
/// exceeds chi2 (or that are behind the measured face) after local BA; a point left with one
/// observation goes too. Returns the number of observations removed.
size_t remove_outlier_observations(Map& map, const Rig& rig, const std::vector<KeyFrameId>& kfs,
                                   ResidualMetric metric, const FeatureNoise& noise,
                                   double chi2 = 5.991);

struct KeyframeCullingOptions {
  double redundancy = 0.9;  ///< share of points seen elsewhere that makes a keyframe redundant
  int min_observers = 3;    ///< other keyframes that must see such a point
};

/// ORB-SLAM's keyframe culling among `candidates`: a keyframe whose points are, for at least
/// `redundancy` of them, observed by `min_observers` other keyframes at the same or a finer
/// level (one level of slack) is removed. A map's first keyframe (the root of its spanning
/// tree: no parent) and the ends of loop edges are never removed.
/// Returns the removed ids, with those of a removed base's partner keyframes.
std::vector<KeyFrameId> cull_redundant_keyframes(Map& map,
                                                 const std::vector<KeyFrameId>& candidates,
                                                 const KeyframeCullingOptions& options = {});

}  // namespace cubemap_slam
