#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cubemap/cube_face.h"
#include "cubemap/generalized_absolute_pose.h"
#include "cubemap/generalized_relative_pose.h"

namespace cubemap {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

Eigen::Quaterniond rotation(const Eigen::Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle));
}

/// x_frame = frame_from_world * x_world for a frame at `centre` turned by `axis_angle`.
Rigid3d frame_at(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& centre) {
  const Eigen::Quaterniond q = rotation(axis_angle);
  return Rigid3d(q, -(q * centre));
}

/// The rigs of issue #28: a stereo pair 10 cm apart (axes 3 degrees apart), three cameras
/// looking front, left and right 8 cm from the body's centre, two back-to-back cameras 3 cm
/// apart. cam_from_body of each camera.
std::vector<Rigid3d> stereo_rig() {
  return {Rigid3d(), frame_at(Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d(0.1, 0, 0))};
}
std::vector<Rigid3d> three_camera_rig() {
  return {frame_at(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.08)),
          frame_at(Eigen::Vector3d(0, -M_PI / 2, 0), Eigen::Vector3d(-0.08, 0, 0)),
          frame_at(Eigen::Vector3d(0, M_PI / 2, 0), Eigen::Vector3d(0.08, 0, 0))};
}
std::vector<Rigid3d> back_to_back_rig() {
  return {frame_at(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.015)),
          frame_at(Eigen::Vector3d(0, M_PI, 0), Eigen::Vector3d(0, 0, -0.015))};
}

/// A measurement on camera `camera`'s cube face of a point in that camera's frame, with pixel
/// noise.
BearingMeasurement measure(const RigFaceViews& faces, int camera, const Eigen::Vector3d& in_cam,
                           double noise_px, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  BearingMeasurement m = measure_on_cube(in_cam.normalized());
  m.face += camera * 6;
  const VirtualPinhole& face = faces.faces[static_cast<size_t>(m.face)];
  Eigen::Vector2d pixel;
  face.project(in_cam, &pixel);
  pixel += noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
  m.bearing = face.unproject(pixel);
  return m;
}

BearingMeasurement random_measurement(int camera, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  BearingMeasurement m =
      measure_on_cube(Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized());
  m.face += camera * 6;
  return m;
}

double rotation_error_deg(const Rigid3d& a, const Rigid3d& b) {
  return rotation_angle_between(a.rotation, b.rotation) * kRadToDeg;
}
/// Distance between the two poses' body origins in the world (metres).
double centre_error(const Rigid3d& a_from_world, const Rigid3d& b_from_world) {
  return (a_from_world.inverse().translation - b_from_world.inverse().translation).norm();
}

struct RigCase {
  const char* name;
  std::vector<Rigid3d> (*rig)();
};
const RigCase kRigs[] = {{"stereo", stereo_rig},
                         {"three_cameras", three_camera_rig},
                         {"back_to_back", back_to_back_rig}};

class GeneralizedAbsolutePose
    : public ::testing::TestWithParam<std::tuple<RigCase, GeneralizedAbsolutePoseSolver>> {};

