#include "cubemap_slam/synth/random_scenes.h"

#include <algorithm>
#include <cmath>

namespace cubemap_slam::synth {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kCarTexel = 0.01;

int facade_texture(const Scene& scene, std::mt19937& rng) {
  // The last texture is the ground's.
  const int n = static_cast<int>(scene.textures.size());
  return std::uniform_int_distribution<int>(0, std::max(0, n - 2))(rng);
}

// Buildings along one side (s = +1: left of a -> b, -1: right) of the street a -> b.
// `inner_half`: the block's half extent across this street (inner buildings stop short of the
// middle, so that none reaches the street beyond).
void add_street_side(Scene& scene, const Vector3d& a, const Vector3d& b, int s,
                     const CityBlockLayout& layout, double inner_half, std::mt19937& rng) {
  const Vector3d dir = (b - a).normalized();
  const Vector3d side(-dir.y(), dir.x(), 0.0);
  const double length = (b - a).norm();
  const double yaw = std::atan2(dir.y(), dir.x());
  // Up to the cross streets' building lines.
  const double first = layout.setback, last = length - layout.setback;
  double along = first + uniform(rng, 0.0, 2.0);
  while (along < last - 3.0) {
    const double width = std::min(uniform(rng, 4.0, 18.0), last - along);
    const double draw = uniform(rng, 0.0, 1.0);
    if (draw < 0.12) {  // an alley or an empty lot
      along += uniform(rng, 4.0, 10.0);
      continue;
    }
    const double front = layout.setback + (uniform(rng, 0.0, 1.0) < 0.3 ? uniform(rng, 0, 2.5) : 0);
    const double depth_draw = uniform(rng, 5.0, 12.0);
    const double depth = s > 0 ? std::min(depth_draw, inner_half - front - 0.3) : depth_draw;
    const double height = uniform(rng, 3.0, 25.0);
    const Vector3d centre = a + dir * (along + width / 2) + side * (s * (front + depth / 2));
    scene.add_box(centre + Vector3d(0, 0, height / 2), Vector3d(width / 2, depth / 2, height / 2),
                  yaw, facade_texture(scene, rng), kFacadeTexel * uniform(rng, 0.7, 1.4), -1, false,
                  static_cast<float>(uniform(rng, 0.75, 1.15)));
    along += width + uniform(rng, 0.3, 5.0);
  }
  // Parked boxes (car sized) along the kerb, clear of the crossings.
  const double kerb = layout.setback - 1.3;
  for (double slot = layout.setback + 4.0; slot + 6.0 < length - layout.setback - 4.0;
       slot += 6.0) {
    if (uniform(rng, 0.0, 1.0) >= layout.parked_share) continue;
    const Vector3d centre = a + dir * (slot + 3.0) + side * (s * kerb) + Vector3d(0, 0, 0.75);
    scene.add_box(centre, Vector3d(2.2, 0.9, 0.75), yaw + uniform(rng, -0.05, 0.05),
                  facade_texture(scene, rng), kCarTexel, -1, false,
                  static_cast<float>(uniform(rng, 0.5, 1.2)));
  }
}

}  // namespace

void add_city_block(Scene& scene, const CityBlockLayout& layout, std::mt19937& rng) {
  const double hx = layout.half_x, hy = layout.half_y;
  TexturedQuad ground;
  const double margin = 45.0;
  ground.origin = Vector3d(-hx - margin, -hy - margin, 0.0);
  ground.size_u = 2 * (hx + margin);
  ground.size_v = 2 * (hy + margin);
  ground.texture = static_cast<int>(scene.textures.size()) - 1;
  ground.texel_size = kGroundTexel;
  scene.add_quad(ground);
  const std::vector<Vector3d> corners = {Vector3d(-hx, -hy, 0), Vector3d(hx, -hy, 0),
                                         Vector3d(hx, hy, 0), Vector3d(-hx, hy, 0)};
  for (int i = 0; i < 4; ++i) {
    // Counter-clockwise: the block is on the left of each street, the outer side on the right.
    const double inner_half = i % 2 == 0 ? hy : hx;
    add_street_side(scene, corners[i], corners[(i + 1) % 4], +1, layout, inner_half, rng);
    add_street_side(scene, corners[i], corners[(i + 1) % 4], -1, layout, inner_half, rng);
  }
}

