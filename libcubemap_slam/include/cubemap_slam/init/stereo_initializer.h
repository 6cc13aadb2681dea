#pragma once

#include <cstddef>

#include "cubemap_slam/features/stereo_matching.h"
#include "cubemap_slam/init/two_view_initializer.h"

namespace cubemap_slam {

/// How a partner camera of the rig (a stereo partner, or any camera whose field of view
/// overlaps the tracked one's) is matched, starts a map and joins keyframes.
struct StereoInitializerOptions {
  StereoMatchOptions matching;
  /// Fewer stereo points than this: no map from this frame (ORB-SLAM's stereo initialization
  /// asks for 500 keypoints with depth; our rendered stereo frames give 260-1000 matches).
  size_t min_points = 100;
  /// A keyframe gets a partner's keyframe when the partner sees this many of its local map's
  /// points.
  size_t min_keyframe_points = 20;
};

/// The initial map of one stereo frame, as a two-view initialization with frame 2 the partner
/// camera at the same instant: frame 1 (the tracked camera) is the world, the partner at
/// partner_from_cam (x_partner = partner_from_cam * x_cam), and the points triangulated with the
/// known baseline, so the map is metric from the first frame (no scale normalisation, no wait for
/// parallax from motion). Failure is a reason: too few stereo points.
TwoViewInitialization initialize_stereo(const FrameFeatures& cam, const cubemap::FaceViews& faces,
                                        const FrameFeatures& partner,
                                        const cubemap::FaceViews& partner_faces,
                                        const cubemap::Rigid3d& partner_from_cam,
                                        const StereoInitializerOptions& options);

}  // namespace cubemap_slam