TEST_P(GeneralizedAbsolutePose, RecoversMetricRigPosesWithNoiseAndOutliers) {
  const auto [rig_case, solver] = GetParam();
  const RigFaceViews faces =
      RigFaceViews::repeated(cube_face_views(CubeGeometry(418)), rig_case.rig());
  const int num_cameras = static_cast<int>(faces.num_cameras());
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> depth(1.0, 8.0), unit(0.0, 1.0);
  std::uniform_int_distribution<int> any_camera(0, num_cameras - 1);
  double worst_rotation = 0.0, worst_centre = 0.0;
  size_t worst_misclassified = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const Rigid3d truth = frame_at(0.8 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)),
                                   Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
    std::vector<PointBearing> data;
    std::vector<char> outlier;
    for (int i = 0; i < 300; ++i) {
      const int camera = any_camera(rng);
      const Eigen::Vector3d in_cam =
          Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * depth(rng);
      const Rigid3d cam_from_world = faces.cam_from_body[static_cast<size_t>(camera)] * truth;
      PointBearing d;
      d.point = cam_from_world.inverse() * in_cam;
      outlier.push_back(unit(rng) < 0.4);
      d.measurement = outlier.back() ? random_measurement(camera, rng)
                                     : measure(faces, camera, in_cam, 0.7, rng);
      data.push_back(d);
    }
    GeneralizedAbsolutePoseOptions options;
    options.solver = solver;
    options.ransac.seed = static_cast<uint64_t>(trial);
    const GeneralizedAbsolutePoseResult result =
        estimate_generalized_absolute_pose(data, faces, options);
    ASSERT_TRUE(result.success) << rig_case.name << " trial " << trial;
    worst_rotation = std::max(worst_rotation, rotation_error_deg(result.body_from_world, truth));
    worst_centre = std::max(worst_centre, centre_error(result.body_from_world, truth));
    size_t misclassified = 0;
    for (size_t i = 0; i < data.size(); ++i)
      misclassified += (result.inliers[i] != 0) == outlier[i];
    worst_misclassified = std::max(worst_misclassified, misclassified);
  }
  // Measured (either solver, any rig): rotation <= 0.057 deg, centre <= 3.4 mm, <= 2 of 300
  // misclassified.
  EXPECT_LT(worst_rotation, 0.17) << rig_case.name;
  EXPECT_LT(worst_centre, 0.01) << rig_case.name;
  EXPECT_LE(worst_misclassified, 6u) << rig_case.name;
}

INSTANTIATE_TEST_SUITE_P(
    Rigs, GeneralizedAbsolutePose,
    ::testing::Combine(::testing::ValuesIn(kRigs),
                       ::testing::Values(GeneralizedAbsolutePoseSolver::kGP3P,
                                         GeneralizedAbsolutePoseSolver::kGPnP)),
    [](const auto& test_info) {
      return std::string(std::get<0>(test_info.param).name) +
             (std::get<1>(test_info.param) == GeneralizedAbsolutePoseSolver::kGP3P ? "_gp3p"
                                                                                   : "_gpnp");
    });

/// Points around a rig moving by a known motion, each measured by a camera in each frame:
/// `cross_share` of them by a different camera in the second frame than in the first. The
/// bounds are 3x the measured worst of five motions (0.5 px noise, 30 % outliers); a case
/// without cross-camera correspondences leaves the translation's length open (the locally
/// central case: max_translation_m = 0, only the rotation is checked).
struct RelativeCase {
  const char* name;
  std::vector<Rigid3d> (*rig)();
  GeneralizedRelativePoseSolver solver;
  double cross_share;
  double max_rotation_deg;
  double max_translation_m;
};

class GeneralizedRelativePose : public ::testing::TestWithParam<RelativeCase> {};

TEST_P(GeneralizedRelativePose, RecoversMetricRigMotionWithNoiseAndOutliers) {
  const RelativeCase& c = GetParam();
  const RigFaceViews faces = RigFaceViews::repeated(cube_face_views(CubeGeometry(418)), c.rig());
  const auto metric = make_inlier_metric(InlierMetricKind::kSinTheta, faces.faces);
  const int num_cameras = static_cast<int>(faces.num_cameras());
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> depth(1.0, 6.0), unit(0.0, 1.0);
  std::uniform_int_distribution<int> any_camera(0, num_cameras - 1);
  double worst_rotation = 0.0, worst_translation = 0.0;
  for (int trial = 0; trial < 5; ++trial) {
    // A frame-to-frame motion: up to ~10 degrees and 30 cm.
    const Rigid3d body1_from_world;
    const Rigid3d body2_from_world =
        frame_at(0.1 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)),
                 0.2 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
    const Rigid3d truth = body2_from_world;  // body2_from_body1, body 1 at the world's origin
    std::vector<BearingCorrespondence> data;
    while (data.size() < 400) {
      const int camera1 = any_camera(rng);
      const int camera2 = unit(rng) < c.cross_share ? (camera1 + 1) % num_cameras : camera1;
      const Rigid3d cam1_from_world = faces.cam_from_body[static_cast<size_t>(camera1)];
      const Rigid3d cam2_from_world =
          faces.cam_from_body[static_cast<size_t>(camera2)] * body2_from_world;
      const Eigen::Vector3d in_cam1 =
          Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * depth(rng);
      const Eigen::Vector3d point = cam1_from_world.inverse() * in_cam1;
      const Eigen::Vector3d in_cam2 = cam2_from_world * point;
      if (in_cam2.norm() < 0.5) continue;
      BearingCorrespondence corr;
      corr.view1 = measure(faces, camera1, in_cam1, 0.5, rng);
      corr.view2 = unit(rng) < 0.3 ? random_measurement(camera2, rng)
                                   : measure(faces, camera2, in_cam2, 0.5, rng);
      data.push_back(corr);
    }
    GeneralizedRelativePoseOptions options;
    options.solver = c.solver;
    options.ransac.seed = static_cast<uint64_t>(trial);
    const GeneralizedRelativePoseResult result =
        estimate_generalized_relative_pose(data, faces, *metric, options);
    ASSERT_TRUE(result.success) << c.name << " trial " << trial;
    worst_rotation = std::max(worst_rotation, rotation_error_deg(result.body2_from_body1, truth));
    worst_translation = std::max(worst_translation,
                                 (result.body2_from_body1.translation - truth.translation).norm());
  }
  EXPECT_LT(worst_rotation, c.max_rotation_deg) << c.name;
  if (c.max_translation_m > 0.0) {
    EXPECT_LT(worst_translation, c.max_translation_m) << c.name;
  }
}

