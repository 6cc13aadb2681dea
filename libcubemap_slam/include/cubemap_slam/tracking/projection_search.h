#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct ProjectionSearchOptions {
  double radius_px = 15.0;  ///< search window at level 0, face pixels; grows with the level
  double level_scale_factor = 1.2;
  int max_descriptor_distance = 100;  ///< ORB-SLAM's TH_HIGH for tracking
  double ratio = 0.9;                 ///< best / second-best distance
  int level_tolerance = 1;            ///< levels around the level predicted from the distance
  int num_levels = 8;                 ///< of the ORB pyramid
};

/// Descriptors of candidate points as an earlier frame saw them (the last tracked frame's
/// keypoints), by point: appearance changes less between consecutive frames than between a
/// point's keyframes, so a point is matched by the nearer of the two descriptors.
using SeenDescriptors = std::unordered_map<MapPointId, const uint8_t*>;

/// Matches map points to the frame's keypoints by projection: each point is projected with
/// `cam_from_world` to a bearing, searched by bearing on the faces around it (across seams),
/// and matched by descriptor. Only keypoints without a match yet are used; each keypoint
/// takes at most one point; candidates the frame already holds are skipped. Returns the
/// number of new matches (written into frame.points); `in_view`, when given, receives the
/// candidates that project into an active face (for the map's tracking counts).
size_t search_by_projection(Frame& frame, const cubemap::Rigid3d& cam_from_world, const Map& map,
                            const std::vector<MapPointId>& candidates, const Rig& rig,
                            const ProjectionSearchOptions& options = {},
                            std::vector<MapPointId>* in_view = nullptr,
                            const SeenDescriptors* seen = nullptr);

/// The frame's partner cameras (partner k at partner_from_cam[k - 1] from camera 0) searched
/// for `candidates` from camera 0's pose frame.cam_from_world, which must be set: their
/// matches go to frame.partner_points (one list per partner, empty where its frame is
/// missing), their candidates in view to `in_view`.
void search_partners_by_projection(Frame& frame,
                                   const std::vector<cubemap::Rigid3d>& partner_from_cam,
                                   const Map& map, const std::vector<MapPointId>& candidates,
                                   const Rig& rig, const ProjectionSearchOptions& options = {},
                                   std::vector<MapPointId>* in_view = nullptr);

}  // namespace cubemap_slam
