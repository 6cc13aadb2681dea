#include "cubemap/ocam_model.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cubemap {
namespace {

constexpr double kHalfPi = 1.5707963267948966;
constexpr double kRadiusScanStepPx = 0.25;
constexpr double kFitTargetErrorPx = 0.005;
constexpr int kMinFitDegree = 5;
constexpr int kMaxFitDegree = 16;
constexpr int kFitSamples = 2000;  // where a fitted inverse polynomial's error is measured
// Where it is fitted: the curve is smooth, so a few hundred samples fit as well as the 2000
// (the same degree and no larger error on the shared calibrations) for an eighth of the work
// (a QR of samples x degree per degree tried).
constexpr int kFitLeastSquaresSamples = 250;

std::string degrees_text(double radians) {
  std::ostringstream out;
  out.precision(4);
  out << radians * 180.0 / M_PI << " deg";
  return out.str();
}

}  // namespace

OcamModel::OcamModel(OcamParams params) : params_(std::move(params)) {
  if (params_.width <= 0 || params_.height <= 0 || params_.width > kMaxOcamImageSide ||
      params_.height > kMaxOcamImageSide) {
    throw std::invalid_argument(
        "image size must be positive and at most " + std::to_string(kMaxOcamImageSide) +
        " px a side, got " + std::to_string(params_.width) + "x" + std::to_string(params_.height));
  }
  if (params_.unproject_poly.empty()) {
    throw std::invalid_argument("the unprojection polynomial has no coefficients");
  }
  if (std::abs(params_.affine.determinant()) < 1e-9) {
    throw std::invalid_argument("the affine matrix is degenerate (c - d*e is about 0)");
  }
  if (!params_.center.allFinite()) {
    throw std::invalid_argument("the image centre is not finite");
  }
  if (params_.max_angle < 0.0 || params_.max_angle > M_PI) {
    throw std::invalid_argument("the field-of-view half angle must lie in (0, 180] degrees");
  }
  affine_inverse_ = params_.affine.inverse();
  derive_max_angle();
  fit_inverse_poly_if_needed();
}

double OcamModel::fov_degrees() const { return 2.0 * params_.max_angle * 180.0 / M_PI; }

double OcamModel::angle_at_radius(double rho) const {
  return std::atan2(rho, evaluate_polynomial(params_.unproject_poly, rho));
}

void OcamModel::derive_max_angle() {
  // Sensor radius of the image corner farthest from the centre.
  double extent = 0.0;
  for (double u : {0.0, params_.width - 1.0}) {
    for (double v : {0.0, params_.height - 1.0}) {
      extent =
          std::max(extent, (affine_inverse_ * (Eigen::Vector2d(u, v) - params_.center)).norm());
    }
  }
  // The calibration is usable while the angle grows with the radius.
  double rho = 0.0;
  double angle = angle_at_radius(0.0);
  const double scan_limit = 4.0 * std::max(params_.width, params_.height);
  while (rho < scan_limit) {
    const double next = angle_at_radius(rho + kRadiusScanStepPx);
    if (!(next > angle)) break;
    rho += kRadiusScanStepPx;
    angle = next;
  }
  monotonic_radius_ = rho;
  const double monotonic_radius = rho;
  const double monotonic_angle = angle;
  if (monotonic_radius <= 0.0) {
    throw std::invalid_argument(
        "the unprojection polynomial does not map radius to angle "
        "monotonically near the centre");
  }
  if (params_.max_angle == 0.0) {
    params_.max_angle = angle_at_radius(std::min(extent, monotonic_radius));
    fov_from_image_extent_ = true;
  } else if (params_.max_angle > monotonic_angle + 1e-9) {
    throw std::invalid_argument("field of view half angle " + degrees_text(params_.max_angle) +
                                " exceeds the calibrated range (" + degrees_text(monotonic_angle) +
                                ")");
  }
  cos_max_angle_ = std::cos(params_.max_angle);
  // Radius at the edge of the field of view, by bisection on the monotonic segment.
  double lo = 0.0;
  double hi = monotonic_radius;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (angle_at_radius(mid) < params_.max_angle ? lo : hi) = mid;
  }
  max_radius_ = hi;
}