// Measured: stereo 17pt 0.050 deg / 7.6 mm, ge 0.045 deg / 4.6 mm, ge within the cameras
// 0.046 deg (translation 3.9 cm off: its length is barely seen); three cameras 17pt 0.060 deg
// / 4.6 mm, ge 0.064 deg / 3.8 mm; back to back (3 cm apart) 17pt 0.050 deg / 4.2 cm, ge
// within the cameras 0.046 deg (translation unobservable).
using Solver = GeneralizedRelativePoseSolver;
INSTANTIATE_TEST_SUITE_P(
    Rigs, GeneralizedRelativePose,
    ::testing::Values(
        RelativeCase{"stereo_17pt", stereo_rig, Solver::kSeventeenPoint, 0.5, 0.15, 0.023},
        RelativeCase{"stereo_ge", stereo_rig, Solver::kGeneralizedEigensolver, 0.5, 0.14, 0.014},
        RelativeCase{"stereo_ge_within_cameras", stereo_rig, Solver::kGeneralizedEigensolver, 0.0,
                     0.14, 0.0},
        RelativeCase{"three_cameras_17pt", three_camera_rig, Solver::kSeventeenPoint, 0.3, 0.18,
                     0.014},
        RelativeCase{"three_cameras_ge", three_camera_rig, Solver::kGeneralizedEigensolver, 0.3,
                     0.19, 0.012},
        RelativeCase{"back_to_back_17pt", back_to_back_rig, Solver::kSeventeenPoint, 0.3, 0.15,
                     0.125},
        RelativeCase{"back_to_back_ge_within_cameras", back_to_back_rig,
                     Solver::kGeneralizedEigensolver, 0.0, 0.14, 0.0}),
    [](const auto& test_info) { return std::string(test_info.param.name); });

TEST(GeneralizedPose, TooFewOrBadInputsFailCleanly) {
  const RigFaceViews faces =
      RigFaceViews::repeated(cube_face_views(CubeGeometry(100)), stereo_rig());
  const auto metric = make_inlier_metric(InlierMetricKind::kSinTheta, faces.faces);
  std::vector<BearingCorrespondence> few(16);
  EXPECT_FALSE(estimate_generalized_relative_pose(few, faces, *metric).success);
  std::vector<PointBearing> two(2);
  EXPECT_FALSE(estimate_generalized_absolute_pose(two, faces).success);
  std::vector<PointBearing> bad(3);
  bad[1].measurement.face = 12;  // two cameras of six faces: 0..11
  EXPECT_THROW(estimate_generalized_absolute_pose(bad, faces), std::out_of_range);
  const auto one_camera_metric =
      make_inlier_metric(InlierMetricKind::kSinTheta, cube_face_views(CubeGeometry(100)));
  EXPECT_THROW(estimate_generalized_relative_pose(few, faces, *one_camera_metric),
               std::invalid_argument);
  RigFaceViews mismatched = faces;
  mismatched.camera_of_face.pop_back();
  EXPECT_THROW(mismatched.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cubemap
