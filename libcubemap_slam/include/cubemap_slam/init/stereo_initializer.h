#pragma once

#include <cstddef>
#include <optional>
#include <vector>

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
  /// A monocular initialization on a rig whose partners gave too few stereo points for a map
  /// of their own is made metric when at least this many of its points have a stereo depth
  /// (metric_scale).
  size_t min_scale_points = 20;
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

/// The depth of a point of the initialization as the stereo pair at one of its frames saw it.
struct StereoDepth {
  int frame = 1;         ///< 1 or 2: the initialization's frame, as a camera of a rig
  size_t keypoint = 0;   ///< the frame's keypoint
  double depth_m = 0.0;  ///< from the frame's camera (StereoMatch::point's norm)
};

/// The factor that makes a monocular two-view initialization metric: the median over its
/// points with a stereo depth (a match of the same keypoint) of that depth over the point's
/// distance from the frame's camera; nullopt with fewer than `min_points` such points. The
/// median keeps it from the stereo matches' wrong share (15-22 % on a lafida3 rig's overlaps).
std::optional<double> metric_scale(const TwoViewInitialization& init,
                                   const std::vector<StereoDepth>& depths, size_t min_points);

/// The initialization scaled by `factor` (points and frame 2's position).
void scale_initialization(TwoViewInitialization& init, double factor);

}  // namespace cubemap_slam
