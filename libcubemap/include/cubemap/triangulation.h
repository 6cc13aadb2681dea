#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/rigid3.h"

namespace cubemap {

enum class TriangulationMethod {
  kLinear,    ///< DLT on bearings: [b1]x X = 0, [b2]x (R X + t) = 0, solved by SVD
  kMidpoint,  ///< midpoint of the shortest segment between the two rays
};

/// A point triangulated from two views, with what callers need to accept or reject it.
struct TwoViewTriangulation {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< in the frame of view 1
  double depth1 = 0.0;    ///< distance along view 1's bearing (negative: behind)
  double depth2 = 0.0;    ///< distance along view 2's bearing
  double parallax = 0.0;  ///< angle between the two rays at the point, radians
  /// Pixel distance on each measured face between the measurement and the point's
  /// projection; infinite where the point does not project onto that face's half space.
  double reprojection_error1_px = 0.0;
  double reprojection_error2_px = 0.0;
  bool in_front() const { return depth1 > 0.0 && depth2 > 0.0; }
};

/// Triangulates one correspondence for a known relative pose. `faces` holds the views the
/// measurements' `face` indices refer to (e.g. cube_face_views).
TwoViewTriangulation triangulate_two_view(
    const Rigid3d& cam2_from_cam1, const BearingCorrespondence& correspondence,
    const FaceViews& faces, TriangulationMethod method = TriangulationMethod::kMidpoint);

/// One view of a point for multi-view triangulation.
struct PointObservation {
  Rigid3d cam_from_world;
  Eigen::Vector3d bearing;  ///< unit, in that camera's frame
};

/// Linear multi-view triangulation on bearings: the world point minimising the sum of
/// squared distances to the rays (sum_i |(I - b_i b_i^T)(R_i X + t_i)|^2). Empty with fewer
/// than two observations, for (near) parallel rays, or when the point lies behind a view.
std::optional<Eigen::Vector3d> triangulate_multiview(const std::vector<PointObservation>& views);

}  // namespace cubemap
