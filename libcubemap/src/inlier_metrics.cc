#include "cubemap/inlier_metrics.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "cubemap/triangulation.h"

namespace cubemap {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kTiny = 1e-12;

// |sin| of the angle between `ray` and the plane with normal `normal`; +inf when the plane
// is undefined (normal 0: the ray of the other view points at the epipole).
double sin_angle_to_plane(const Eigen::Vector3d& ray, const Eigen::Vector3d& normal) {
  const double nn = normal.norm(), rn = ray.norm();
  if (nn < kTiny || rn < kTiny) return kInfinity;
  return std::abs(ray.dot(normal)) / (rn * nn);
}

double ratio_squared(double value, double bound, double chi2) {
  if (!std::isfinite(value)) return kInfinity;
  const double r = value / bound;
  return chi2 * r * r;
}

}  // namespace

double InlierThreshold::sigma_at(int level) const {
  return sigma_px * std::pow(level_scale_factor, level);
}

double InlierThreshold::threshold_px(int level) const { return std::sqrt(chi2) * sigma_at(level); }

void InlierThreshold::validate() const {
  if (!(sigma_px > 0.0)) throw std::invalid_argument("InlierThreshold.sigma_px must be positive");
  if (!(level_scale_factor >= 1.0)) {
    throw std::invalid_argument("InlierThreshold.level_scale_factor must be at least 1");
  }
  if (!(chi2 > 0.0)) throw std::invalid_argument("InlierThreshold.chi2 must be positive");
}

EpipolarInlierMetric::EpipolarInlierMetric(FaceViews faces, InlierThreshold threshold)
    : faces_(std::move(faces)), threshold_(threshold) {
  threshold_.validate();
  if (faces_.empty()) throw std::invalid_argument("an inlier metric needs at least one face");
}

void EpipolarInlierMetric::throw_bad_face(int face) const {
  throw std::out_of_range("measurement on face " + std::to_string(face) + " of " +
                          std::to_string(faces_.size()));
}

double sin_theta_bound(const VirtualPinhole& face, const Eigen::Vector3d& bearing,
                       const Eigen::Vector3d& plane_normal, double th) {
  const Eigen::Vector3d ray = face.face_from_cam * bearing;
  const Eigen::Vector3d n = face.face_from_cam * plane_normal;
  const double f = face.focal;
  // OP: the measurement on the face plane relative to the face's centre O, in pixels.
  Eigen::Vector2d op = Eigen::Vector2d::Zero();
  if (ray.z() > kTiny) op = f * ray.head<2>() / ray.z();
  // e = n x z, the epipolar line's direction on the face plane.
  const Eigen::Vector2d e(n.y(), -n.x());
  const double e_norm = e.norm();
  const double oo = e_norm > kTiny ? std::abs(e.dot(op)) / e_norm : 0.0;   // |OO'|
  const double po = std::sqrt(std::max(0.0, op.squaredNorm() - oo * oo));  // |PO'|
  const double co = std::sqrt(f * f + oo * oo);                            // |CO'|
  const double tan_phi_theta = (th + po) / co;
  const double tan_phi = po / co;
  const double tan_theta = (tan_phi_theta - tan_phi) / (1.0 + tan_phi_theta * tan_phi);
  return tan_theta / std::sqrt(tan_theta * tan_theta + 1.0);
}

SinThetaMetric::SinThetaMetric(FaceViews faces, InlierThreshold threshold)
    : EpipolarInlierMetric(std::move(faces), threshold) {
  bounds_.resize(faces_.size() * kTabulatedLevels);
  for (const VirtualPinhole& face : faces_)
    face_axes_.push_back(face.face_from_cam.row(2).transpose());
  for (size_t f = 0; f < faces_.size(); ++f)
    for (int level = 0; level < kTabulatedLevels; ++level)
      bounds_[f * kTabulatedLevels + level] = level_bounds(faces_[f], level);
}

