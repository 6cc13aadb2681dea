#pragma once

#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/inlier_metrics.h"
#include "cubemap/ransac.h"
#include "cubemap/rig_face_views.h"

namespace cubemap {

/// OpenGV's non-central relative-pose solvers.
enum class GeneralizedRelativePoseSolver {
  kSeventeenPoint,  ///< Li's linear seventeen-point method (OpenGV seventeenpt)
  /// Kneip's generalized eigensolver on eight correspondences (OpenGV ge), started from
  /// GeneralizedRelativePoseOptions::rotation_prior
  kGeneralizedEigensolver,
};

struct GeneralizedRelativePoseOptions {
  RansacOptions ransac;
  GeneralizedRelativePoseSolver solver = GeneralizedRelativePoseSolver::kSeventeenPoint;
  /// body2_from_body1's rotation to start the eigensolver from (frame-to-frame: identity).
  Eigen::Quaterniond rotation_prior = Eigen::Quaterniond::Identity();
  /// Ceres refinement on the inliers of the bearings' angles to their epipolar planes (in
  /// face pixels, Huber), over the 6-DoF motion.
  bool refine = true;
  void validate() const;
};

struct GeneralizedRelativePoseResult {
  bool success = false;
  Rigid3d body2_from_body1;   ///< metric: the rig's extrinsics fix the translation's length
  std::vector<char> inliers;  ///< per correspondence
  size_t num_inliers = 0;
  RansacStats stats;
};

/// The epipolar model between the two cameras a correspondence's measurements lie on, for the
/// rig moved by body2_from_body1: cam_b(2)_from_cam_a(1) with unit translation.
EpipolarModel camera_pair_model(const Rigid3d& body2_from_body1, const RigFaceViews& faces,
                                int camera1, int camera2);

/// The relative motion of a rig between two frames from bearing correspondences on any of its
/// cameras' faces (the same camera in both frames or two different ones): the non-central
/// solver inside our RANSAC (MSAC), each correspondence tested by `metric` (built on
/// faces.faces: e.g. the paper's sin-theta) on its two cameras' epipolar model, where the two
/// cameras coincide (a camera at the body's origin under pure rotation) by the rotated
/// bearings' pixel distance instead. Correspondences only within one camera make the
/// seventeen-point method degenerate (Kim and Kanade's locally central case); correspondences
/// across cameras, or the eigensolver, avoid it. Fewer correspondences than the sample, or
/// no model with `min_inliers`, give success = false.
GeneralizedRelativePoseResult estimate_generalized_relative_pose(
    const std::vector<BearingCorrespondence>& correspondences, const RigFaceViews& faces,
    const EpipolarInlierMetric& metric, const GeneralizedRelativePoseOptions& options = {},
    size_t min_inliers = 20);

}  // namespace cubemap