double OcamModel::exact_rho_scalar(double alpha) const {
  const double s = std::sin(alpha);
  const double c = std::cos(alpha);
  auto residual = [&](double rho) {
    return rho * s - evaluate_polynomial(params_.unproject_poly, rho) * c;
  };
  double rho = params_.project_poly.empty() ? 0.5 * max_radius_
                                            : evaluate_polynomial(params_.project_poly, alpha);
  for (int i = 0; i < 30; ++i) {
    const double f = residual(rho);
    const double df = s - evaluate_polynomial_derivative(params_.unproject_poly, rho) * c;
    if (!(std::abs(df) > 1e-15)) break;
    const double step = f / df;
    rho -= step;
    // The root that belongs to the ray lies where the angle grows with the radius.
    if (!(rho >= 0.0 && rho <= monotonic_radius_)) break;
    if (std::abs(step) < 1e-12 * std::max(1.0, rho)) return rho;
  }
  // Newton did not converge: bisection on the angle over the monotonic segment.
  const double target = kHalfPi - alpha;
  double lo = 0.0;
  double hi = monotonic_radius_;
  if (target >= angle_at_radius(hi)) return hi;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (angle_at_radius(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double OcamModel::inverse_poly_error_px(const std::vector<double>& poly) const {
  if (poly.empty()) return std::numeric_limits<double>::infinity();
  const double gain = Eigen::JacobiSVD<Eigen::Matrix2d>(params_.affine).singularValues()(0);
  double worst = 0.0;
  for (int k = 0; k <= kFitSamples; ++k) {
    const double rho = max_radius_ * k / kFitSamples;
    const double alpha = std::atan2(evaluate_polynomial(params_.unproject_poly, rho), rho);
    worst = std::max(worst, gain * std::abs(evaluate_polynomial(poly, alpha) - rho));
  }
  return worst;
}

void OcamModel::fit_inverse_poly_if_needed() {
  inverse_poly_max_error_px_ = inverse_poly_error_px(params_.project_poly);
  if (inverse_poly_max_error_px_ <= kMaxUsableInversePolyErrorPx) return;

  // Least squares of rho against the elevation alpha over the field of view; exact pairs come
  // from the forward polynomial, so no root finding is needed.
  Eigen::VectorXd alphas(kFitLeastSquaresSamples + 1);
  Eigen::VectorXd rhos(kFitLeastSquaresSamples + 1);
  for (int k = 0; k <= kFitLeastSquaresSamples; ++k) {
    rhos(k) = max_radius_ * k / kFitLeastSquaresSamples;
    alphas(k) = std::atan2(evaluate_polynomial(params_.unproject_poly, rhos(k)), rhos(k));
  }
  std::vector<double> best;
  double best_error = std::numeric_limits<double>::infinity();
  for (int degree = kMinFitDegree; degree <= kMaxFitDegree; ++degree) {
    Eigen::MatrixXd vandermonde(alphas.size(), degree + 1);
    for (int k = 0; k < alphas.size(); ++k) {
      double power = 1.0;
      for (int i = 0; i <= degree; ++i) {
        vandermonde(k, i) = power;
        power *= alphas(k);
      }
    }
    const Eigen::VectorXd coeffs = vandermonde.colPivHouseholderQr().solve(rhos);
    std::vector<double> poly(coeffs.data(), coeffs.data() + coeffs.size());
    const double error = inverse_poly_error_px(poly);
    if (error < best_error) {
      best_error = error;
      best = std::move(poly);
    }
    if (best_error < kFitTargetErrorPx) break;
  }
  params_.project_poly = std::move(best);
  inverse_poly_fitted_ = true;
  inverse_poly_max_error_px_ = best_error;
}

OcamModel OcamModel::scaled(double scale, int new_width, int new_height) const {
  OcamParams p = params_;
  p.width = new_width;
  p.height = new_height;
  p.center = scale * (params_.center + Eigen::Vector2d(0.5, 0.5)) - Eigen::Vector2d(0.5, 0.5);
  // Scale the sensor rather than the affine matrix, so that the model keeps the toolbox's
  // form: with rho' = scale * rho the ray (x, y, z(rho)) ~ (x', y', scale * z(rho' / scale)),
  // i.e. a'_i = a_i * scale^(1 - i), and rho'(alpha) = scale * rho(alpha).
  double power = scale;  // scale^(1 - i)
  for (double& a : p.unproject_poly) {
    a *= power;
    power /= scale;
  }
  for (double& c : p.project_poly) c *= scale;
  return OcamModel(p);
}

}  // namespace cubemap
