#pragma once

#include <string>
#include <vector>

#include "cubemap/essential_estimation.h"
#include "cubemap/inlier_metrics.h"
#include "cubemap/pose_recovery.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct InitializerOptions {
  double search_radius_fraction = 0.15;  ///< match window, as a fraction of the face size
  int max_descriptor_distance = 50;      ///< ORB-SLAM's TH_LOW
  double ratio = 0.9;                    ///< best / second-best distance
  size_t min_matches = 100;
  size_t min_points = 60;           ///< triangulated points after BA
  double sigma_px = 1.0;            ///< feature noise at level 0
  double level_scale_factor = 1.2;  ///< sigma grows by this per pyramid level
  cubemap::InlierMetricKind metric = cubemap::InlierMetricKind::kSinTheta;  ///< of E-RANSAC
  cubemap::EssentialRansacOptions ransac;
  cubemap::PoseRecoveryOptions recovery;
  BundleOptions bundle;
  /// Less strict than ORB-SLAM's pinhole checks: 180+ degrees of view put many inliers near
  /// the two epipoles, where parallax is small and cheirality noisy, so a median parallax of
  /// 0.75 degrees and 75 % of the inliers triangulating well suffice.
  InitializerOptions() {
    recovery.min_parallax_deg = 0.75;
    recovery.min_triangulated_ratio = 0.75;
  }
  void validate() const;
};

/// A match of keypoint index1 of frame 1 with index2 of frame 2.
struct TwoViewMatch {
  size_t index1 = 0, index2 = 0;
};

/// The initial map: frame 1 is the world (identity pose), frame 2 at cam2_from_world, scale
/// normalised so that the median depth of the points in frame 1 is 1.
struct TwoViewInitialization {
  bool success = false;
  std::string reason;  ///< why it failed (empty on success)
  cubemap::Rigid3d cam2_from_world;
  std::vector<TwoViewMatch> matches;    ///< the matches that became points
  std::vector<Eigen::Vector3d> points;  ///< one per entry of matches
  size_t candidate_matches = 0;
  cubemap::RansacStats ransac;
};

/// Descriptor matches between two frames, each keypoint of frame 1 searched by bearing in
/// frame 2 (across faces) within the window, same pyramid level, with a ratio test, one match
/// per keypoint of frame 2, and ORB-SLAM's rotation check among matches on the same face.
std::vector<TwoViewMatch> match_for_initialization(const Rig& rig, const FrameFeatures& frame1,
                                                   const FrameFeatures& frame2,
                                                   const InitializerOptions& options = {});

/// Builds an initial map from two frames (the paper's section 2.2 with ORB-SLAM's checks).
/// Failure is a reason, never an exception: too few matches, no essential matrix, the pose
/// recovery's reason (too few points, ambiguous, low parallax), or too few points after BA.
TwoViewInitialization initialize_two_view(const Rig& rig, const FrameFeatures& frame1,
                                          const FrameFeatures& frame2,
                                          const InitializerOptions& options = {});

}  // namespace cubemap_slam
