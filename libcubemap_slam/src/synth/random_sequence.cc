#include "cubemap_slam/synth/random_sequence.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <random>
#include <sstream>

#include "cubemap/angle_units.h"
#include "cubemap_slam/synth/random_scenes.h"
#include "cubemap_slam/synth/smooth_trajectory.h"
#include "cubemap_slam/synth/texture.h"

namespace cubemap_slam::synth {
namespace {

using cubemap::kRadiansPerDegree;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kControlSpacingS = 0.2;  // seconds of travel between spline control points

bool chance(std::mt19937& rng, double p) { return uniform(rng, 0.0, 1.0) < p; }

// A closed planar curve as a dense polyline, resampled by arc length.
struct ClosedCurve {
  std::vector<Vector2d> points;  // dense, counter-clockwise
  double length() const {
    double l = 0.0;
    for (size_t i = 0; i < points.size(); ++i)
      l += (points[(i + 1) % points.size()] - points[i]).norm();
    return l;
  }
  // n points evenly spaced by arc length, with their unit tangents.
  void resample(int n, std::vector<Vector2d>* at, std::vector<Vector2d>* tangent) const {
    const double step = length() / n;
    double walked = 0.0, next = 0.0;
    for (size_t i = 0; static_cast<int>(at->size()) < n; i = (i + 1) % points.size()) {
      const Vector2d a = points[i], b = points[(i + 1) % points.size()];
      const double seg = (b - a).norm();
      while (static_cast<int>(at->size()) < n && next <= walked + seg) {
        at->push_back(a + (b - a) * ((next - walked) / seg));
        tangent->push_back((b - a).normalized());
        next += step;
      }
      walked += seg;
    }
  }
};

ClosedCurve rounded_rectangle(double hx, double hy, double radius) {
  ClosedCurve c;
  const double r = std::min({radius, hx, hy});
  const Vector2d centres[4] = {
      {hx - r, -hy + r}, {hx - r, hy - r}, {-hx + r, hy - r}, {-hx + r, -hy + r}};
  const double starts[4] = {-M_PI / 2, 0.0, M_PI / 2, M_PI};
  for (int k = 0; k < 4; ++k) {
    // The straight before corner k, then its arc (the straight is sampled densely too).
    const Vector2d arc_start = centres[k] + r * Vector2d(std::cos(starts[k]), std::sin(starts[k]));
    const Vector2d prev_end =
        centres[(k + 3) % 4] + r * Vector2d(std::cos(starts[k]), std::sin(starts[k]));
    for (int i = 0; i < 200; ++i)
      c.points.push_back(prev_end + (arc_start - prev_end) * (i / 200.0));
    for (int i = 0; i < 100; ++i) {
      const double a = starts[k] + (M_PI / 2) * (i / 100.0);
      c.points.push_back(centres[k] + r * Vector2d(std::cos(a), std::sin(a)));
    }
  }
  return c;
}

ClosedCurve ellipse(double a, double b) {
  ClosedCurve c;
  for (int i = 0; i < 2000; ++i) {
    const double t = 2 * M_PI * i / 2000;
    c.points.push_back(Vector2d(a * std::cos(t), b * std::sin(t)));
  }
  return c;
}

double mounting_yaw(Mounting m) {
  switch (m) {
    case Mounting::kForward:
      return 0.0;
    case Mounting::kLeft:
      return M_PI / 2;
    case Mounting::kRight:
      return -M_PI / 2;
    case Mounting::kBackward:
      return M_PI;
  }
  return 0.0;
}

// Periodic sway over one loop: `cycles` whole periods per loop, so the closed spline stays
// smooth where it wraps.
struct Sway {
  double amplitude = 0.0, phase = 0.0;
  int cycles = 1;
  double at(double loop_fraction) const {
    return amplitude * std::sin(2 * M_PI * cycles * loop_fraction + phase);
  }
};

Sway random_sway(std::mt19937& rng, double amplitude, double loop_time, double lo_hz,
                 double hi_hz) {
  Sway s;
  s.amplitude = amplitude;
  s.phase = uniform(rng, 0.0, 2 * M_PI);
  s.cycles = std::max(1, static_cast<int>(std::lround(uniform(rng, lo_hz, hi_hz) * loop_time)));
  return s;
}

// The camera's path once around `curve` at `speed`, heading along it plus the mounting.
std::shared_ptr<CameraPath> loop_path(const ClosedCurve& curve, double speed, double height,
                                      const RandomSequence& s, std::mt19937& rng,
                                      double heading_sway_rad) {
  const double loop_time = curve.length() / speed;
  const int n = std::max(16, static_cast<int>(std::lround(loop_time / kControlSpacingS)));
  std::vector<Vector2d> at, tangent;
  curve.resample(n, &at, &tangent);
  const Sway yaw_sway = random_sway(rng, heading_sway_rad, loop_time, 0.1, 0.3);
  const Sway pitch_sway = random_sway(rng, 0.03, loop_time, 0.2, 0.8);
  const Sway roll_sway = random_sway(rng, 0.02, loop_time, 0.2, 0.8);
  const Sway bob = random_sway(rng, 0.04, loop_time, 0.5, 1.5);
  std::vector<Eigen::VectorXd> control;
  for (int i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / n;
    const double yaw =
        std::atan2(tangent[i].y(), tangent[i].x()) + mounting_yaw(s.mounting) + yaw_sway.at(f);
    Eigen::VectorXd v(7);
    v << at[i].x(), at[i].y(), height + bob.at(f), std::cos(yaw), std::sin(yaw),
        s.pitch_rad + pitch_sway.at(f), s.roll_rad + roll_sway.at(f);
    control.push_back(v);
  }
  return std::make_shared<CameraPath>(CubicBSpline(control, true), loop_time / n);
}

double peak_turn_rate(const CameraPath& path, double duration) {
  const double dt = 0.01;
  double peak = 0.0;
  cubemap::Rigid3d previous = path.world_from_cam(0.0);
  for (double t = dt; t <= duration; t += dt) {
    const cubemap::Rigid3d pose = path.world_from_cam(t);
    peak = std::max(peak, previous.rotation.angularDistance(pose.rotation) / dt);
    previous = pose;
  }
  return peak;
}

CameraEffects random_effects(std::mt19937& rng, double duration) {
  CameraEffects e;
  if (chance(rng, 0.4)) {
    e.exposure.wave_amplitude = uniform(rng, 0.05, 0.3);
    e.exposure.wave_period_s = uniform(rng, 4.0, 12.0);
  }
  if (chance(rng, 0.3)) {
    const int steps = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int k = 0; k < steps; ++k) {
      GainStep step;
      step.time_s = uniform(rng, 2.0, duration - 2.0);
      const double size = uniform(rng, 0.2, 0.5);  // log-factor: x0.6 to x1.65
      step.factor = std::exp(chance(rng, 0.5) ? size : -size);
      step.settle_s = uniform(rng, 0.2, 1.5);
      e.exposure.steps.push_back(step);
    }
    std::sort(e.exposure.steps.begin(), e.exposure.steps.end(),
              [](const GainStep& a, const GainStep& b) { return a.time_s < b.time_s; });
  }
  if (chance(rng, 0.3)) e.gamma = uniform(rng, 0.6, 1.6);
  if (chance(rng, 0.35)) {
    e.motion_blur_samples = 6;
    e.exposure_s = uniform(rng, 0.004, 0.02);
  }
  if (chance(rng, 0.35)) e.rolling_shutter_s = uniform(rng, 0.01, 0.035);
  e.noise_sigma = uniform(rng, 0.5, 4.0);
  if (chance(rng, 0.35)) e.jpeg_quality = std::uniform_int_distribution<int>(50, 95)(rng);
  e.vignetting = uniform(rng, 0.0, 0.5);
  return e;
}

void add_city_block_sequence(RandomSequence& s, std::mt19937& rng, double duration, double laps) {
  // Walking pace to driving (log-uniform), the block sized so that a lap takes
  // duration / laps at that speed, with at least 10 m of block inside the building fronts.
  const double drawn_speed = std::exp(uniform(rng, std::log(1.5), std::log(10.0)));
  const double lap_time = duration / laps;
  CityBlockLayout layout;
  layout.setback = uniform(rng, 4.5, 9.0);
  const double min_half = layout.setback + 5.0;
  const double half_sum = std::max(drawn_speed * lap_time / 4.0, 2.0 * min_half);
  layout.half_x = half_sum * uniform(rng, 0.5, 0.72);
  layout.half_y = half_sum - layout.half_x;
  if (layout.half_y < min_half) {
    layout.half_y = min_half;
    layout.half_x = half_sum - min_half;
  }
  layout.parked_share = chance(rng, 0.6) ? uniform(rng, 0.1, 0.6) : 0.0;
  add_city_block(*s.scenario.scene, layout, rng);
  // Corners rounded for a turn rate of 25 to 90 deg/s, as the street allows; the lane a
  // little off the centre line.
  const double turn = uniform(rng, 25.0, 90.0) * kRadiansPerDegree;
  const double speed = 4.0 * (layout.half_x + layout.half_y) / lap_time;  // about
  const double radius =
      std::clamp(speed / turn, 1.5, std::min(1.5 * layout.setback, 0.6 * layout.half_y));
  const double lane = uniform(rng, -0.3, 0.3) * layout.setback;
  const ClosedCurve curve = rounded_rectangle(layout.half_x + lane, layout.half_y + lane, radius);
  // The speed at which one lap takes lap_time (the drawn one unless the block was enlarged).
  s.speed_mps = curve.length() / lap_time;
  s.scenario.path =
      loop_path(curve, s.speed_mps, uniform(rng, 1.2, 2.5), s, rng, uniform(rng, 0, 0.12));
  s.scenario.scene->sky_intensity = static_cast<float>(uniform(rng, 180.0, 235.0));
}

void add_room_sequence(RandomSequence& s, std::mt19937& rng) {
  RoomLayout layout;
  layout.half_x = uniform(rng, 2.5, 7.0);
  layout.half_y = uniform(rng, 2.0, std::min(5.0, layout.half_x));
  layout.height = uniform(rng, 2.4, 3.6);
  layout.walk_x = layout.half_x * uniform(rng, 0.4, 0.65);
  layout.walk_y = layout.half_y * uniform(rng, 0.4, 0.65);
  // Not too flat an ellipse (a walk, not a corridor): the short axis half the long one or more.
  layout.walk_y = std::min(std::max(layout.walk_y, 0.5 * layout.walk_x), 0.7 * layout.half_y);
  add_random_room(*s.scenario.scene, layout, rng);
  // Walking pace, slow enough that the walk's tightest bend (curvature a / b^2 at the ends
  // of the long axis) turns at 70 deg/s at most.
  const double a = std::max(layout.walk_x, layout.walk_y),
               b = std::min(layout.walk_x, layout.walk_y);
  s.speed_mps = std::min(uniform(rng, 0.5, 1.5), 70.0 * kRadiansPerDegree * b * b / a);
  const double height = std::min(uniform(rng, 1.1, 1.8), layout.height - 0.5);
  s.scenario.path = loop_path(ellipse(layout.walk_x, layout.walk_y), s.speed_mps, height, s, rng,
                              uniform(rng, 0.1, 0.4));
  s.scenario.scene->sky_intensity = 120.0f;  // nothing is open to the sky indoors
}

}  // namespace

