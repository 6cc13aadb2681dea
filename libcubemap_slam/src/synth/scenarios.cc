#include "cubemap_slam/synth/scenarios.h"

#include <cmath>
#include <random>

namespace cubemap_slam::synth {
namespace {

using Eigen::Vector3d;

constexpr double kWallTexel = 0.012;  // metres per texel indoors

// (x, y, z, cos yaw, sin yaw, pitch, roll): the heading as a unit vector, so that closed
// loops that turn through 2 pi stay periodic.
Eigen::VectorXd pose_vector(const Vector3d& p, double yaw, double pitch = 0.0, double roll = 0.0) {
  Eigen::VectorXd v(7);
  v << p.x(), p.y(), p.z(), std::cos(yaw), std::sin(yaw), pitch, roll;
  return v;
}

int texture_count(const Scene& scene) { return static_cast<int>(scene.textures.size()); }

void add_room(Scene& scene, std::mt19937& rng) {
  const int n = texture_count(scene);
  std::uniform_int_distribution<int> pick(0, n - 1);
  auto wall = [&](const Vector3d& o, const Vector3d& u, const Vector3d& v, double su, double sv) {
    scene.add_quad(textured_rectangle(o, u, v, su, sv, pick(rng), kWallTexel));
  };
  const double hx = 4.0, hy = 3.0, h = 3.0;
  wall(Vector3d(-hx, -hy, 0), Vector3d::UnitX(), Vector3d::UnitY(), 2 * hx, 2 * hy);  // floor
  wall(Vector3d(-hx, -hy, h), Vector3d::UnitX(), Vector3d::UnitY(), 2 * hx, 2 * hy);  // ceiling
  wall(Vector3d(-hx, -hy, 0), Vector3d::UnitX(), Vector3d::UnitZ(), 2 * hx, h);
  wall(Vector3d(-hx, hy, 0), Vector3d::UnitX(), Vector3d::UnitZ(), 2 * hx, h);
  wall(Vector3d(-hx, -hy, 0), Vector3d::UnitY(), Vector3d::UnitZ(), 2 * hy, h);
  wall(Vector3d(hx, -hy, 0), Vector3d::UnitY(), Vector3d::UnitZ(), 2 * hy, h);
  // Furniture along the walls and a table in the middle.
  scene.add_box(Vector3d(-3.2, 2.3, 0.45), Vector3d(0.6, 0.4, 0.45), 0.0, pick(rng), kWallTexel);
  scene.add_box(Vector3d(3.3, -2.0, 0.9), Vector3d(0.4, 0.8, 0.9), 0.0, pick(rng), kWallTexel);
  scene.add_box(Vector3d(1.5, 2.4, 0.6), Vector3d(0.9, 0.35, 0.6), 0.0, pick(rng), kWallTexel);
  scene.add_box(Vector3d(0.0, 0.0, 0.38), Vector3d(0.7, 0.45, 0.38), 0.3, pick(rng), kWallTexel);
  scene.add_box(Vector3d(-2.8, -2.4, 0.3), Vector3d(0.35, 0.35, 0.3), 0.5, pick(rng), kWallTexel);
}

// A closed loop around an ellipse in the room, looking along the way with some sway.
std::shared_ptr<CameraPath> room_path(double duration) {
  std::vector<Eigen::VectorXd> control;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Vector3d p(2.3 * std::cos(a), 1.5 * std::sin(a), 1.5 + 0.08 * std::sin(3 * a));
    const double heading = std::atan2(1.5 * std::cos(a), -2.3 * std::sin(a));
    control.push_back(pose_vector(p, heading + 0.35 * std::sin(2 * a), 0.08 * std::sin(5 * a),
                                  0.04 * std::cos(3 * a)));
  }
  return std::make_shared<CameraPath>(CubicBSpline(control, true), duration / n);
}

// A second walk through the room: the other way round, on a smaller ellipse off the centre,
// lower, with more sway (what a later visit of the same place looks like).
std::shared_ptr<CameraPath> room_second_path(double duration) {
  std::vector<Eigen::VectorXd> control;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double a = -2 * M_PI * i / n;
    const Vector3d p(0.3 + 1.5 * std::cos(a), -0.2 + 0.9 * std::sin(a),
                     1.25 + 0.1 * std::sin(2 * a));
    const double heading = std::atan2(-0.9 * std::cos(a), 1.5 * std::sin(a));
    control.push_back(pose_vector(p, heading + 0.5 * std::sin(3 * a), 0.1 * std::sin(4 * a),
                                  0.06 * std::cos(2 * a)));
  }
  return std::make_shared<CameraPath>(CubicBSpline(control, true), duration / n);
}

