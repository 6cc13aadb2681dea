#include "cubemap/triangulation.h"

#include <gtest/gtest.h>

#include <random>

namespace cubemap {
namespace {

TEST(Triangulation, KnownPointsOnDifferentFacesInTheTwoViews) {
  const FaceViews faces = cube_face_views(CubeGeometry(650));
  // View 2 turned 60 degrees about y and moved: many points change face between the views.
  const Rigid3d cam2_from_cam1(
      Eigen::Quaterniond(Eigen::AngleAxisd(1.05, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(0.4, 0.05, -0.3));
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  int changed_face = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d point = 4.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d in_cam2 = cam2_from_cam1 * point;
    const BearingCorrespondence c{measure_on_cube(point), measure_on_cube(in_cam2)};
    changed_face += c.view1.face != c.view2.face;
    for (TriangulationMethod method :
         {TriangulationMethod::kLinear, TriangulationMethod::kMidpoint}) {
      const TwoViewTriangulation t = triangulate_two_view(cam2_from_cam1, c, faces, method);
      if (t.parallax < 0.01) continue;  // nearly on the baseline
      EXPECT_LT((t.point - point).norm(), 1e-6 * point.norm());
      EXPECT_TRUE(t.in_front());
      EXPECT_NEAR(t.depth1, point.norm(), 1e-6 * point.norm());
      EXPECT_LT(t.reprojection_error1_px, 1e-6);
      EXPECT_LT(t.reprojection_error2_px, 1e-6);
      const Eigen::Vector3d c2 = cam2_from_cam1.inverse().translation;
      EXPECT_NEAR(t.parallax, angle_between(point, point - c2), 1e-9);
    }
  }
  EXPECT_GT(changed_face, 50);
}

TEST(Triangulation, ReportsPointsBehindAndReprojectionErrors) {
  const FaceViews faces = cube_face_views(CubeGeometry(650));
  const Rigid3d cam2_from_cam1(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-1, 0, 0));
  // Rays that diverge: they meet behind both cameras.
  const BearingCorrespondence diverging{measure_on_cube(Eigen::Vector3d(-0.1, 0, 1)),
                                        measure_on_cube(Eigen::Vector3d(0.1, 0, 1))};
  EXPECT_FALSE(triangulate_two_view(cam2_from_cam1, diverging, faces).in_front());
  // A point 5 m ahead with view 2's measurement 2 px off on its face, across the epipolar
  // line (the baseline runs along x, the epipolar lines near the centre too).
  const Eigen::Vector3d point(0.3, 0.0, 5.0);
  CubeGeometry cube(650);
  FacePoint fp = cube.to_face(cam2_from_cam1 * point);
  fp.pixel.y() += 2.0;
  const BearingCorrespondence noisy{measure_on_cube(point), measure_on_cube(cube.to_bearing(fp))};
  const TwoViewTriangulation t = triangulate_two_view(cam2_from_cam1, noisy, faces);
  EXPECT_TRUE(t.in_front());
  EXPECT_NEAR(t.reprojection_error1_px + t.reprojection_error2_px, 2.0, 0.1);
}

TEST(Triangulation, MultiView) {
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  const Eigen::Vector3d point(1.0, -0.5, 6.0);
  std::vector<PointObservation> views;
  for (int i = 0; i < 5; ++i) {
    const Rigid3d cam_from_world(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * normal(rng), Eigen::Vector3d::UnitY())),
        Eigen::Vector3d(0.5 * normal(rng), 0.1 * normal(rng), 0.2 * normal(rng)));
    views.push_back({cam_from_world, (cam_from_world * point).normalized()});
  }
  const auto estimate = triangulate_multiview(views);
  ASSERT_TRUE(estimate);
  EXPECT_LT((*estimate - point).norm(), 1e-8);
  EXPECT_FALSE(triangulate_multiview({views[0]}));
  // Two views at the same centre: no depth information.
  std::vector<PointObservation> same_centre = {views[0], views[0]};
  EXPECT_FALSE(triangulate_multiview(same_centre));
  // Behind a view.
  std::vector<PointObservation> flipped = views;
  flipped[1].bearing = -flipped[1].bearing;
  flipped[2].bearing = -flipped[2].bearing;
  flipped[3].bearing = -flipped[3].bearing;
  EXPECT_FALSE(triangulate_multiview(flipped));
}

}  // namespace
}  // namespace cubemap
