#pragma once

#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/rigid3.h"

namespace cubemap_test {

/// Synthetic two-view data for a central camera with a field-of-view cone (any face mix).
struct TwoViewScene {
  cubemap::Rigid3d cam2_from_cam1;
  std::vector<cubemap::BearingCorrespondence> correspondences;
  std::vector<Eigen::Vector3d> points;  ///< in view 1's frame (outliers: the true point anyway)
  std::vector<char> is_inlier;          ///< false where view 2's measurement was replaced
};

struct TwoViewSceneOptions {
  int num_points = 500;
  double outlier_ratio = 0.3;
  double noise_px = 1.0;  ///< Gaussian noise on the measured cube face
  int face_size = 650;
  double max_angle_deg = 95.0;  ///< field-of-view half angle of both views
  double min_depth = 2.0, max_depth = 10.0;
  unsigned seed = 1;
};

/// Points in random directions of view 1 (inside its cone, and inside view 2's), measured on
/// the cube faces they fall on with pixel noise; outliers get a random bearing in view 2.
TwoViewScene make_two_view_scene(const cubemap::Rigid3d& cam2_from_cam1,
                                 const TwoViewSceneOptions& options = {});

}  // namespace cubemap_test