// A closed loop through `points`, heading along the local direction of the polygon.
std::shared_ptr<CameraPath> loop_path(const std::vector<Vector3d>& points, double yaw_offset,
                                      double duration, double wobble) {
  const int n = static_cast<int>(points.size());
  std::vector<Eigen::VectorXd> control;
  for (int i = 0; i < n; ++i) {
    const Vector3d tangent = points[(i + 1) % n] - points[(i + n - 1) % n];
    const double heading = std::atan2(tangent.y(), tangent.x());
    control.push_back(pose_vector(points[i], heading + yaw_offset, wobble * std::sin(1.7 * i),
                                  0.5 * wobble * std::cos(2.3 * i)));
  }
  return std::make_shared<CameraPath>(CubicBSpline(control, true), duration / n);
}

// The ground, with a procedural texture (the last ones are procedural): fine detail near
// the camera.
void add_ground(Scene& scene, double half_x, double half_y, int texture) {
  TexturedQuad ground;
  ground.origin = Vector3d(-half_x, -half_y, 0.0);
  ground.size_u = 2 * half_x;
  ground.size_v = 2 * half_y;
  ground.texture = texture;
  ground.texel_size = kGroundTexel;
  scene.add_quad(ground);
}

// Buildings along both sides of the segment a -> b, `setback` metres from it.
void add_buildings_along(Scene& scene, const Vector3d& a, const Vector3d& b, double setback,
                         std::mt19937& rng, bool both_sides) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, texture_count(scene) - 1);
  const Vector3d dir = (b - a).normalized();
  const Vector3d side(-dir.y(), dir.x(), 0.0);
  const double length = (b - a).norm();
  const double yaw = std::atan2(dir.y(), dir.x());
  for (int s = both_sides ? -1 : 1; s <= 1; s += 2) {
    // Keep clear of the cross streets at both ends (their own setback and a pavement).
    const double first = setback + 2.0, last = length - setback - 2.0;
    double along = first;
    while (along < last - 4.0) {
      const double width = std::min(6.0 + 8.0 * unit(rng), last - along);
      const double depth = 5.0 + 5.0 * unit(rng);
      const double height = 4.0 + 10.0 * unit(rng);
      const Vector3d centre = a + dir * (along + width / 2) + side * (s * (setback + depth / 2));
      scene.add_box(centre + Vector3d(0, 0, height / 2), Vector3d(width / 2, depth / 2, height / 2),
                    yaw, pick(rng), kFacadeTexel);
      along += width + 1.0 + 3.0 * unit(rng);
    }
  }
}

Scenario room_scenario(ScenarioKind kind, unsigned seed, bool photos, int walk) {
  Scenario s{kind, std::make_shared<Scene>(), nullptr, 20.0, true};
  s.scene->textures = load_scene_textures(8, seed, photos);
  std::mt19937 rng(seed);
  add_room(*s.scene, rng);
  s.scene->sky_intensity = 120.0f;
  if (kind == ScenarioKind::kDynamicRoom) {
    std::uniform_int_distribution<int> pick(0, texture_count(*s.scene) - 1);
    for (int k = 0; k < 3; ++k) {
      const double phase = 2.1 * k;
      const Vector3d start(-1.5 + 1.5 * k, -0.6 + 0.6 * k, 0.35);
      s.scene->motions.push_back([start, phase, k](double t) {
        const Vector3d offset(1.2 * std::sin(0.6 * t + phase), 0.8 * std::cos(0.45 * t + phase),
                              0.0);
        return cubemap::Rigid3d(
            Eigen::Quaterniond(Eigen::AngleAxisd(0.4 * t + k, Vector3d::UnitZ())), start + offset);
      });
      s.scene->add_box(Vector3d::Zero(), Vector3d(0.3, 0.3, 0.35), 0.0, pick(rng), kWallTexel, k,
                       true);
    }
  }
  s.path = walk == 1 ? room_path(s.duration_s) : room_second_path(s.duration_s);
  return s;
}