SinThetaMetric::LevelBounds SinThetaMetric::level_bounds(const VirtualPinhole& face,
                                                         int level) const {
  LevelBounds b;
  b.th = threshold_.threshold_px(level);
  b.th2 = b.th * b.th;
  // The bound is largest at the face centre: sin^2(atan(th / f)) (atan(a + b) - atan(a) <=
  // atan(b)).
  b.largest2 = b.th2 / (face.focal * face.focal + b.th2);
  return b;
}

inline double SinThetaMetric::direction_error(const BearingMeasurement& m,
                                              const Eigen::Vector3d& normal) const {
  const VirtualPinhole& face = face_of(m);
  // sin^2 of the angle between the bearing and the plane is bn^2 / (|r|^2 |n|^2); the
  // comparisons below are on that fraction's numerator, one division at the end.
  const double bn = m.bearing.dot(normal);
  const double nn = normal.squaredNorm(), bb = m.bearing.squaredNorm();
  const double denominator = bb * nn;
  if (!(denominator > kTiny * kTiny)) return kInfinity;
  const LevelBounds b = m.level >= 0 && m.level < kTabulatedLevels
                            ? bounds_[static_cast<size_t>(m.face) * kTabulatedLevels + m.level]
                            : level_bounds(face, m.level);
  const double chi2 = threshold_.chi2;
  // Past the largest bound the measurement is an outlier; that bound's ratio (a lower bound of
  // the exact error, above chi2) saves computing theta.
  if (bn * bn > b.largest2 * denominator) return chi2 * bn * bn / (b.largest2 * denominator);
  // sin_theta_bound in squares with one square root, from the face's axis z alone: with OP
  // the measurement on the face plane in pixels and bz = z . r, |OP|^2 = f^2 (|r|^2 - bz^2) /
  // bz^2; the line's direction e = n' x z has |e|^2 = |n|^2 - (z . n)^2 and e . OP =
  // f z . (r x n) / bz, so |OO'|^2 = (e . OP)^2 / |e|^2; |PO'| = sqrt(|OP|^2 - |OO'|^2),
  // |CO'|^2 = f^2 + |OO'|^2, tan(theta) = th |CO'| / A with A = |CO'|^2 + (th + |PO'|) |PO'|,
  // so sin^2(theta) = th^2 |CO'|^2 / (A^2 + th^2 |CO'|^2).
  const Eigen::Vector3d& axis = face_axes_[m.face];
  const double f2 = face.focal * face.focal;
  const double bz = axis.dot(m.bearing);
  double op2 = 0.0, oo2 = 0.0;
  if (bz > kTiny) {
    const double nz = axis.dot(normal);
    const double ee = nn - nz * nz;
    const double bz2 = bz * bz;
    if (ee > kTiny * kTiny) {
      const double c = axis.dot(m.bearing.cross(normal));
      const double k = f2 / (bz2 * ee);
      op2 = k * (bb - bz2) * ee;
      oo2 = k * c * c;
    } else {
      op2 = f2 * (bb - bz2) / bz2;
    }
  }
  const double po = std::sqrt(std::max(0.0, op2 - oo2));
  const double co2 = f2 + oo2;
  const double a = co2 + (b.th + po) * po;
  const double t2c2 = b.th2 * co2;
  return chi2 * bn * bn * (a * a + t2c2) / (denominator * t2c2);
}

EpipolarErrors SinThetaMetric::errors(const EpipolarModel& model,
                                      const BearingCorrespondence& c) const {
  const Eigen::Vector3d n2 = model.essential * c.view1.bearing;              // plane in view 2
  const Eigen::Vector3d n1 = model.essential.transpose() * c.view2.bearing;  // plane in view 1
  return EpipolarErrors{direction_error(c.view1, n1), direction_error(c.view2, n2)};
}

double SinThetaMetric::truncated_cost(const EpipolarModel& model,
                                      const BearingCorrespondence& c) const {
  const double bound = threshold_.chi2;
  const double e2 = direction_error(c.view2, model.essential * c.view1.bearing);
  if (!(e2 <= bound)) return 2.0 * bound;
  const double e1 = direction_error(c.view1, model.essential.transpose() * c.view2.bearing);
  if (!(e1 <= bound)) return 2.0 * bound;
  return e1 + e2;
}

