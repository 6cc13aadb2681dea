#pragma once

#include <array>
#include <string>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/rigid3.h"
#include "cubemap/triangulation.h"

namespace cubemap {

/// Checks of the two-view initializer (after ORB-SLAM's ReconstructF, on bearings).
struct PoseRecoveryOptions {
  double min_parallax_deg = 1.0;        ///< median parallax of the triangulated points
  double max_reprojection_px = 4.0;     ///< on each measured face (ORB-SLAM: 2 sigma)
  double min_point_parallax_deg = 0.0;  ///< a point below this is not counted as good
  size_t min_triangulated = 50;         ///< good points of the chosen hypothesis
  double min_triangulated_ratio = 0.9;  ///< good points / inliers
  double ambiguity_ratio = 0.7;         ///< fail when second best > this x best
  double min_bearing_spread_deg = 2.0;  ///< good points must not all lie in one direction
  TriangulationMethod method = TriangulationMethod::kMidpoint;

  void validate() const;
};

enum class PoseRecoveryStatus {
  kSuccess,
  kTooFewCorrespondences,
  kTooFewTriangulated,
  kAmbiguous,
  kLowParallax,
  kDegenerate,  ///< the good points lie (nearly) in one direction
};

/// The recovered pose, its points and why it failed if it did. A point is "good" when it is
/// in front of both views along their bearings (not z > 0: rays may be more than 90 degrees
/// off the axis), reprojects within max_reprojection_px on both measured faces and has at
/// least min_point_parallax_deg.
struct PoseRecoveryResult {
  PoseRecoveryStatus status = PoseRecoveryStatus::kTooFewCorrespondences;
  std::string reason;
  Rigid3d cam2_from_cam1;               ///< |t| = 1
  std::vector<Eigen::Vector3d> points;  ///< per correspondence, in view 1's frame
  std::vector<char> good;               ///< per correspondence
  size_t num_good = 0;
  double median_parallax_deg = 0.0;
  std::array<size_t, 4> good_per_hypothesis{};
  bool success() const { return status == PoseRecoveryStatus::kSuccess; }
};

/// Chooses among the four decompositions of `essential` the one that triangulates most of
/// the `use`d correspondences well, and checks count, ambiguity and parallax.
PoseRecoveryResult recover_pose(const Eigen::Matrix3d& essential,
                                const std::vector<BearingCorrespondence>& correspondences,
                                const std::vector<char>& use, const FaceViews& faces,
                                const PoseRecoveryOptions& options = {});

}  // namespace cubemap