Scenario rotation_scenario(unsigned seed, bool photos) {
  Scenario s{ScenarioKind::kRotation, std::make_shared<Scene>(), nullptr, 16.0, true};
  s.scene->textures = load_scene_textures(8, seed, photos);
  std::mt19937 rng(seed);
  add_ground(*s.scene, 40, 40, texture_count(*s.scene) - 1);
  // A courtyard: buildings around a 24 x 24 m square.
  const std::vector<Vector3d> corners = {Vector3d(-14, -14, 0), Vector3d(14, -14, 0),
                                         Vector3d(14, 14, 0), Vector3d(-14, 14, 0)};
  for (int i = 0; i < 4; ++i)
    add_buildings_along(*s.scene, corners[i], corners[(i + 1) % 4], 1.0, rng, false);
  s.scene->sky_intensity = 215.0f;
  // Small circle, fast yaw swings (peak about 150 deg/s).
  std::vector<Eigen::VectorXd> control;
  const int n = 32;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Vector3d p(1.2 * std::cos(a), 1.2 * std::sin(a), 1.6);
    control.push_back(
        pose_vector(p, a + 1.1 * std::sin(4 * a), 0.1 * std::sin(3 * a), 0.05 * std::sin(5 * a)));
  }
  s.path = std::make_shared<CameraPath>(CubicBSpline(control, false), s.duration_s / (n - 3));
  s.loops = false;
  return s;
}

Scenario block_scenario(ScenarioKind kind, unsigned seed, bool photos) {
  Scenario s{kind, std::make_shared<Scene>(), nullptr, 0.0, true};
  s.scene->textures = load_scene_textures(10, seed, photos);
  std::mt19937 rng(seed);
  const bool small = kind == ScenarioKind::kSmallBlock;
  const double hx = small ? 20.0 : 40.0, hy = small ? 12.0 : 25.0;
  add_ground(*s.scene, hx + 40, hy + 40, texture_count(*s.scene) - 1);
  const std::vector<Vector3d> corners = {Vector3d(-hx, -hy, 0), Vector3d(hx, -hy, 0),
                                         Vector3d(hx, hy, 0), Vector3d(-hx, hy, 0)};
  for (int i = 0; i < 4; ++i)
    add_buildings_along(*s.scene, corners[i], corners[(i + 1) % 4], 6.0, rng, true);
  s.scene->sky_intensity = 220.0f;
  // Control points every ~5 m around the rectangle (corners round off).
  std::vector<Vector3d> points;
  for (int i = 0; i < 4; ++i) {
    const Vector3d a = corners[i], b = corners[(i + 1) % 4];
    const int steps = static_cast<int>((b - a).norm() / 5.0);
    for (int k = 0; k < steps; ++k)
      points.push_back(a + (b - a) * (static_cast<double>(k) / steps) + Vector3d(0, 0, 1.6));
  }
  const double perimeter = 2 * (2 * hx + 2 * hy);
  const double speed = 5.0;  // m/s
  const double loop_time = perimeter / speed;
  s.path = loop_path(points, kind == ScenarioKind::kBlockLeft ? M_PI / 2 : 0.0, loop_time, 0.01);
  s.duration_s = 1.15 * loop_time;  // past the start again: a revisit for loop closure
  return s;
}

