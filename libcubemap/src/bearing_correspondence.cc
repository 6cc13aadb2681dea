#include "cubemap/bearing_correspondence.h"

namespace cubemap {

FaceViews cube_face_views(const CubeGeometry& geometry) {
  FaceViews views;
  for (CubeFace face : kAllCubeFaces) views.push_back(geometry.face_view(face));
  return views;
}

BearingMeasurement measure_on_cube(const Eigen::Vector3d& bearing, int level) {
  return BearingMeasurement{bearing.normalized(), index_of(face_of_bearing(bearing)), level};
}

}  // namespace cubemap