void add_random_room(Scene& scene, const RoomLayout& r, std::mt19937& rng) {
  const int n = static_cast<int>(scene.textures.size());
  std::uniform_int_distribution<int> pick(0, n - 1);
  const double texel = uniform(rng, 0.008, 0.018);
  auto quad = [&](const Vector3d& o, const Vector3d& u, const Vector3d& v, double su, double sv,
                  float gain, float offset) {
    TexturedQuad q = textured_rectangle(o, u, v, su, sv, pick(rng), texel);
    q.gain = gain;
    q.offset = offset;
    scene.add_quad(q);
  };
  const double hx = r.half_x, hy = r.half_y, h = r.height;
  const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();
  quad(Vector3d(-hx, -hy, 0), X, Y, 2 * hx, 2 * hy, 1.0f, 0.0f);  // floor
  quad(Vector3d(-hx, -hy, h), X, Y, 2 * hx, 2 * hy, static_cast<float>(uniform(rng, 0.7, 1.1)),
       0.0f);  // ceiling
  // Walls: origin, direction along the wall, inward normal, length.
  struct Wall {
    Vector3d origin, along, inward;
    double length;
  };
  const Wall walls[4] = {{Vector3d(-hx, -hy, 0), X, Y, 2 * hx},
                         {Vector3d(-hx, hy, 0), X, -Y, 2 * hx},
                         {Vector3d(-hx, -hy, 0), Y, X, 2 * hy},
                         {Vector3d(hx, -hy, 0), Y, -X, 2 * hy}};
  for (const Wall& w : walls) quad(w.origin, w.along, Z, w.length, h, 1.0f, 0.0f);
  // Windows (bright, constant) and a door (dark), a centimetre in front of their walls.
  const int windows = std::uniform_int_distribution<int>(1, 4)(rng);
  for (int k = 0; k <= windows; ++k) {
    const Wall& w = walls[std::uniform_int_distribution<int>(0, 3)(rng)];
    const bool door = k == windows;
    const double width = door ? 0.9 : uniform(rng, 0.6, std::min(2.0, w.length / 3));
    const double tall = door ? std::min(2.1, h - 0.2) : uniform(rng, 0.6, std::min(1.6, h - 1.3));
    const double bottom = door ? 0.0 : uniform(rng, 0.7, h - tall - 0.2);
    const double start = uniform(rng, 0.2, w.length - width - 0.2);
    quad(w.origin + w.along * start + w.inward * 0.01 + Z * bottom, w.along, Z, width, tall, 0.0f,
         static_cast<float>(door ? uniform(rng, 35, 80) : uniform(rng, 225, 250)));
  }
  // Furniture: boxes that keep 0.5 m clear of the walk's ellipse.
  const int pieces = std::uniform_int_distribution<int>(3, 9)(rng);
  const auto clear_of_walk = [&](const Vector2d& c, double radius) {
    for (int i = 0; i < 72; ++i) {
      const double a = 2 * M_PI * i / 72;
      if ((Vector2d(r.walk_x * std::cos(a), r.walk_y * std::sin(a)) - c).norm() < radius + 0.5)
        return false;
    }
    return true;
  };
  int placed = 0;
  for (int attempt = 0; attempt < 200 && placed < pieces; ++attempt) {
    const Vector3d half(uniform(rng, 0.2, 0.9), uniform(rng, 0.2, 0.6), uniform(rng, 0.2, 1.0));
    const double yaw = uniform(rng, 0.0, 1.0) < 0.6 ? 0.0 : uniform(rng, -0.8, 0.8);
    const double reach = half.head<2>().norm();
    const Vector2d c(uniform(rng, -hx + reach, hx - reach), uniform(rng, -hy + reach, hy - reach));
    if (reach >= std::min(hx, hy) || !clear_of_walk(c, reach)) continue;
    scene.add_box(Vector3d(c.x(), c.y(), half.z()), half, yaw, pick(rng), texel, -1, false,
                  static_cast<float>(uniform(rng, 0.6, 1.2)));
    ++placed;
  }
}

}  // namespace cubemap_slam::synth
