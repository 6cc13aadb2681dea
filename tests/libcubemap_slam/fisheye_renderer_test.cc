#include "cubemap_slam/synth/fisheye_renderer.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam::synth {
namespace {

// A small bright square facing the camera at a known point of an otherwise black world
// appears where the camera model projects that point.
TEST(FisheyeRenderer, MarkerAppearsWhereTheModelProjectsIt) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  RenderOptions options;
  options.noise_sigma = 0.0;
  options.vignetting = 0.0;
  options.supersampling = 4;
  const FisheyeRenderer renderer(camera, options);
  const cubemap::Rigid3d world_from_cam(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
      Eigen::Vector3d(0.5, -0.2, 1.0));
  const auto pose = [&](double) { return world_from_cam; };
  int checked = 0;
  for (const Eigen::Vector3d& in_cam :
       {Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d(1.2, 0.3, 1.5),
        Eigen::Vector3d(-1.5, -0.4, 0.8), Eigen::Vector3d(2.0, 0.2, -0.1),
        Eigen::Vector3d(-0.6, 0.9, 1.3)}) {
    Scene scene;
    scene.textures.emplace_back(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)));
    scene.sky_intensity = 0.0f;
    // A 3 cm square centred on the point, facing the camera.
    const Eigen::Vector3d centre = world_from_cam * in_cam;
    const Eigen::Vector3d towards = (world_from_cam.translation - centre).normalized();
    const Eigen::Vector3d u = towards.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d v = towards.cross(u);
    const double half = 0.015 * in_cam.norm() / 2.0;
    TexturedQuad marker;
    marker.origin = centre - half * u - half * v;
    marker.axis_u = u;
    marker.axis_v = v;
    marker.size_u = marker.size_v = 2 * half;
    marker.gain = 0.0f;
    marker.offset = 250.0f;
    scene.add_quad(marker);
    const cv::Mat frame = renderer.render(scene, pose, 0.0, 1.0f, 0);
    const cv::Moments m = cv::moments(frame, false);
    ASSERT_GT(m.m00, 0.0);
    const Eigen::Vector2d centroid(m.m10 / m.m00, m.m01 / m.m00);
    const auto expected = camera.project(in_cam);
    ASSERT_TRUE(expected);
    EXPECT_LT((centroid - *expected).norm(), 0.5) << in_cam.transpose();
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST(FisheyeRenderer, DeterministicForASeedAndBlackOutsideTheFieldOfView) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera().scaled(0.5, 377, 240);
  const Scenario scenario = make_scenario(ScenarioKind::kRoom, 4, false);
  const FisheyeRenderer renderer(camera);
  const auto pose = [&](double t) { return scenario.path->world_from_cam(t); };
  const cv::Mat a = renderer.render(*scenario.scene, pose, 1.0, 1.0f, 9);
  const cv::Mat b = renderer.render(*scenario.scene, pose, 1.0, 1.0f, 9);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  const cv::Mat c = renderer.render(*scenario.scene, pose, 1.0, 1.0f, 10);
  EXPECT_GT(cv::countNonZero(a != c), 1000);  // other noise
  EXPECT_EQ(a.at<uint8_t>(0, 0), 0);          // corner: outside the 190-degree circle
  // Texture everywhere inside: plenty of gradient.
  cv::Mat gx;
  cv::Sobel(a, gx, CV_32F, 1, 0);
  EXPECT_GT(cv::mean(cv::abs(gx))[0], 5.0);
}

// Motion blur averages poses over the exposure (fewer sharp gradients while the camera turns);
// the exposure gain scales brightness; moving objects move.
TEST(FisheyeRenderer, MotionBlurExposureAndMovingObjects) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera().scaled(0.5, 377, 240);
  const Scenario scenario = make_scenario(ScenarioKind::kDynamicRoom, 2, false);
  const cubemap::Rigid3d start = scenario.path->world_from_cam(0.0);
  const auto turning = [&](double t) {
    return cubemap::Rigid3d(
        start.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * t, Eigen::Vector3d::UnitY())),
        start.translation);
  };
  RenderOptions sharp_options;
  sharp_options.noise_sigma = 0.0;
  RenderOptions blurred_options = sharp_options;
  blurred_options.motion_blur_samples = 8;
  blurred_options.exposure_s = 0.03;
  const cv::Mat sharp =
      FisheyeRenderer(camera, sharp_options).render(*scenario.scene, turning, 1.0, 1.0f, 0);
  const cv::Mat blurred =
      FisheyeRenderer(camera, blurred_options).render(*scenario.scene, turning, 1.0, 1.0f, 0);
  auto gradient = [](const cv::Mat& image) {
    cv::Mat gx;
    cv::Sobel(image, gx, CV_32F, 1, 0);
    return cv::mean(cv::abs(gx))[0];
  };
  EXPECT_LT(gradient(blurred), 0.85 * gradient(sharp));
  const FisheyeRenderer renderer(camera, sharp_options);
  const cv::Mat darker = renderer.render(*scenario.scene, turning, 1.0, 0.5f, 0);
  const cv::Mat mask = sharp > 0;
  EXPECT_NEAR(cv::mean(darker, mask)[0], 0.5 * cv::mean(sharp, mask)[0], 1.5);
  // The same pose at two times: only the moving boxes change the image.
  const auto still = [&](double) { return start; };
  const cv::Mat t0 = renderer.render(*scenario.scene, still, 0.0, 1.0f, 0);
  const cv::Mat t1 = renderer.render(*scenario.scene, still, 2.0, 1.0f, 0);
  const double changed =
      cv::countNonZero(cv::abs(t0 - t1) > 10) / static_cast<double>(cv::countNonZero(t0 > 0));
  EXPECT_GT(changed, 0.005);
  EXPECT_LT(changed, 0.6);
  const Scenario static_room = make_scenario(ScenarioKind::kRoom, 2, false);
  const cv::Mat s0 = renderer.render(*static_room.scene, still, 0.0, 1.0f, 0);
  const cv::Mat s1 = renderer.render(*static_room.scene, still, 2.0, 1.0f, 0);
  EXPECT_EQ(cv::countNonZero(s0 != s1), 0);
}

