#include "cubemap_slam/settings.h"

#include <gtest/gtest.h>

#include <cmath>

#include "cubemap/builtin_cameras.h"
#include "cubemap/file_format_error.h"
#include "cubemap_slam/slam_system.h"

namespace cubemap_slam {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_settings(text, "settings.yaml");
  } catch (const cubemap::FileFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(Settings, ReadsEveryKeyAndRejectsUnknownOnesAndBadValues) {
  const Settings s = parse_settings(
      "%YAML:1.0\nCube.faceSize: 480\nRig.type: rect100\nORBextractor.nFeatures: 1500\n"
      "Optimization.metric: rt\nInitializer.inlierMetric: "
      "constant-angle\nORBextractor.scaleFactor: 1.3\n",
      "settings.yaml");
  EXPECT_EQ(s.face_size, 480);
  EXPECT_EQ(s.rig, RigKind::kRectified);
  EXPECT_EQ(s.orb.num_features, 1500);
  EXPECT_EQ(s.metric, ResidualMetric::kTangent);
  EXPECT_EQ(s.inlier_metric, cubemap::InlierMetricKind::kConstantAngle);
  EXPECT_DOUBLE_EQ(s.initializer.level_scale_factor, 1.3);
  EXPECT_EQ(error_of("Cube.faceSise: 480\n"), "settings.yaml:1: unknown key 'Cube.faceSise'");
  EXPECT_EQ(error_of("\nORBextractor.nFeatures: many\n"),
            "settings.yaml:2: key 'ORBextractor.nFeatures': expected an integer, got 'many'");
  EXPECT_EQ(error_of("Rig.type: sphere\n"),
            "settings.yaml:1: key 'Rig.type': expected cube or rect100, got 'sphere'");
  EXPECT_EQ(
      error_of("Optimization.metric: r2\n"),
      "settings.yaml:1: key 'Optimization.metric': expected ru, ra1, ra2, rt or rf, got 'r2'");
  EXPECT_NE(error_of("Cube.faceSize: -3\n").find("key 'Cube.faceSize': -3 is outside"),
            std::string::npos);
  EXPECT_EQ(
      error_of("ORBextractor.minThFAST: 30\n"),
      "settings.yaml:1: key 'ORBextractor.minThFAST': must not exceed ORBextractor.iniThFAST");
  const Settings loop = parse_settings(
      "LoopClosing.enabled: false\nLoopClosing.minInliers: 60\nLoopClosing.globalBA: 0\n"
      "LoopClosing.verifyKeyframes: 2\nLoopClosing.rigidWhenMetric: true\n",
      "l.yaml");
  EXPECT_FALSE(loop.loop_closing.enabled);
  EXPECT_EQ(loop.loop_closing.min_inliers, 60);
  EXPECT_FALSE(loop.loop_closing.global_ba);
  EXPECT_EQ(loop.loop_closing.verify_keyframes, 2);
  EXPECT_TRUE(system_options(loop, true).loop_closing.matching.rigid_when_metric);
  EXPECT_FALSE(system_options(Settings{}, true).loop_closing.matching.rigid_when_metric);
  EXPECT_EQ(error_of("LoopClosing.enabled: maybe\n"),
            "settings.yaml:1: key 'LoopClosing.enabled': expected true or false, got 'maybe'");
  const Settings final_ba =
      parse_settings("Optimization.finalBA: false\nOptimization.finalBAIterations: 7\n", "f.yaml");
  EXPECT_FALSE(final_ba.final_ba);
  EXPECT_EQ(final_ba.final_ba_iterations, 7);
  EXPECT_FALSE(system_options(final_ba, true).final_bundle_adjustment);
  EXPECT_EQ(system_options(final_ba, true).final_bundle.max_iterations, 7);
  EXPECT_TRUE(system_options(Settings{}, true).final_bundle_adjustment);
  const Settings atlas = parse_settings("Atlas.enabled: false\nAtlas.mergeMaps: false\n", "a.yaml");
  EXPECT_FALSE(system_options(atlas, true).tracking.atlas);
  EXPECT_FALSE(system_options(atlas, true).loop_closing.merge_maps);
  EXPECT_TRUE(system_options(Settings{}, true).tracking.atlas);
  EXPECT_TRUE(system_options(Settings{}, true).loop_closing.merge_maps);
  const Settings rig = parse_settings(
      "CameraRig.initMinPoints: 80\nCameraRig.initMinParallaxDeg: 0.75\n"
      "CameraRig.partnerTrackingBelow: 0\n",
      "r.yaml");
  EXPECT_EQ(system_options(rig, true).tracking.rig_initializer.two_view.min_points, 80u);
  EXPECT_DOUBLE_EQ(system_options(rig, true).tracking.rig_initializer.two_view.min_parallax_degrees,
                   0.75);
  EXPECT_EQ(system_options(rig, true).tracking.partner_tracking_below, 0u);
  EXPECT_EQ(system_options(Settings{}, true).tracking.partner_tracking_below, 150u);
  EXPECT_EQ(settings_reference().size(), 39u);
}

TEST(Settings, MakesTheRigItNames) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  Settings s;
  s.face_size = 200;
  const Rig cube = make_rig(s, camera);
  EXPECT_TRUE(cube.is_cube());
  EXPECT_EQ(cube.faces()[0].width, 200);
  EXPECT_EQ(cube.active_faces().size(), 5u);
  s.rig = RigKind::kRectified;
  const Rig rect = make_rig(s, camera);
  EXPECT_FALSE(rect.is_cube());
  EXPECT_DOUBLE_EQ(rect.faces()[0].focal, 100.0);  // the faces' focal length
  EXPECT_EQ(rect.faces()[0].width, 238);           // 2 f tan(50 deg)
}

TEST(Settings, FaceSizeFollowsTheLensAngularResolution) {
  // Near the axis an OCamCalib lens has |a0| px per radian (a1 = 0): 209.2 for Lafida cam0,
  // so faces of 2 * 209 = 418 px (the paper's 650 oversamples this lens 1.55 times).
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  const int w = face_size_for_camera(camera);
  EXPECT_NEAR(w, 2 * std::abs(camera.params().unproject_poly[0]), 2.0);
  EXPECT_EQ(w % 2, 0);
}

}  // namespace
}  // namespace cubemap_slam
