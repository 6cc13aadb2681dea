// Stereo matching on a rendered stereo frame: the depths it triangulates with the rig's known
// baseline against the scene's own ray casts.
#include "cubemap_slam/features/stereo_matching.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "cubemap_slam/settings.h"
#include "cubemap_slam/synth/builtin_rigs.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam {
namespace {

struct CameraFrame {
  Rig rig;
  FrameFeatures features;
  cubemap::Rigid3d world_from_cam;
};

CameraFrame render_and_extract(const synth::Scenario& scenario, const cubemap::RigCamera& camera,
                               const cubemap::Rigid3d& world_from_body, double time) {
  const cubemap::Rigid3d world_from_cam = world_from_body * camera.cam_from_body.inverse();
  const cv::Mat fisheye =
      synth::FisheyeRenderer(camera.camera)
          .render(
              *scenario.scene, [&](double) { return world_from_cam; }, time, 1.0f, 7);
  CameraFrame frame{
      Rig::cube(camera.camera, face_size_for_camera(camera.camera), 32), {}, world_from_cam};
  RigImages images;
  frame.rig.render(fisheye, images);
  frame.features = OrbExtractor(frame.rig).extract(images);
  return frame;
}

struct DepthErrors {
  size_t matches = 0;
  double median_ratio = 0.0;      ///< median of triangulated / true depth
  double median_abs_error = 0.0;  ///< median |ratio - 1|
  double wrong_share = 0.0;       ///< share more than 30 % off (a wrong match)
};

DepthErrors stereo_depth_errors(synth::ScenarioKind kind, double time,
                                const char* rig_name = "stereo", size_t partner = 1) {
  const synth::Scenario scenario = synth::make_scenario(kind, 3, false);
  const cubemap::CameraRig rig = *synth::builtin_rig(rig_name);
  const cubemap::Rigid3d world_from_body = scenario.path->world_from_cam(time);
  const CameraFrame left = render_and_extract(scenario, rig.cameras[0], world_from_body, time);
  const CameraFrame right =
      render_and_extract(scenario, rig.cameras[partner], world_from_body, time);
  const std::vector<StereoMatch> matches =
      match_stereo(left.features, left.rig.faces(), right.features, right.rig.faces(),
                   rig.cam_from_cam(partner, 0));
  const synth::Scene::Snapshot snapshot =
      scenario.scene->snapshot(time, left.world_from_cam.translation);
  std::vector<double> ratios;
  for (const StereoMatch& m : matches) {
    const Eigen::Vector3d bearing = left.features.keypoints()[m.keypoint0].bearing;
    int hint = -1;
    synth::RayHit hit;
    if (!snapshot.cast(left.world_from_cam.rotation * bearing, 1e-3, &hint, &hit)) continue;
    ratios.push_back(m.point.norm() / hit.distance);
  }
  DepthErrors e;
  e.matches = ratios.size();
  if (ratios.empty()) return e;
  std::vector<double> abs_errors;
  size_t wrong = 0;
  for (double r : ratios) {
    abs_errors.push_back(std::abs(r - 1.0));
    wrong += std::abs(r - 1.0) > 0.3;
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  e.median_ratio = median(ratios);
  e.median_abs_error = median(abs_errors);
  e.wrong_share = static_cast<double>(wrong) / ratios.size();
  return e;
}

TEST(StereoMatching, RoomFrameGivesMetricDepths) {
  const DepthErrors e = stereo_depth_errors(synth::ScenarioKind::kRoom, 5.0);
  RecordProperty("matches", std::to_string(e.matches));
  RecordProperty("median_ratio", std::to_string(e.median_ratio));
  // Measured: 973 matches, median ratio 0.9972, median |error| 4.3 %, 2.7 % wrong.
  EXPECT_GE(e.matches, 324u);
  EXPECT_NEAR(e.median_ratio, 1.0, 0.0084);
  EXPECT_LT(e.median_abs_error, 0.13);
  EXPECT_LT(e.wrong_share, 0.08);
}

TEST(StereoMatching, StreetFrameGivesMetricDepthsBiasedLowByFarPoints) {
  const DepthErrors e = stereo_depth_errors(synth::ScenarioKind::kStraight, 5.0);
  RecordProperty("matches", std::to_string(e.matches));
  RecordProperty("median_ratio", std::to_string(e.median_ratio));
  // Measured: 264 matches, median ratio 0.9892 (points near the parallax bound are kept
  // when their noise made them look nearer), median |error| 5.5 %, 11.7 % wrong.
  EXPECT_GE(e.matches, 88u);
  EXPECT_NEAR(e.median_ratio, 1.0, 0.033);
  EXPECT_LT(e.median_abs_error, 0.16);
  EXPECT_LT(e.wrong_share, 0.35);
}

// A three-camera rig's front and right cameras (90 deg apart, 6.4 cm): their overlap, seen
// obliquely by both, on the sideways block.
TEST(StereoMatching, RotatedCamerasOverlapGivesMetricDepths) {
  const DepthErrors e = stereo_depth_errors(synth::ScenarioKind::kBlockLeft, 5.0, "lafida3", 2);
  RecordProperty("matches", std::to_string(e.matches));
  RecordProperty("median_ratio", std::to_string(e.median_ratio));
  // Measured: 113 matches, median ratio 0.9575, median |error| 7.9 %, 15.0 % wrong.
  EXPECT_GE(e.matches, 38u);
  EXPECT_NEAR(e.median_ratio, 1.0, 0.128);
  EXPECT_LT(e.median_abs_error, 0.24);
  EXPECT_LT(e.wrong_share, 0.45);
}

TEST(StereoMatching, TwoCamerasAtOneCentreAreRefused) {
  const FrameFeatures none;
  const cubemap::FaceViews faces = cubemap::cube_face_views(cubemap::CubeGeometry(64));
  EXPECT_THROW(match_stereo(none, faces, none, faces, cubemap::Rigid3d()), std::invalid_argument);
  StereoMatchOptions bad;
  bad.ratio = 0.0;
  EXPECT_THROW(match_stereo(none, faces, none, faces,
                            cubemap::Rigid3d(Eigen::Quaterniond::Identity(), {0.1, 0, 0}), bad),
               std::invalid_argument);
}

}  // namespace
}  // namespace cubemap_slam
