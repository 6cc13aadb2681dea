#pragma once

#include <Eigen/Core>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/inlier_metrics.h"
#include "cubemap/rigid3.h"
#include "cubemap_slam/features/orb_extractor.h"

namespace cubemap_slam {

struct StereoMatchOptions {
  /// ORB-SLAM's bound for stereo matches: (TH_HIGH + TH_LOW) / 2.
  int max_descriptor_distance = 75;
  /// The best candidate's distance below ratio * the second's (repeated texture).
  double ratio = 0.9;
  int max_level_difference = 1;
  /// The epipolar test (the paper's sin-theta, on each keypoint's own face).
  cubemap::InlierThreshold epipolar;
  /// The triangulated point's reprojection on both faces: chi2 (2 degrees of freedom) times
  /// the level's sigma squared.
  double reprojection_chi2 = 5.991;
  /// Rays closer than this give too little depth to keep (1 degree: 5.7 m at 10 cm). Lower
  /// bounds keep far points whose noise biases the depths low: the median triangulated / true
  /// depth over 15 rendered stereo frames (room, street, block, courtyard, small block; three
  /// times each) is 0.991-1.002 in the room at any of these bounds, outdoors 0.94-0.976 at 0.25,
  /// 0.963-0.993 at 1, 0.974-0.998 at 2 (with 2-4x fewer matches).
  double min_parallax_degrees = 1.0;
  void validate() const;
};

/// A keypoint of camera 0 and one of camera 1 seen at the same instant, and the point they
/// triangulate to in camera 0's frame (metric: the rig's unit).
struct StereoMatch {
  size_t keypoint0 = 0;
  size_t keypoint1 = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< camera 0's frame
  double parallax = 0.0;                            ///< radians
};

/// Matches two cameras of a rig seen at the same instant (a stereo pair, or two fisheyes whose
/// fields of view overlap) along their known epipolar geometry: for each keypoint of camera 0,
/// camera 1's keypoints on its epipolar curve (sin-theta) at a nearby pyramid level, the
/// nearest descriptor when it passes the distance bound and the ratio test and camera 1's
/// keypoint picks it back; then triangulated with the known baseline, kept when in front of
/// both, with enough parallax and reprojecting on both faces. Both cameras' features must be
/// measured on `faces0` / `faces1` (their rigs' faces).
std::vector<StereoMatch> match_stereo(const FrameFeatures& features0,
                                      const cubemap::FaceViews& faces0,
                                      const FrameFeatures& features1,
                                      const cubemap::FaceViews& faces1,
                                      const cubemap::Rigid3d& cam1_from_cam0,
                                      const StereoMatchOptions& options = {});

}  // namespace cubemap_slam