std::string_view environment_name(Environment e) {
  return e == Environment::kCityBlock ? "city_block" : "room";
}

std::string_view mounting_name(Mounting m) {
  switch (m) {
    case Mounting::kForward:
      return "forward";
    case Mounting::kLeft:
      return "left";
    case Mounting::kRight:
      return "right";
    case Mounting::kBackward:
      return "backward";
  }
  return "";
}

int RandomSequence::frame_count() const {
  return static_cast<int>(std::floor(scenario.duration_s * fps));
}

RandomSequence make_random_sequence(unsigned seed, const std::vector<std::string>& texture_files,
                                    int texture_side) {
  // The seed is mixed first, so that neighbouring seeds draw unrelated sequences.
  std::seed_seq mix{seed, 0x5eedu, 0xc0beu};
  std::mt19937 rng(mix);
  RandomSequence s;
  s.seed = seed;
  s.environment = chance(rng, 0.7) ? Environment::kCityBlock : Environment::kRoom;
  const double mounting_draw = uniform(rng, 0.0, 1.0);
  s.mounting = mounting_draw < 0.4   ? Mounting::kForward
               : mounting_draw < 0.6 ? Mounting::kLeft
               : mounting_draw < 0.8 ? Mounting::kRight
                                     : Mounting::kBackward;
  s.pitch_rad =
      (chance(rng, 0.5) ? uniform(rng, -40.0, 40.0) : uniform(rng, -8.0, 8.0)) * kRadiansPerDegree;
  s.roll_rad =
      (chance(rng, 0.3) ? uniform(rng, -30.0, 30.0) : uniform(rng, -4.0, 4.0)) * kRadiansPerDegree;
  const double fps_choices[] = {10.0, 15.0, 20.0, 25.0, 30.0};
  s.fps = fps_choices[std::uniform_int_distribution<int>(0, 4)(rng)];
  double duration = uniform(rng, 20.0, 45.0);
  // Laps of the loop within the sequence: past the start again (a revisit) or not.
  const bool revisit = chance(rng, 0.7);
  const double laps = revisit ? uniform(rng, 1.1, 1.3) : uniform(rng, 0.6, 0.9);

  s.scenario.kind = ScenarioKind::kRoom;  // not a built-in scenario; the field is unused
  s.scenario.scene = std::make_shared<Scene>();
  s.scenario.loops = true;
  // Textures from a stream of their own: the rest of the draw does not depend on which
  // photographs are installed.
  std::seed_seq texture_mix{seed, 0x7e47u, 0xc0beu};
  std::mt19937 texture_rng(texture_mix);
  s.scenario.scene->textures = random_scene_textures(
      texture_files, s.environment == Environment::kRoom ? 9 : 12, texture_rng, texture_side);
  if (s.environment == Environment::kCityBlock) {
    s.scenario.scene->textures.emplace_back(
        procedural_texture(texture_side, texture_rng()));  // the ground
    add_city_block_sequence(s, rng, duration, laps);
  } else {
    add_room_sequence(s, rng);
  }
  s.loop_time_s = s.scenario.path->duration();
  s.scenario.duration_s = duration;
  s.peak_turn_rate_rad_s = peak_turn_rate(*s.scenario.path, s.scenario.duration_s);

  s.effects = random_effects(rng, s.scenario.duration_s);
  s.render.supersampling = 1;
  s.render.vignetting = s.effects.vignetting;
  s.render.noise_sigma = s.effects.noise_sigma;
  s.render.motion_blur_samples = s.effects.motion_blur_samples;
  s.render.exposure_s = s.effects.exposure_s;
  s.render.rolling_shutter_s = s.effects.rolling_shutter_s;
  return s;
}

