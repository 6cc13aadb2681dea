#pragma once

#include <Eigen/Core>
#include <vector>

#include "cubemap/cube_face.h"
#include "cubemap/virtual_pinhole.h"

namespace cubemap {

/// The virtual pinhole views in which features are measured, indexed by the `face` of a
/// measurement: the cube's faces (cube_face_views) or a single rectified view.
using FaceViews = std::vector<VirtualPinhole>;

/// The six cube faces of W x W (no margin), indexed by index_of(CubeFace).
FaceViews cube_face_views(const CubeGeometry& geometry);

/// A feature measured on a face: its unit bearing in the camera frame, the face (an index
/// into FaceViews) and the pyramid level it was detected at.
struct BearingMeasurement {
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();
  int face = 0;
  int level = 0;
};

/// The same scene point measured in view 1 and in view 2.
struct BearingCorrespondence {
  BearingMeasurement view1;
  BearingMeasurement view2;
};

/// A measurement of `bearing` on the cube face it falls on.
BearingMeasurement measure_on_cube(const Eigen::Vector3d& bearing, int level = 0);

}  // namespace cubemap
