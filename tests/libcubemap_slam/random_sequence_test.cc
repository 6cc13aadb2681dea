#include "cubemap_slam/synth/random_sequence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "cubemap/builtin_cameras.h"
#include "cubemap/triangulation.h"
#include "cubemap_slam/synth/camera_effects.h"
#include "cubemap_slam/synth/fisheye_renderer.h"

namespace cubemap_slam::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kSmallTextures = 64;  // procedural textures this size: the same draws, quicker

// Distance from p to the nearest point of a quad's rectangle.
double distance_to_quad(const TexturedQuad& q, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - q.origin;
  const double a = std::clamp(d.dot(q.axis_u), 0.0, q.size_u);
  const double b = std::clamp(d.dot(q.axis_v), 0.0, q.size_v);
  return (q.origin + a * q.axis_u + b * q.axis_v - p).norm();
}

TEST(RandomSequence, SameSeedSameSequenceOtherSeedOther) {
  const RandomSequence a = make_random_sequence(11, {}, kSmallTextures);
  const RandomSequence b = make_random_sequence(11, {}, kSmallTextures);
  const RandomSequence c = make_random_sequence(12, {}, kSmallTextures);
  EXPECT_EQ(random_sequence_json(a), random_sequence_json(b));
  EXPECT_NE(random_sequence_json(a), random_sequence_json(c));
  ASSERT_EQ(a.scenario.scene->quads.size(), b.scenario.scene->quads.size());
  for (double t : {0.0, 3.3, 17.0}) {
    const cubemap::Rigid3d pa = a.scenario.path->world_from_cam(t);
    const cubemap::Rigid3d pb = b.scenario.path->world_from_cam(t);
    EXPECT_EQ(pa.translation, pb.translation);
    EXPECT_EQ(pa.rotation.coeffs(), pb.rotation.coeffs());
  }
}

// The same seed renders the same bytes (textures, layout, path, effects and noise).
TEST(RandomSequence, SameSeedRendersTheSameFrame) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera().scaled(0.5, 377, 240);
  cv::Mat frames[2];
  for (cv::Mat& frame : frames) {
    const RandomSequence s = make_random_sequence(5, {}, 256);
    const FisheyeRenderer renderer(camera, s.render);
    const auto path = s.scenario.path;
    frame = renderer.render(
        *s.scenario.scene, [&](double t) { return path->world_from_cam(t); }, 2.0,
        static_cast<float>(s.effects.exposure.gain(2.0)), 77);
    frame = apply_gamma(frame, s.effects.gamma);
  }
  EXPECT_EQ(cv::countNonZero(frames[0] != frames[1]), 0);
  EXPECT_GT(cv::countNonZero(frames[0]), 30000);  // something was rendered
}

// Over many seeds the draws cover what the population needs: both environments, every
// mounting, tilts and rolls, walking to driving, 10 to 30 frames/s, 20 to 45 s, with and
// without revisits, each effect on and off; the camera never passes through a surface,
// and where the sequence says it revisits, it is where it was one loop earlier.
TEST(RandomSequence, DrawsCoverThePopulationAndKeepTheirPromises) {
  std::map<std::string, int> environments, mountings;
  int revisiting = 0, steep = 0, rolled = 0, fast = 0, slow = 0, blur = 0, rolling = 0, jpeg = 0,
      steps = 0, gamma = 0, wave = 0;
  std::set<double> rates;
  double fastest_turn = 0.0, closest = 1e9;
  std::string closest_where, fastest_where;
  const int seeds = 60;
  for (unsigned seed = 1; seed <= seeds; ++seed) {
    const RandomSequence s = make_random_sequence(seed, {}, 16);
    environments[std::string(environment_name(s.environment))]++;
    mountings[std::string(mounting_name(s.mounting))]++;
    EXPECT_GE(s.duration_s(), 20.0);
    EXPECT_LE(s.duration_s(), 45.0);
    EXPECT_GE(s.speed_mps, 0.5);
    EXPECT_LE(s.speed_mps, 10.0 + 1e-9);
    EXPECT_LE(std::abs(s.pitch_rad), 40 * kDeg);
    rates.insert(s.fps);
    revisiting += s.revisits();
    steep += std::abs(s.pitch_rad) > 20 * kDeg;
    rolled += std::abs(s.roll_rad) > 10 * kDeg;
    fast += s.speed_mps > 6.0;
    slow += s.speed_mps < 2.0;
    blur += s.effects.motion_blur_samples > 1;
    rolling += s.effects.rolling_shutter_s > 0.0;
    jpeg += s.effects.jpeg_quality > 0;
    steps += !s.effects.exposure.steps.empty();
    gamma += s.effects.gamma != 1.0;
    wave += s.effects.exposure.wave_amplitude > 0.0;
    if (s.peak_turn_rate_rad_s > fastest_turn) {
      fastest_turn = s.peak_turn_rate_rad_s;
      fastest_where = "seed " + std::to_string(seed) + " " + random_sequence_json(s);
    }
    // Every 0.1 s: clear of every surface but the ground and floor (the camera stands on it).
    for (double t = 0.0; t <= s.duration_s(); t += 0.1) {
      const Eigen::Vector3d p = s.scenario.path->world_from_cam(t).translation;
      for (const TexturedQuad& q : s.scenario.scene->quads) {
        if (q.origin.z() == 0.0 && q.axis_u.z() == 0.0 && q.axis_v.z() == 0.0) continue;
        const double d = distance_to_quad(q, p);
        if (d < closest) {
          closest = d;
          closest_where = "seed " + std::to_string(seed) + " (" +
                          std::string(environment_name(s.environment)) + ") at " +
                          std::to_string(t) + " s, quad " +
                          std::to_string(&q - &s.scenario.scene->quads[0]);
        }
      }
    }
    if (s.revisits()) {
      for (double t = s.loop_time_s; t <= s.duration_s(); t += 0.5) {
        const cubemap::Rigid3d now = s.scenario.path->world_from_cam(t);
        const cubemap::Rigid3d before = s.scenario.path->world_from_cam(t - s.loop_time_s);
        EXPECT_LT((now.translation - before.translation).norm(), 1e-6) << seed << " at " << t;
        EXPECT_LT(now.rotation.angularDistance(before.rotation), 1e-6) << seed << " at " << t;
      }
    }
  }
  EXPECT_EQ(environments.size(), 2u);
  EXPECT_GE(environments["room"], 8);
  EXPECT_EQ(mountings.size(), 4u);
  for (const auto& [name, count] : mountings) EXPECT_GE(count, 5) << name;
  EXPECT_EQ(rates.size(), 5u);
  EXPECT_GE(revisiting, 25);
  EXPECT_LE(revisiting, seeds - 8);
  for (int count : {steep, rolled, fast, slow, blur, rolling, jpeg, steps, gamma, wave}) {
    EXPECT_GE(count, 5);
    EXPECT_LE(count, seeds - 5);
  }
  EXPECT_GT(closest, 0.3) << closest_where;
  EXPECT_LT(fastest_turn, 150 * kDeg) << fastest_where;
  EXPECT_GT(fastest_turn, 60 * kDeg);
}