double EpipolarInlierMetric::truncated_cost(const EpipolarModel& model,
                                            const BearingCorrespondence& c) const {
  const EpipolarErrors e = errors(model, c);
  const double bound = threshold_.chi2;
  return e.view1 <= bound && e.view2 <= bound ? e.view1 + e.view2 : 2.0 * bound;
}

ConstantAngleMetric::ConstantAngleMetric(FaceViews faces, InlierThreshold threshold, double angle)
    : EpipolarInlierMetric(std::move(faces), threshold), angle_(angle) {
  if (!(angle > 0.0 && angle < M_PI / 2)) {
    throw std::invalid_argument("ConstantAngleMetric: the angle must lie in (0, 90) degrees");
  }
}

EpipolarErrors ConstantAngleMetric::errors(const EpipolarModel& model,
                                           const BearingCorrespondence& c) const {
  const Eigen::Vector3d n2 = model.essential * c.view1.bearing;
  const Eigen::Vector3d n1 = model.essential.transpose() * c.view2.bearing;
  const double scale1 = threshold_.sigma_at(c.view1.level) / threshold_.sigma_px;
  const double scale2 = threshold_.sigma_at(c.view2.level) / threshold_.sigma_px;
  EpipolarErrors out;
  out.view1 = ratio_squared(sin_angle_to_plane(c.view1.bearing, n1), std::sin(angle_ * scale1),
                            threshold_.chi2);
  out.view2 = ratio_squared(sin_angle_to_plane(c.view2.bearing, n2), std::sin(angle_ * scale2),
                            threshold_.chi2);
  return out;
}

ReprojectionAngleMetric::ReprojectionAngleMetric(FaceViews faces, InlierThreshold threshold,
                                                 double angle)
    : EpipolarInlierMetric(std::move(faces), threshold),
      one_minus_cos_bound_(1.0 - std::cos(angle)) {
  if (!(angle > 0.0 && angle < M_PI / 2)) {
    throw std::invalid_argument("ReprojectionAngleMetric: the angle must lie in (0, 90) degrees");
  }
}

EpipolarErrors ReprojectionAngleMetric::errors(const EpipolarModel& model,
                                               const BearingCorrespondence& c) const {
  const TwoViewTriangulation t =
      triangulate_two_view(model.cam2_from_cam1, c, faces_, TriangulationMethod::kMidpoint);
  const Eigen::Vector3d in_cam2 = model.cam2_from_cam1 * t.point;
  auto error = [&](const Eigen::Vector3d& point, const BearingMeasurement& m) {
    const double norm = point.norm();
    if (!(norm > kTiny) || !std::isfinite(norm)) return kInfinity;
    const double one_minus_cos = 1.0 - point.dot(m.bearing.normalized()) / norm;
    // 1 - cos grows with the square of the angle: scale the bound by sigma squared.
    const double scale = threshold_.sigma_at(m.level) / threshold_.sigma_px;
    return threshold_.chi2 * one_minus_cos / (one_minus_cos_bound_ * scale * scale);
  };
  return EpipolarErrors{error(t.point, c.view1), error(in_cam2, c.view2)};
}

AlgebraicMetric::AlgebraicMetric(FaceViews faces, InlierThreshold threshold, double bound)
    : EpipolarInlierMetric(std::move(faces), threshold), bound_(bound) {
  if (!(bound > 0.0)) throw std::invalid_argument("AlgebraicMetric: the bound must be positive");
}

EpipolarErrors AlgebraicMetric::errors(const EpipolarModel& model,
                                       const BearingCorrespondence& c) const {
  const double residual = std::abs(c.view2.bearing.dot(model.essential * c.view1.bearing));
  const double scale =
      threshold_.sigma_at(std::max(c.view1.level, c.view2.level)) / threshold_.sigma_px;
  const double e = ratio_squared(residual, bound_ * scale, threshold_.chi2);
  return EpipolarErrors{e, e};
}

