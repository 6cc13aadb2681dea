#pragma once

#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"

namespace cubemap_slam {

struct DescriptorMatchOptions {
  int max_descriptor_distance = 50;  ///< ORB-SLAM's TH_LOW
  double ratio = 0.7;                ///< best / second best (ORB-SLAM's 0.7 for this search)
  bool check_orientation = true;     ///< rotation consistency among matches on one face
};

/// Matches the frame's free keypoints to the map points of keyframe `kf` by descriptor alone
/// (no pose needed: the fallback when the motion model fails, after ORB-SLAM's
/// TrackReferenceKeyFrame; brute force where ORB-SLAM uses its vocabulary), and writes the
/// matched points into frame.points. Returns the number of matches.
size_t match_frame_to_keyframe(Frame& frame, const KeyFrame& kf,
                               const DescriptorMatchOptions& options = {});

}  // namespace cubemap_slam