// A snapshot moved to a viewpoint within its margin (how a rolling shutter's rows are
// rendered) hits what a snapshot taken there hits, ray for ray, one-sided faces included.
TEST(Scene, SnapshotSeenFromANearbyViewpointHitsWhatItsOwnSnapshotHits) {
  const Scenario scenario = make_scenario(ScenarioKind::kBlockForward, 3, false);
  const Scene& scene = *scenario.scene;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double margin = 0.4;
  int compared = 0, hits = 0;
  for (const double t : {2.0, 9.0, 17.0}) {
    const Eigen::Vector3d base = scenario.path->world_from_cam(t).translation;
    const Scene::Snapshot shared = scene.snapshot(t, base, true, margin);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d offset =
          Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * margin * k / 8.0;
      const Scene::Snapshot moved = shared.seen_from(base + offset);
      const Scene::Snapshot own = scene.snapshot(t, base + offset, false);
      for (int r = 0; r < 3000; ++r) {
        const Eigen::Vector3d d = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
        int hint_moved = -1, hint_own = -1;
        RayHit a, b;
        const bool hit_moved = moved.cast(d, 1e-3, &hint_moved, &a);
        const bool hit_own = own.cast(d, 1e-3, &hint_own, &b);
        ASSERT_EQ(hit_moved, hit_own) << "t " << t << " offset " << offset.transpose();
        ++compared;
        if (!hit_own) continue;
        ++hits;
        ASSERT_NEAR(a.distance, b.distance, 1e-9);
        ASSERT_EQ(a.intensity, b.intensity);
      }
    }
  }
  EXPECT_EQ(compared, 72000);
  EXPECT_GT(hits, 30000);  // most rays meet a facade or the ground
  EXPECT_THROW(scene.snapshot(2.0, Eigen::Vector3d::Zero(), true, 0.1)
                   .seen_from(Eigen::Vector3d(0.0, 0.0, 0.2)),
               std::invalid_argument);
}

// Positions are C2: accelerations from finite differences change continuously.
TEST(Scenarios, CameraPathsAreSmoothAndCoverTheirDuration) {
  for (ScenarioKind kind : all_scenarios()) {
    SCOPED_TRACE(std::string(scenario_name(kind)));
    const Scenario s = make_scenario(kind, 1, false);
    EXPECT_GT(s.duration_s, 5.0);
    EXPECT_FALSE(s.scene->quads.empty());
    const double dt = 1.0 / 30;
    double worst_jump = 0.0, worst_acceleration = 0.0, worst_angular_jump = 0.0;
    Eigen::Vector3d previous_acceleration = Eigen::Vector3d::Zero();
    double previous_rate = 0.0;
    for (double t = 2 * dt; t < s.duration_s - dt; t += dt) {
      const Eigen::Vector3d p0 = s.path->world_from_cam(t - dt).translation;
      const Eigen::Vector3d p1 = s.path->world_from_cam(t).translation;
      const Eigen::Vector3d p2 = s.path->world_from_cam(t + dt).translation;
      const Eigen::Vector3d acceleration = (p2 - 2 * p1 + p0) / (dt * dt);
      const double rate = cubemap::rotation_angle_between(s.path->world_from_cam(t).rotation,
                                                          s.path->world_from_cam(t + dt).rotation) /
                          dt;
      if (t > 3 * dt) {
        worst_jump = std::max(worst_jump, (acceleration - previous_acceleration).norm());
        worst_angular_jump = std::max(worst_angular_jump, std::abs(rate - previous_rate));
      }
      worst_acceleration = std::max(worst_acceleration, acceleration.norm());
      previous_acceleration = acceleration;
      previous_rate = rate;
    }
    EXPECT_LT(worst_acceleration, 15.0);  // m/s^2
    EXPECT_LT(worst_jump, 1.0);           // m/s^2 per frame: no kinks
    EXPECT_LT(worst_angular_jump, 0.5);   // rad/s per frame
    // The camera frame is proper and y points down in the z-up world when level.
    const Eigen::Matrix3d r = s.path->world_from_cam(1.0).rotation_matrix();
    EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
    EXPECT_LT(r.col(1).z(), -0.8);
  }
}

TEST(Scenarios, NamesRoundTrip) {
  for (ScenarioKind kind : all_scenarios())
    EXPECT_EQ(scenario_from_name(scenario_name(kind)), kind);
  EXPECT_FALSE(scenario_from_name("moon"));
}

}  // namespace
}  // namespace cubemap_slam::synth
