// The rig's own initialization (non-central relative pose) on rendered frames of two
// back-to-back fisheyes that only turn: the motion, and the depths against the scene's ray
// casts.
#include "cubemap_slam/init/rig_initializer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "cubemap_slam/settings.h"
#include "cubemap_slam/synth/builtin_rigs.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

/// Every camera of a rig rendered at one body pose, extracted on camera 0's faces.
RigFrameFeatures render_rig_frame(const synth::Scenario& scenario, const cubemap::CameraRig& rig,
                                  const Rig& faces, const cubemap::Rigid3d& world_from_body,
                                  double time, uint64_t seed) {
  RigFrameFeatures cameras;
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const cubemap::Rigid3d world_from_cam =
        world_from_body * rig.cameras[c].cam_from_body.inverse();
    const cv::Mat fisheye =
        synth::FisheyeRenderer(rig.cameras[c].camera)
            .render(
                *scenario.scene, [&](double) { return world_from_cam; }, time, 1.0f, seed + c);
    RigImages images;
    faces.render(fisheye, images);
    cameras.push_back(std::make_shared<FrameFeatures>(OrbExtractor(faces).extract(images)));
  }
  return cameras;
}

struct SpinOutcome {
  RigTwoViewInitialization init;
  double rotation_error_deg = 0.0;
  double translation_error_m = 0.0;
  double median_depth_ratio = 0.0;  ///< estimated / true distance from camera 0 in frame 1
  size_t checked = 0;
};

/// The dual 360 rig in the room turned by `degrees` about the vertical through `pivot_in_body`.
SpinOutcome spin(double degrees, const Eigen::Vector3d& pivot_in_body, double time = 2.0,
                 const RigInitializerOptions& options = {}) {
  const synth::Scenario scenario = synth::make_scenario(synth::ScenarioKind::kRoom, 3, false);
  const cubemap::CameraRig rig = *synth::builtin_rig("dual360");
  const Rig faces =
      Rig::cube(rig.cameras[0].camera, face_size_for_camera(rig.cameras[0].camera), 32);
  const cubemap::Rigid3d world_from_body1 = scenario.path->world_from_cam(time);
  const Eigen::Vector3d pivot = world_from_body1 * pivot_in_body;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(degrees * kDegToRad, Eigen::Vector3d::UnitZ()));
  const cubemap::Rigid3d world_from_body2(turn * world_from_body1.rotation,
                                          pivot + turn * (world_from_body1.translation - pivot));
  const RigFrameFeatures f1 = render_rig_frame(scenario, rig, faces, world_from_body1, time, 11);
  const RigFrameFeatures f2 = render_rig_frame(scenario, rig, faces, world_from_body2, time, 21);
  std::vector<cubemap::Rigid3d> cam_from_body;
  for (size_t c = 0; c < rig.cameras.size(); ++c) cam_from_body.push_back(rig.cam_from_cam(c, 0));

  // The prediction a stream gives: the last attempt's rotation, a frame (3 degrees) behind.
  const cubemap::Rigid3d truth = world_from_body2.inverse() * world_from_body1;
  const Eigen::Quaterniond prior = truth.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                        3.0 * kDegToRad, Eigen::Vector3d::UnitY()));
  SpinOutcome out;
  out.init = initialize_rig_two_view(faces, cam_from_body, f1, f2, prior, options);
  if (!out.init.success) return out;
  const cubemap::Rigid3d& estimate = out.init.body2_from_body1;
  out.rotation_error_deg = estimate.rotation.angularDistance(truth.rotation) / kDegToRad;
  out.translation_error_m = (estimate.translation - truth.translation).norm();
  const synth::Scene::Snapshot snapshot =
      scenario.scene->snapshot(time, world_from_body1.translation);
  std::vector<double> ratios;
  for (const RigInitialPoint& p : out.init.points) {
    const Eigen::Vector3d ray = (world_from_body1.rotation * p.position).normalized();
    int hint = -1;
    synth::RayHit hit;
    if (!snapshot.cast(ray, 1e-3, &hint, &hit)) continue;
    ratios.push_back(p.position.norm() / hit.distance);
  }
  out.checked = ratios.size();
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    out.median_depth_ratio = ratios[ratios.size() / 2];
  }
  return out;
}

