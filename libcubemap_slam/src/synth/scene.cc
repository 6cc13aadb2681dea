#include "cubemap_slam/synth/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace cubemap_slam::synth {

void Scene::add_box(const Eigen::Vector3d& c, const Eigen::Vector3d& h, double yaw, int texture,
                    double texel_size, int motion, bool with_bottom, float gain) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d x = r.col(0), y = r.col(1), z = r.col(2);
  auto face = [&](const Eigen::Vector3d& corner, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                  double su, double sv) {
    TexturedQuad q;
    q.origin = corner;
    q.axis_u = u;
    q.axis_v = v;
    q.size_u = su;
    q.size_v = sv;
    q.texture = texture;
    q.texel_size = texel_size;
    q.motion = motion;
    q.gain = gain;
    q.one_sided = true;
    add_quad(q);
  };
  // u x v is the outward normal of every face.
  const Eigen::Vector3d lo = c - h.x() * x - h.y() * y - h.z() * z;
  face(lo, x, z, 2 * h.x(), 2 * h.z());                   // -y side
  face(lo + 2 * h.y() * y, z, x, 2 * h.z(), 2 * h.x());   // +y side
  face(lo, z, y, 2 * h.z(), 2 * h.y());                   // -x side
  face(lo + 2 * h.x() * x, y, z, 2 * h.y(), 2 * h.z());   // +x side
  face(lo + 2 * h.z() * z, x, y, 2 * h.x(), 2 * h.y());   // top
  if (with_bottom) face(lo, y, x, 2 * h.y(), 2 * h.x());  // bottom
}

Scene::Snapshot Scene::snapshot(double time, const Eigen::Vector3d& viewpoint) const {
  Snapshot s;
  s.viewpoint_ = viewpoint;
  s.box_min_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  s.box_max_ = -s.box_min_;
  std::vector<cubemap::Rigid3d> poses;
  for (const auto& motion : motions) poses.push_back(motion(time));
  for (const TexturedQuad& q : quads) {
    Snapshot::Plane p;
    Eigen::Vector3d origin;
    if (q.motion >= 0) {
      const cubemap::Rigid3d& pose = poses.at(q.motion);
      origin = pose * q.origin;
      p.axis_u = pose.rotation * q.axis_u;
      p.axis_v = pose.rotation * q.axis_v;
    } else {
      origin = q.origin;
      p.axis_u = q.axis_u;
      p.axis_v = q.axis_v;
    }
    p.normal = p.axis_u.cross(p.axis_v).normalized();
    p.distance = (origin - viewpoint).dot(p.normal);
    if (q.one_sided && p.distance >= 0.0) continue;  // seen from behind: hidden
    p.viewpoint_u = (viewpoint - origin).dot(p.axis_u);
    p.viewpoint_v = (viewpoint - origin).dot(p.axis_v);
    // Closest point of the rectangle to the viewpoint.
    const double cu = std::clamp(p.viewpoint_u, 0.0, q.size_u);
    const double cv = std::clamp(p.viewpoint_v, 0.0, q.size_v);
    p.nearest = (origin + cu * p.axis_u + cv * p.axis_v - viewpoint).norm();
    const Eigen::Vector3d du = q.size_u * p.axis_u, dv = q.size_v * p.axis_v;
    for (const Eigen::Vector3d& corner : std::array<Eigen::Vector3d, 4>{
             origin, Eigen::Vector3d(origin + du), Eigen::Vector3d(origin + dv),
             Eigen::Vector3d(origin + du + dv)}) {
      s.box_min_ = s.box_min_.cwiseMin(corner);
      s.box_max_ = s.box_max_.cwiseMax(corner);
    }
    p.size_u = q.size_u;
    p.size_v = q.size_v;
    p.inverse_texel = 1.0 / q.texel_size;
    p.texture = &textures.at(q.texture);
    p.gain = q.gain;
    p.offset = q.offset;
    s.planes_.push_back(p);
  }
  std::sort(
      s.planes_.begin(), s.planes_.end(),
      [](const Snapshot::Plane& a, const Snapshot::Plane& b) { return a.nearest < b.nearest; });
  return s;
}

bool Scene::Snapshot::lands_inside(const Plane& p, const Eigen::Vector3d& direction, double t,
                                   double* a, double* b) const {
  if (!(t > 1e-3)) return false;
  *a = p.viewpoint_u + t * direction.dot(p.axis_u);
  if (*a < 0.0 || *a > p.size_u) return false;
  *b = p.viewpoint_v + t * direction.dot(p.axis_v);
  return *b >= 0.0 && *b <= p.size_v;
}

bool Scene::Snapshot::cast(const Eigen::Vector3d& direction, double angular_size, int* hint,
                           RayHit* hit) const {
  double best = std::numeric_limits<double>::infinity();
  int best_index = -1;
  double best_a = 0, best_b = 0, best_cos = 1;
  double a, b;
  const int n = static_cast<int>(planes_.size());
  // The ray meets plane p at t = distance / denom, denom = direction . normal.
  if (*hint >= 0 && *hint < n) {
    const Plane& p = planes_[*hint];
    const double denom = direction.dot(p.normal);
    if (std::abs(denom) >= 1e-9 && lands_inside(p, direction, p.distance / denom, &a, &b)) {
      best = p.distance / denom, best_index = *hint, best_a = a, best_b = b,
      best_cos = std::abs(denom);
    }
  }
  // Where the ray leaves the bounds of the scene: no plane lies beyond.
  double exit = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const double d = direction(axis);
    if (d > 1e-12) exit = std::min(exit, (box_max_(axis) - viewpoint_(axis)) / d);
    if (d < -1e-12) exit = std::min(exit, (box_min_(axis) - viewpoint_(axis)) / d);
  }
  for (int k = 0; k < n; ++k) {
    const Plane& p = planes_[k];
    if (p.nearest >= best || p.nearest > exit) break;  // the rest are farther still
    if (k == best_index) continue;
    const double denom = direction.dot(p.normal);
    if (std::abs(denom) < 1e-9) continue;
    const double t = p.distance / denom;
    if (!(t < best) || !lands_inside(p, direction, t, &a, &b)) continue;
    best = t, best_index = k, best_a = a, best_b = b, best_cos = std::abs(denom);
  }
  *hint = best_index;
  if (best_index < 0) return false;
  const Plane& plane = planes_[best_index];
  hit->distance = best;
  const double footprint = angular_size * best / std::max(best_cos, 0.05) * plane.inverse_texel;
  const float value = plane.gain == 0.0f
                          ? 0.0f
                          : plane.texture->sample(best_a * plane.inverse_texel,
                                                  best_b * plane.inverse_texel, footprint);
  hit->intensity = plane.gain * value + plane.offset;
  return true;
}

}  // namespace cubemap_slam::synth
