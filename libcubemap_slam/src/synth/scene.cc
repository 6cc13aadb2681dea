#include "cubemap_slam/synth/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace cubemap_slam::synth {

TexturedQuad textured_rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u,
                                const Eigen::Vector3d& axis_v, double size_u, double size_v,
                                int texture, double texel_size) {
  TexturedQuad q;
  q.origin = origin;
  q.axis_u = axis_u;
  q.axis_v = axis_v;
  q.size_u = size_u;
  q.size_v = size_v;
  q.texture = texture;
  q.texel_size = texel_size;
  return q;
}

void Scene::add_box(const Eigen::Vector3d& c, const Eigen::Vector3d& h, double yaw, int texture,
                    double texel_size, int motion, bool with_bottom, float gain) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d x = r.col(0), y = r.col(1), z = r.col(2);
  auto face = [&](const Eigen::Vector3d& corner, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                  double su, double sv) {
    TexturedQuad q = textured_rectangle(corner, u, v, su, sv, texture, texel_size);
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

Scene::Snapshot Scene::snapshot(double time, const Eigen::Vector3d& viewpoint, bool accelerate,
                                double margin) const {
  Snapshot s;
  s.viewpoint_ = viewpoint;
  s.margin_ = margin;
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
    // Seen from behind from every viewpoint within the margin: hidden.
    if (q.one_sided && p.distance >= margin) continue;
    p.one_sided = q.one_sided;
    p.viewpoint_u = (viewpoint - origin).dot(p.axis_u);
    p.viewpoint_v = (viewpoint - origin).dot(p.axis_v);
    // Closest point of the rectangle to the viewpoint.
    const double cu = std::clamp(p.viewpoint_u, 0.0, q.size_u);
    const double cv = std::clamp(p.viewpoint_v, 0.0, q.size_v);
    p.nearest = (origin + cu * p.axis_u + cv * p.axis_v - viewpoint).norm() - margin;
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
  // Bounding spheres of the rectangles, relative to the viewpoint: the centre is at
  // (size_u / 2 - viewpoint_u) axis_u + (size_v / 2 - viewpoint_v) axis_v + distance normal.
  std::vector<double> radii;
  std::vector<Eigen::Vector3d> centres;
  for (const Snapshot::Plane& p : s.planes_) {
    centres.push_back((0.5 * p.size_u - p.viewpoint_u) * p.axis_u +
                      (0.5 * p.size_v - p.viewpoint_v) * p.axis_v + p.distance * p.normal);
    // From a viewpoint up to `margin` away the rectangle lies in a sphere that much larger.
    radii.push_back(0.5 * std::hypot(p.size_u, p.size_v) + margin);
  }
  if (accelerate) s.build_bins(radii, centres);
  return s;
}

Scene::Snapshot Scene::Snapshot::seen_from(const Eigen::Vector3d& viewpoint) const {
  const Eigen::Vector3d d = viewpoint - viewpoint_;
  const double moved = d.norm();
  if (moved > margin_ * (1.0 + 1e-9) + 1e-12)
    throw std::invalid_argument("Snapshot::seen_from: the viewpoint lies beyond the margin");
  Snapshot s = *this;
  s.viewpoint_ = viewpoint;
  s.margin_ = margin_ - moved;
  // `nearest` stays: the base took off its whole margin, more than the viewpoint moved.
  for (Plane& p : s.planes_) {
    p.distance -= d.dot(p.normal);
    p.viewpoint_u += d.dot(p.axis_u);
    p.viewpoint_v += d.dot(p.axis_v);
  }
  return s;
}

int Scene::Snapshot::bin_of(const Eigen::Vector3d& d) {
  const Eigen::Vector3d a = d.cwiseAbs();
  int axis = 0;
  if (a.y() > a(axis)) axis = 1;
  if (a.z() > a(axis)) axis = 2;
  const int face = 2 * axis + (d(axis) < 0.0 ? 1 : 0);
  const double u = d((axis + 1) % 3) / a(axis), v = d((axis + 2) % 3) / a(axis);
  const auto cell = [](double x) {
    return std::clamp(static_cast<int>((x + 1.0) * 0.5 * kBinSide), 0, kBinSide - 1);
  };
  return (face * kBinSide + cell(u)) * kBinSide + cell(v);
}

void Scene::Snapshot::build_bins(const std::vector<double>& radii,
                                 const std::vector<Eigen::Vector3d>& centres) {
  constexpr size_t kMinPlanes = 24;  // fewer: every ray tests them all
  if (planes_.size() < kMinPlanes) return;
  auto bins = std::make_shared<std::vector<std::vector<int>>>(6 * kBinSide * kBinSide);
  // Each plane's cone: its centre's direction and half angle (everywhere when the viewpoint
  // lies within its bounding sphere).
  std::vector<Eigen::Vector3d> axes(planes_.size());
  std::vector<double> cos_half(planes_.size()), sin_half(planes_.size()), half(planes_.size());
  std::vector<char> everywhere(planes_.size(), 0);
  for (size_t k = 0; k < planes_.size(); ++k) {
    const double distance = centres[k].norm();
    axes[k] = centres[k] / std::max(distance, 1e-12);
    if (!(distance > radii[k] * 1.0001)) {
      everywhere[k] = 1;
      continue;
    }
    sin_half[k] = radii[k] / distance;
    cos_half[k] = std::sqrt(1.0 - sin_half[k] * sin_half[k]);
    half[k] = std::asin(sin_half[k]);
  }
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const double sign = face % 2 ? -1.0 : 1.0;
    const auto direction = [&](double u, double v) {
      Eigen::Vector3d d;
      d(axis) = sign;
      d((axis + 1) % 3) = u;
      d((axis + 2) % 3) = v;
      return d.normalized();
    };
    for (int i = 0; i < kBinSide; ++i) {
      for (int j = 0; j < kBinSide; ++j) {
        const double u0 = -1.0 + 2.0 * i / kBinSide, u1 = -1.0 + 2.0 * (i + 1) / kBinSide;
        const double v0 = -1.0 + 2.0 * j / kBinSide, v1 = -1.0 + 2.0 * (j + 1) / kBinSide;
        // The cell's directions lie within its corners' greatest angle from its centre
        // (a little more, for rounding).
        const Eigen::Vector3d centre = direction(0.5 * (u0 + u1), 0.5 * (v0 + v1));
        double reach = 0.0;
        for (const Eigen::Vector3d& corner :
             {direction(u0, v0), direction(u0, v1), direction(u1, v0), direction(u1, v1)})
          reach = std::max(reach, std::acos(std::clamp(corner.dot(centre), -1.0, 1.0)));
        reach += 1e-4;
        const double cos_reach = std::cos(reach), sin_reach = std::sin(reach);
        std::vector<int>& list = (*bins)[(face * kBinSide + i) * kBinSide + j];
        for (size_t k = 0; k < planes_.size(); ++k) {
          // Within reach when the angle to the cone's axis is at most half angle + reach:
          // cos(angle) >= cos(half + reach), or always where half + reach passes pi.
          const double cos_sum = cos_half[k] * cos_reach - sin_half[k] * sin_reach;
          const bool wide = everywhere[k] || half[k] + reach >= M_PI;
          if (wide || axes[k].dot(centre) >= cos_sum) list.push_back(static_cast<int>(k));
        }
      }
    }
  }
  bins_ = std::move(bins);
}

bool Scene::Snapshot::lands_inside(const Plane& p, const Eigen::Vector3d& direction, double t,
                                   double* a, double* b) const {
  if (!(t > 1e-3) || (p.one_sided && p.distance >= 0.0)) return false;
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
  // Only the planes whose cones take in the ray's bin, where the bins were built.
  const std::vector<int>* listed = bins_ ? &(*bins_)[bin_of(direction)] : nullptr;
  const int count = listed ? static_cast<int>(listed->size()) : n;
  for (int i = 0; i < count; ++i) {
    const int k = listed ? (*listed)[i] : i;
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