// The ground truth agrees with the images: ORB features tracked over three frames of a
// sequence, triangulated with the true poses, reproject onto all three within a pixel (the
// median); with one pose two degrees off they do not.
TEST(RandomSequence, GroundTruthAgreesWithTheImages) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  int checked = 0;
  for (unsigned seed : {3u, 8u}) {
    RandomSequence s = make_random_sequence(seed, {}, 512);
    s.render.rolling_shutter_s = 0.0;  // a global shutter: one pose per frame
    s.render.motion_blur_samples = 1;
    s.render.noise_sigma = 1.0;
    const FisheyeRenderer renderer(camera, s.render);
    const auto path = s.scenario.path;
    const auto pose_at = [&](double t) { return path->world_from_cam(t); };
    const double step = 0.5 / std::max(s.speed_mps, 1.0);  // about half a metre apart
    std::vector<cubemap::Rigid3d> truth;
    std::vector<std::vector<cv::KeyPoint>> keypoints(3);
    std::vector<cv::Mat> descriptors(3);
    const cv::Ptr<cv::ORB> orb = cv::ORB::create(3000);
    for (int k = 0; k < 3; ++k) {
      const double t = 4.0 + k * step;
      truth.push_back(pose_at(t));
      const cv::Mat image = renderer.render(*s.scenario.scene, pose_at, t, 1.0f, 1 + k);
      orb->detectAndCompute(image, image > 0, keypoints[k], descriptors[k]);
    }
    // Tracks: matches 0-1 chained with matches 1-2 (ratio test both ways).
    const auto matches = [&](int a, int b) {
      std::vector<std::vector<cv::DMatch>> knn;
      cv::BFMatcher(cv::NORM_HAMMING).knnMatch(descriptors[a], descriptors[b], knn, 2);
      std::map<int, int> out;
      for (const auto& m : knn)
        if (m.size() == 2 && m[0].distance < 0.7 * m[1].distance && m[0].distance < 50)
          out[m[0].queryIdx] = m[0].trainIdx;
      return out;
    };
    const std::map<int, int> m01 = matches(0, 1), m12 = matches(1, 2);
    std::vector<std::array<Eigen::Vector2d, 3>> tracks;
    for (const auto& [i0, i1] : m01) {
      const auto next = m12.find(i1);
      if (next == m12.end()) continue;
      const cv::Point2f p0 = keypoints[0][i0].pt, p1 = keypoints[1][i1].pt,
                        p2 = keypoints[2][next->second].pt;
      tracks.push_back(
          {Eigen::Vector2d(p0.x, p0.y), Eigen::Vector2d(p1.x, p1.y), Eigen::Vector2d(p2.x, p2.y)});
    }
    // The median over tracks of the largest reprojection error with views at these poses.
    const auto median_error = [&](const std::vector<cubemap::Rigid3d>& world_from_cam) {
      std::vector<double> errors;
      for (const auto& track : tracks) {
        std::vector<cubemap::PointObservation> views;
        for (int k = 0; k < 3; ++k)
          views.push_back({world_from_cam[k].inverse(), camera.unproject(track[k]).normalized()});
        const auto x = cubemap::triangulate_multiview(views);
        if (!x) continue;
        double worst = 0.0;
        for (int k = 0; k < 3; ++k) {
          const auto q = camera.project(views[k].cam_from_world * *x);
          worst = std::max(worst, q ? (*q - track[k]).norm() : 1e9);
        }
        errors.push_back(worst);
      }
      if (errors.size() < 100) return 1e9;
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      return errors[errors.size() / 2];
    };
    const double exact = median_error(truth);
    EXPECT_LT(exact, 1.0) << seed << ": " << tracks.size() << " tracks";
    // The middle pose turned by two degrees: the same check fails (a degree gave 1.97-2.7 px
    // over builds, two about twice that).
    std::vector<cubemap::Rigid3d> off = truth;
    off[1].rotation = off[1].rotation *
                      Eigen::Quaterniond(Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d::UnitY()));
    EXPECT_GT(median_error(off), 2.0) << seed;
    std::printf("seed %u: %.3f px with the middle pose two degrees off\n", seed, median_error(off));
    std::printf("seed %u: %zu tracks, median error %.3f px\n", seed, tracks.size(), exact);
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

