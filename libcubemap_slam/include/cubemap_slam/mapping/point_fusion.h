#pragma once

#include <vector>

#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct FusionOptions {
  double radius_px = 3.0;            ///< search window at level 0, grows with the level
  int max_descriptor_distance = 50;  ///< ORB-SLAM's TH_LOW
  double reprojection_chi2 = 5.991;  ///< on the measured face (2 dof)
  int num_levels = 8;                ///< of the ORB pyramid
};

/// Projects each point into keyframe `target` (ORB-SLAM's Fuse): where a keypoint near the
/// projection matches it by descriptor and reprojection error, the point gains that
/// observation, or, when the keypoint already has a point, the two are merged into the one
/// with more observations (Map::fuse_observation). Returns the number of observations added
/// or points merged.
size_t fuse_points_into(Map& map, const Rig& rig, KeyFrameId target,
                        const std::vector<MapPointId>& points, const FeatureNoise& noise,
                        const FusionOptions& options = {});

/// Fusion both ways between a new keyframe and its neighbours: its points into each
/// neighbour, and the neighbours' points into it. Returns the total of fuse_points_into.
size_t fuse_with_neighbours(Map& map, const Rig& rig, KeyFrameId kf,
                            const std::vector<KeyFrameId>& neighbours, const FeatureNoise& noise,
                            const FusionOptions& options = {});

}  // namespace cubemap_slam
