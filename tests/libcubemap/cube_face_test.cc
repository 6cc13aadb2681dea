#include "cubemap/cube_face.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace cubemap {
namespace {

TEST(CubeFace, RotationsAreProperAndPointAlongTheirAxes) {
  const std::array<Eigen::Vector3d, 6> axes = {
      Eigen::Vector3d(0, 0, 1),  Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0),
      Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, -1)};
  for (CubeFace face : kAllCubeFaces) {
    const Eigen::Matrix3d& r = face_from_cam(face);
    EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
    // The face's axis (its z) is the camera direction it looks along.
    EXPECT_LT((r.transpose() * Eigen::Vector3d::UnitZ() - axes[index_of(face)]).norm(), 1e-15);
    EXPECT_EQ(face_of_bearing(axes[index_of(face)]), face);
    EXPECT_EQ(face_from_name(face_name(face)), face);
  }
  EXPECT_FALSE(face_from_name("sideways"));
}

TEST(CubeFace, FacesFollowFieldOfView) {
  constexpr double kDeg = M_PI / 180.0;
  EXPECT_EQ(faces_for_field_of_view(40 * kDeg).size(), 1u);
  EXPECT_EQ(faces_for_field_of_view(95 * kDeg).size(), 5u);   // a 190-degree fisheye
  EXPECT_EQ(faces_for_field_of_view(130 * kDeg).size(), 5u);  // 260 degrees
  EXPECT_EQ(faces_for_field_of_view(140 * kDeg).size(), 6u);  // past 270 degrees
}

TEST(CubeGeometry, IntrinsicsOfNinetyDegreeFaces) {
  const CubeGeometry cube(650, 8);
  EXPECT_DOUBLE_EQ(cube.focal(), 325.0);
  EXPECT_DOUBLE_EQ(cube.K()(0, 2), 325.0);
  EXPECT_EQ(cube.padded_size(), 666);
  EXPECT_DOUBLE_EQ(cube.padded_face_view(CubeFace::kTop).principal_point.x(), 333.0);
  // The 45-degree ray lands on the face's edge.
  Eigen::Vector2d pixel;
  ASSERT_TRUE(cube.to_face_pixel(Eigen::Vector3d(1, 0, 1), CubeFace::kFront, &pixel));
  EXPECT_NEAR(pixel.x(), 650.0, 1e-12);
  EXPECT_THROW(CubeGeometry(0), std::invalid_argument);
  EXPECT_THROW(CubeGeometry(100, 60), std::invalid_argument);
}

TEST(CubeGeometry, BearingFaceRoundTrip) {
  const CubeGeometry cube(650);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d bearing =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const FacePoint point = cube.to_face(bearing);
    EXPECT_GE(point.pixel.x(), 0.0);
    EXPECT_LE(point.pixel.x(), 650.0);
    EXPECT_GE(point.pixel.y(), 0.0);
    EXPECT_LE(point.pixel.y(), 650.0);
    EXPECT_LT((cube.to_bearing(point) - bearing).norm(), 1e-12);
  }
}

// Adjacent faces share their edges: the same ray lies on both, at the matching places the
// cross layout puts side by side.
TEST(CubeGeometry, AdjacentFacesShareEdges) {
  const CubeGeometry cube(100);
  const double w = 100.0;
  struct Seam {
    CubeFace a;
    CubeFace b;
    // Pixel on a's edge and on b's edge for parameter s in [0, w].
    std::function<Eigen::Vector2d(double)> on_a, on_b;
  };
  const std::vector<Seam> seams = {
      {CubeFace::kFront, CubeFace::kRight, [&](double s) { return Eigen::Vector2d(w, s); },
       [&](double s) { return Eigen::Vector2d(0, s); }},
      {CubeFace::kLeft, CubeFace::kFront, [&](double s) { return Eigen::Vector2d(w, s); },
       [&](double s) { return Eigen::Vector2d(0, s); }},
      {CubeFace::kRight, CubeFace::kBack, [&](double s) { return Eigen::Vector2d(w, s); },
       [&](double s) { return Eigen::Vector2d(0, s); }},
      {CubeFace::kBack, CubeFace::kLeft, [&](double s) { return Eigen::Vector2d(w, s); },
       [&](double s) { return Eigen::Vector2d(0, s); }},
      {CubeFace::kTop, CubeFace::kFront, [&](double s) { return Eigen::Vector2d(s, w); },
       [&](double s) { return Eigen::Vector2d(s, 0); }},
      {CubeFace::kFront, CubeFace::kBottom, [&](double s) { return Eigen::Vector2d(s, w); },
       [&](double s) { return Eigen::Vector2d(s, 0); }},
  };
  for (const Seam& seam : seams) {
    for (double s = 0; s <= w; s += 12.5) {
      const Eigen::Vector3d ra = cube.to_bearing({seam.a, seam.on_a(s)});
      const Eigen::Vector3d rb = cube.to_bearing({seam.b, seam.on_b(s)});
      EXPECT_LT((ra - rb).norm(), 1e-12)
          << face_name(seam.a) << "/" << face_name(seam.b) << " at " << s;
    }
  }
}

TEST(VirtualPinhole, CenteredViewOfTheRectifiedBaseline) {
  // The paper's ORB-Rect: 100 degrees with the focal length of 650-px faces: 775 x 775.
  const VirtualPinhole view = VirtualPinhole::centered(100.0, 325.0);
  EXPECT_EQ(view.width, 775);
  EXPECT_EQ(view.height, 775);
  const Eigen::Vector3d edge = view.unproject(Eigen::Vector2d(0.0, 387.5));
  EXPECT_NEAR(std::atan2(-edge.x(), edge.z()) * 180.0 / M_PI, 50.0, 0.05);
  Eigen::Vector2d pixel;
  EXPECT_FALSE(view.project(Eigen::Vector3d(0, 0, -1), &pixel));
}

}  // namespace
}  // namespace cubemap