// Each effect does what it says.
TEST(CameraEffects, GammaGainStepsAndJpeg) {
  const cv::Mat mid(4, 4, CV_8U, cv::Scalar(128));
  EXPECT_EQ(apply_gamma(mid, 1.0).at<uchar>(0, 0), 128);
  EXPECT_EQ(apply_gamma(mid, 2.0).at<uchar>(0, 0), 64);   // 255 (128/255)^2 = 64.25
  EXPECT_EQ(apply_gamma(mid, 0.5).at<uchar>(0, 0), 181);  // 255 (128/255)^0.5 = 180.7

  ExposureSchedule e;
  e.steps.push_back({5.0, 1.5, 0.4});
  EXPECT_DOUBLE_EQ(e.gain(4.999), 1.0);
  EXPECT_DOUBLE_EQ(e.gain(5.0), 1.5);
  EXPECT_NEAR(e.gain(5.4), 1.0 + 0.5 / M_E, 1e-12);
  EXPECT_NEAR(e.gain(9.0), 1.0, 1e-4);
  e.wave_amplitude = 0.2;
  e.wave_period_s = 8.0;
  EXPECT_NEAR(e.gain(2.0), 1.2, 1e-12);  // the wave's crest, before the step

  cv::Mat texture = procedural_texture(256, 3);
  texture.convertTo(texture, CV_8U);
  std::vector<uchar> bytes_high, bytes_low;
  const cv::Mat high = jpeg_round_trip(texture, 95, &bytes_high);
  const cv::Mat low = jpeg_round_trip(texture, 30, &bytes_low);
  const double psnr_high = cv::PSNR(texture, high), psnr_low = cv::PSNR(texture, low);
  EXPECT_GT(cv::countNonZero(texture != low), 1000);  // lossy
  EXPECT_GT(psnr_high, psnr_low + 3.0);
  EXPECT_GT(psnr_low, 25.0);
  EXPECT_LT(bytes_low.size(), bytes_high.size());
}

// Rolling shutter: a still camera sees the same frame; a moving one sees its middle rows as
// a global shutter does and its top and bottom rows displaced.
TEST(CameraEffects, RollingShutterDisplacesOnlyRowsAwayFromTheMiddle) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera().scaled(0.5, 377, 240);
  const RandomSequence s = make_random_sequence(2, {}, 256);
  RenderOptions global;
  global.noise_sigma = 0.0;
  RenderOptions rolling = global;
  rolling.rolling_shutter_s = 0.03;
  const auto path = s.scenario.path;
  const auto moving = [&](double t) {
    cubemap::Rigid3d p = path->world_from_cam(6.0);
    p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * t, Eigen::Vector3d::UnitZ())) *
                 p.rotation;  // turning at 3 rad/s about the world's vertical
    return p;
  };
  const auto still = [&](double) { return path->world_from_cam(6.0); };
  const FisheyeRenderer g(camera, global), r(camera, rolling);
  EXPECT_EQ(cv::countNonZero(g.render(*s.scenario.scene, still, 0.0, 1.0f, 1) !=
                             r.render(*s.scenario.scene, still, 0.0, 1.0f, 1)),
            0);
  const cv::Mat a = g.render(*s.scenario.scene, moving, 0.0, 1.0f, 1);
  const cv::Mat b = r.render(*s.scenario.scene, moving, 0.0, 1.0f, 1);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const double middle = cv::mean(diff.rowRange(115, 125))[0];
  const double edges =
      0.5 * (cv::mean(diff.rowRange(20, 60))[0] + cv::mean(diff.rowRange(180, 220))[0]);
  EXPECT_LT(middle, 1.0);
  EXPECT_GT(edges, 5.0 * std::max(middle, 0.5));
}

}  // namespace
}  // namespace cubemap_slam::synth
