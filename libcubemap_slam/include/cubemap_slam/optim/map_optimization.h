#pragma once

#include <vector>

#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/optim/pose_optimization.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

/// Pixel noise model of the features: sigma = sigma_px * level_scale_factor^level.
struct FeatureNoise {
  double sigma_px = 1.0;
  double level_scale_factor = 1.2;
  double sigma(int level) const;
};

/// The observation of a keypoint of `features` on its face, for the cost functions.
FaceObservation face_observation(const Rig& rig, const FrameFeatures& features, size_t keypoint,
                                 const FeatureNoise& noise);

/// Optimises frame.cam_from_world (which must be set: the initial guess) against the map
/// points it is matched to, and those its partner cameras are matched to
/// (frame.partner_points, partner k at partner_from_cam[k - 1] from the frame's camera);
/// matches that end as outliers are cut (set to kNoMapPoint). Returns the result of
/// optimize_pose (its inliers counted over every camera); the map is only read.
PoseOptimizationResult optimize_frame_pose(
    Frame& frame, const Map& map, const Rig& rig, const FeatureNoise& noise,
    const PoseOptimizationOptions& options = {},
    const std::vector<cubemap::Rigid3d>& partner_from_cam = {});

/// A bundle problem read from the map, with the ids of its poses and points.
struct MapBundle {
  BundleProblem problem;
  std::vector<KeyFrameId> keyframes;  ///< per pose
  std::vector<MapPointId> points;     ///< per point
  /// Stereo partners whose measurements went on their base's pose (KeyFrame::rig_base): the
  /// partner, the base's pose index, and where the partner sits from it.
  struct AttachedPartner {
    KeyFrameId partner = 0;
    int pose = 0;
    cubemap::Rigid3d cam_from_base;
  };
  std::vector<AttachedPartner> partners;
};

/// The keyframes in `fixed` and `free` (those still in the map), every point a free keyframe
/// observes, and their observations in any of these keyframes: a snapshot, read under the
/// map's lock call by call. A stereo partner's measurements go on its base's pose when the
/// base is among them (MapBundle::partners), else the partner holds.
MapBundle read_map_bundle(const Map& map, const Rig& rig, const std::vector<KeyFrameId>& free,
                          const std::vector<KeyFrameId>& fixed, const FeatureNoise& noise);

/// Bundle adjustment over the map: the keyframes in `free` move, those in `fixed` hold, every
/// point observed by a free keyframe moves (observations in other keyframes are left out).
/// Reads a snapshot, runs without holding the map's lock, writes poses and points back.
BundleResult bundle_adjust_map(Map& map, const Rig& rig, const std::vector<KeyFrameId>& free,
                               const std::vector<KeyFrameId>& fixed, const FeatureNoise& noise,
                               const BundleOptions& options = {});

}  // namespace cubemap_slam