Scenario straight_scenario(unsigned seed, bool photos) {
  Scenario s{ScenarioKind::kStraight, std::make_shared<Scene>(), nullptr, 25.0, false};
  s.scene->textures = load_scene_textures(10, seed, photos);
  std::mt19937 rng(seed);
  add_ground(*s.scene, 130, 30, texture_count(*s.scene) - 1);
  add_buildings_along(*s.scene, Vector3d(-110, 0, 0), Vector3d(110, 0, 0), 6.0, rng, true);
  s.scene->sky_intensity = 220.0f;
  std::vector<Eigen::VectorXd> control;
  const double speed = 8.0;
  for (int i = -1; i <= 26; ++i) {
    control.push_back(pose_vector(Vector3d(-100 + speed * i, 0.3 * std::sin(0.7 * i), 1.6),
                                  0.02 * std::sin(0.9 * i), 0.01 * std::sin(1.3 * i)));
  }
  s.path = std::make_shared<CameraPath>(CubicBSpline(control, false), 1.0);
  return s;
}

// The straight street's path and ground; buildings along [-110, -30] m, the same ones again
// along [0, 80] m (110 m on), others between and after.
Scenario twin_street_scenario(unsigned seed, bool photos) {
  Scenario s = straight_scenario(seed, photos);
  s.kind = ScenarioKind::kTwinStreet;
  s.scene->quads.resize(1);  // the ground only
  std::mt19937 rng(seed + 1);
  add_buildings_along(*s.scene, Vector3d(-110, 0, 0), Vector3d(-30, 0, 0), 6.0, rng, true);
  const size_t twins = s.scene->quads.size();
  for (size_t i = 1; i < twins; ++i) {
    TexturedQuad copy = s.scene->quads[i];
    copy.origin.x() += 110.0;
    s.scene->add_quad(copy);
  }
  add_buildings_along(*s.scene, Vector3d(-30, 0, 0), Vector3d(0, 0, 0), 6.0, rng, true);
  add_buildings_along(*s.scene, Vector3d(80, 0, 0), Vector3d(110, 0, 0), 6.0, rng, true);
  return s;
}

}  // namespace

std::string_view scenario_name(ScenarioKind kind) {
  switch (kind) {
    case ScenarioKind::kRoom:
      return "room";
    case ScenarioKind::kDynamicRoom:
      return "dynamic_room";
    case ScenarioKind::kRotation:
      return "rotation";
    case ScenarioKind::kBlockForward:
      return "block_forward";
    case ScenarioKind::kBlockLeft:
      return "block_left";
    case ScenarioKind::kStraight:
      return "straight";
    case ScenarioKind::kSmallBlock:
      return "small_block";
    case ScenarioKind::kTwinStreet:
      return "twin_street";
  }
  return "";
}

std::vector<ScenarioKind> all_scenarios() {
  return {ScenarioKind::kRoom,         ScenarioKind::kDynamicRoom, ScenarioKind::kRotation,
          ScenarioKind::kBlockForward, ScenarioKind::kBlockLeft,   ScenarioKind::kStraight,
          ScenarioKind::kSmallBlock,   ScenarioKind::kTwinStreet};
}

std::optional<ScenarioKind> scenario_from_name(std::string_view name) {
  for (ScenarioKind kind : all_scenarios()) {
    if (scenario_name(kind) == name) return kind;
  }
  return std::nullopt;
}

Scenario make_scenario(ScenarioKind kind, unsigned seed, bool use_photographs, int walk) {
  const bool room = kind == ScenarioKind::kRoom || kind == ScenarioKind::kDynamicRoom;
  if (walk != 1 && !(room && walk == 2))
    throw std::invalid_argument("walk " + std::to_string(walk) + " is not one of " +
                                std::string(scenario_name(kind)) + "'s (1; the rooms also have 2)");
  switch (kind) {
    case ScenarioKind::kRoom:
    case ScenarioKind::kDynamicRoom:
      return room_scenario(kind, seed, use_photographs, walk);
    case ScenarioKind::kRotation:
      return rotation_scenario(seed, use_photographs);
    case ScenarioKind::kBlockForward:
    case ScenarioKind::kBlockLeft:
    case ScenarioKind::kSmallBlock:
      return block_scenario(kind, seed, use_photographs);
    case ScenarioKind::kStraight:
      return straight_scenario(seed, use_photographs);
    case ScenarioKind::kTwinStreet:
      return twin_street_scenario(seed, use_photographs);
  }
  throw std::invalid_argument("unknown scenario");
}

}  // namespace cubemap_slam::synth