double face_pixel_distance_to_plane(const VirtualPinhole& face, const Eigen::Vector3d& bearing,
                                    const Eigen::Vector3d& plane_normal) {
  Eigen::Vector2d pixel;
  if (!face.project(bearing, &pixel)) return kInfinity;
  // The plane n . X = 0 meets the face plane (z = 1 in face coordinates) in the line
  // n_x x + n_y y + n_z = 0 of normalized coordinates; in pixels x = (u - cx) / f.
  const Eigen::Vector3d n = face.face_from_cam * plane_normal;
  const double in_plane = std::hypot(n.x(), n.y());
  if (in_plane < kTiny * std::max(1.0, std::abs(n.z()))) return kInfinity;
  const Eigen::Vector2d normalized = (pixel - face.principal_point) / face.focal;
  return std::abs(n.x() * normalized.x() + n.y() * normalized.y() + n.z()) / in_plane * face.focal;
}

EpipolarErrors FacePixelDistanceMetric::errors(const EpipolarModel& model,
                                               const BearingCorrespondence& c) const {
  const Eigen::Vector3d n2 = model.essential * c.view1.bearing;
  const Eigen::Vector3d n1 = model.essential.transpose() * c.view2.bearing;
  EpipolarErrors out;
  out.view1 = ratio_squared(face_pixel_distance_to_plane(face_of(c.view1), c.view1.bearing, n1),
                            threshold_.sigma_at(c.view1.level), 1.0);
  out.view2 = ratio_squared(face_pixel_distance_to_plane(face_of(c.view2), c.view2.bearing, n2),
                            threshold_.sigma_at(c.view2.level), 1.0);
  if (n1.norm() < kTiny) out.view1 = kInfinity;
  if (n2.norm() < kTiny) out.view2 = kInfinity;
  return out;
}

std::string_view metric_name(InlierMetricKind kind) {
  switch (kind) {
    case InlierMetricKind::kSinTheta:
      return "sin-theta";
    case InlierMetricKind::kConstantAngle:
      return "constant-angle";
    case InlierMetricKind::kReprojectionAngle:
      return "reprojection-angle";
    case InlierMetricKind::kAlgebraic:
      return "algebraic";
    case InlierMetricKind::kPixelDistance:
      return "pixel-distance";
  }
  return "";
}

std::optional<InlierMetricKind> metric_from_name(std::string_view name) {
  for (InlierMetricKind kind : {InlierMetricKind::kSinTheta, InlierMetricKind::kConstantAngle,
                                InlierMetricKind::kReprojectionAngle, InlierMetricKind::kAlgebraic,
                                InlierMetricKind::kPixelDistance}) {
    if (metric_name(kind) == name) return kind;
  }
  return std::nullopt;
}

std::unique_ptr<EpipolarInlierMetric> make_inlier_metric(InlierMetricKind kind, FaceViews faces,
                                                         InlierThreshold threshold) {
  threshold.validate();
  if (faces.empty()) throw std::invalid_argument("an inlier metric needs at least one face");
  const double angle = std::atan(threshold.threshold_px(0) / faces.front().focal);
  switch (kind) {
    case InlierMetricKind::kSinTheta:
      return std::make_unique<SinThetaMetric>(std::move(faces), threshold);
    case InlierMetricKind::kConstantAngle:
      return std::make_unique<ConstantAngleMetric>(std::move(faces), threshold, angle);
    case InlierMetricKind::kReprojectionAngle:
      return std::make_unique<ReprojectionAngleMetric>(std::move(faces), threshold, angle);
    case InlierMetricKind::kAlgebraic:
      return std::make_unique<AlgebraicMetric>(std::move(faces), threshold, std::sin(angle));
    case InlierMetricKind::kPixelDistance:
      return std::make_unique<FacePixelDistanceMetric>(std::move(faces), threshold);
  }
  throw std::invalid_argument("unknown inlier metric");
}

}  // namespace cubemap