void record(const char* name, const SpinOutcome& o) {
  ::testing::Test::RecordProperty(std::string(name) + "_points",
                                  std::to_string(o.init.points.size()));
  ::testing::Test::RecordProperty(std::string(name) + "_depth_ratio",
                                  std::to_string(o.median_depth_ratio));
}

// Turning about camera 0's centre: camera 0 sees no parallax at all; the map's depths come
// from the other camera, 3 cm away, alone or paired with camera 0.
TEST(RigInitializer, ABackToBackRigTurningAboutCameraZeroStartsAMetricMap) {
  const SpinOutcome o = spin(90.0, Eigen::Vector3d::Zero());
  record("about_camera0", o);
  ASSERT_TRUE(o.init.success) << o.init.reason;
  // Measured: 668 points, 363 of them seen by both cameras; rotation 0.032 deg, translation
  // 0.0 mm (true: 0); median depth ratio 0.957 over 668 (p25 0.84, p75 1.06: 3 cm of baseline
  // at 1-4 m).
  EXPECT_GE(o.init.points.size(), 223u);
  EXPECT_GE(o.init.cross_camera_points, 121u);
  EXPECT_LT(o.rotation_error_deg, 0.1);
  EXPECT_LT(o.translation_error_m, 0.003);
  EXPECT_NEAR(o.median_depth_ratio, 1.0, 0.13);
  EXPECT_GE(o.checked, 223u);
}

// Turning about the rig's middle: both cameras move 1.5 cm.
TEST(RigInitializer, ABackToBackRigTurningAboutItsMiddleStartsAMetricMap) {
  const SpinOutcome o = spin(90.0, Eigen::Vector3d(0, 0, -0.015));
  record("about_middle", o);
  ASSERT_TRUE(o.init.success) << o.init.reason;
  // Measured: 522 points, 254 seen by both cameras; rotation 0.022 deg, translation 0.5 mm
  // (true: 2.1 cm); median depth ratio 0.867 over 522.
  EXPECT_GE(o.init.points.size(), 174u);
  EXPECT_GE(o.init.cross_camera_points, 85u);
  EXPECT_LT(o.rotation_error_deg, 0.066);
  EXPECT_LT(o.translation_error_m, 0.0015);
  EXPECT_NEAR(o.median_depth_ratio, 1.0, 0.4);
}

// A small turn shows too little across the cameras: a reason, no map.
TEST(RigInitializer, ASmallTurnIsRefusedWithAReason) {
  const SpinOutcome o = spin(20.0, Eigen::Vector3d::Zero());
  EXPECT_FALSE(o.init.success);
  // Measured: 16 points seen by camera 0 and the other camera (60 needed).
  EXPECT_NE(o.init.reason.find("seen by camera 0 and another camera"), std::string::npos)
      << o.init.reason;
  EXPECT_TRUE(o.init.points.empty());
  EXPECT_TRUE(o.init.rotation.has_value());  // the stream's next prediction
}

TEST(RigInitializer, BadInputsFailCleanly) {
  const cubemap::CameraRig rig = *synth::builtin_rig("dual360");
  const Rig faces = Rig::cube(rig.cameras[0].camera, 128, 8);
  const auto empty = std::make_shared<const FrameFeatures>();
  const std::vector<cubemap::Rigid3d> two = {cubemap::Rigid3d(), rig.cam_from_cam(1, 0)};
  const Eigen::Quaterniond none = Eigen::Quaterniond::Identity();
  EXPECT_FALSE(
      initialize_rig_two_view(faces, {cubemap::Rigid3d()}, {empty}, {empty}, none).success);
  EXPECT_FALSE(initialize_rig_two_view(faces, two, {empty, empty}, {nullptr, empty}, none).success);
  const RigTwoViewInitialization few =
      initialize_rig_two_view(faces, two, {empty, empty}, {empty, empty}, none);
  EXPECT_FALSE(few.success);
  EXPECT_NE(few.reason.find("rig matches"), std::string::npos) << few.reason;
  RigInitializerOptions bad;
  bad.min_points = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cubemap_slam