std::string random_sequence_json(const RandomSequence& s) {
  std::ostringstream j;
  j << std::setprecision(6);
  const CameraEffects& e = s.effects;
  j << "{\"seed\": " << s.seed << ", \"environment\": \"" << environment_name(s.environment)
    << "\", \"mounting\": \"" << mounting_name(s.mounting)
    << "\", \"pitch_deg\": " << s.pitch_rad / kRadiansPerDegree
    << ", \"roll_deg\": " << s.roll_rad / kRadiansPerDegree << ", \"speed_mps\": " << s.speed_mps
    << ", \"fps\": " << s.fps << ", \"duration_s\": " << s.duration_s()
    << ", \"frames\": " << s.frame_count() << ", \"loop_time_s\": " << s.loop_time_s
    << ", \"peak_turn_rate_deg_s\": " << s.peak_turn_rate_rad_s / kRadiansPerDegree
    << ", \"surfaces\": " << s.scenario.scene->quads.size()
    << ", \"textures\": " << s.scenario.scene->textures.size()
    << ", \"revisits\": " << (s.revisits() ? "true" : "false");
  if (s.revisits()) {
    j << ", \"revisit\": {\"first_s\": [0, " << s.duration_s() - s.loop_time_s
      << "], \"again_s\": [" << s.loop_time_s << ", " << s.duration_s() << "]}";
  }
  j << ", \"effects\": {\"exposure_wave\": " << e.exposure.wave_amplitude
    << ", \"exposure_wave_period_s\": " << e.exposure.wave_period_s << ", \"gain_steps\": [";
  for (size_t i = 0; i < e.exposure.steps.size(); ++i) {
    const GainStep& g = e.exposure.steps[i];
    j << (i ? ", " : "") << "{\"time_s\": " << g.time_s << ", \"factor\": " << g.factor
      << ", \"settle_s\": " << g.settle_s << "}";
  }
  j << "], \"gamma\": " << e.gamma << ", \"motion_blur_samples\": " << e.motion_blur_samples
    << ", \"exposure_s\": " << e.exposure_s << ", \"rolling_shutter_s\": " << e.rolling_shutter_s
    << ", \"noise_sigma\": " << e.noise_sigma << ", \"jpeg_quality\": " << e.jpeg_quality
    << ", \"vignetting\": " << e.vignetting << "}}";
  return j.str();
}

}  // namespace cubemap_slam::synth
