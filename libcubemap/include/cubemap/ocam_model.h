#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <optional>
#include <vector>

#include "cubemap/polynomial.h"

namespace cubemap {

/// The longest image side (px) a model accepts: no camera has longer, and a file from a fuzzer
/// or a typo could otherwise ask for billions of steps of the radius scan.
constexpr int kMaxOcamImageSide = 100000;

/// Parameters of Scaramuzza's omnidirectional camera model (OCamCalib), in this project's
/// frames: camera x right, y down, z forward; pixel (u, v) = (column, row), 0-based.
///
/// Unprojection of a pixel p: sensor point s = affine^-1 (p - center), rho = |s|, ray
/// (s.x, s.y, z(rho)) with z(rho) = sum_i unproject_poly[i] rho^i, positive for a ray that
/// looks forward. Projection of a ray with elevation alpha = atan2(z, |(x, y)|) above the sensor
/// plane: rho(alpha) = sum_i project_poly[i] alpha^i.
///
/// OCamCalib files use other frames (row first, and a polynomial whose z points backwards);
/// the readers in ocam_io.h convert them into this form.
struct OcamParams {
  int width = 0;
  int height = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();      ///< (u, v) of the optical axis
  Eigen::Matrix2d affine = Eigen::Matrix2d::Identity();  ///< sensor (x, y) -> (du, dv)
  std::vector<double> unproject_poly;                    ///< z(rho), increasing powers
  std::vector<double> project_poly;                      ///< rho(alpha); empty: fit one
  double max_angle = 0.0;  ///< field-of-view half angle (rad) off the z axis; 0: derive it
};

/// How project() maps a ray to a pixel.
enum class ProjectionMethod {
  kInversePolynomial,  ///< rho(alpha) from the fitted inverse polynomial, as the toolbox does
  kExact,              ///< Newton inversion of z(rho): exact up to round-off
};

/// Scaramuzza / OCamCalib fisheye camera: a small value type. Kernels are templates so that
/// ceres::Jet runs through them. A bearing may point backwards (FoV above 180 degrees): the
/// model's field-of-view cone, not z > 0, says which rays it sees.
class OcamModel {
 public:
  /// Validates the parameters, derives the field of view when max_angle is 0 and fits an
  /// inverse polynomial when project_poly is empty or off by more than
  /// kMaxUsableInversePolyErrorPx. Throws std::invalid_argument naming the problem.
  explicit OcamModel(OcamParams params);

  static constexpr double kMaxUsableInversePolyErrorPx = 0.05;

  const OcamParams& params() const { return params_; }
  int width() const { return params_.width; }
  int height() const { return params_.height; }
  /// Half angle of the field-of-view cone around +z, radians.
  double max_angle() const { return params_.max_angle; }
  /// Full field of view in degrees (2 * max_angle).
  double fov_degrees() const;
  /// True when the parameters gave no field of view and it was derived from where the
  /// polynomial reaches in the image corners (a bound, not the lens': OCamCalib never writes
  /// one; detect_lens_field_of_view reads the lens' own off its frames).
  bool fov_from_image_extent() const { return fov_from_image_extent_; }
  /// True when project_poly was fitted here rather than read from the file.
  bool inverse_poly_was_fitted() const { return inverse_poly_fitted_; }
  /// Largest distance in pixels between the inverse-polynomial projection and the exact one
  /// over the field of view.
  double inverse_poly_max_error_px() const { return inverse_poly_max_error_px_; }

  /// The same camera for images resized by `scale` (pixel centres mapped as cv::resize maps
  /// them: (p + 0.5) * scale - 0.5), keeping the affine matrix (the toolbox's form).
  OcamModel scaled(double scale, int new_width, int new_height) const;

  /// True when pixel (u, v) lies where bilinear interpolation has all four neighbours.
  bool in_image(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0.0 && pixel.y() >= 0.0 && pixel.x() <= width() - 1.0 &&
           pixel.y() <= height() - 1.0;
  }

  /// True when the pixel is in the image and its ray inside the field of view: the camera's
  /// valid image region.
  bool is_valid_pixel(const Eigen::Vector2d& pixel) const {
    return in_image(pixel) && in_field_of_view(unproject(pixel));
  }

  /// True when the ray (any length) lies inside the field-of-view cone.
  template <typename T>
  bool in_field_of_view(const Eigen::Matrix<T, 3, 1>& ray) const {
    using std::sqrt;
    const T norm = ray.norm();
    if (!(norm > T(0.0))) return false;
    return ray.z() >= T(cos_max_angle_) * norm;
  }

  /// Unit bearing of a pixel. Defined for every pixel, also for rays more than 90 degrees off
  /// the axis; it does not check the field of view.
  template <typename T>
  Eigen::Matrix<T, 3, 1> unproject(const Eigen::Matrix<T, 2, 1>& pixel) const {
    using std::sqrt;
    const Eigen::Matrix<T, 2, 1> offset = pixel - params_.center.cast<T>();
    const Eigen::Matrix<T, 2, 1> sensor = affine_inverse_.cast<T>() * offset;
    const T rho_squared = sensor.squaredNorm();
    const T rho = rho_squared > T(0.0) ? T(sqrt(rho_squared)) : T(0.0);
    const T z = evaluate_polynomial(params_.unproject_poly, rho);
    Eigen::Matrix<T, 3, 1> ray(sensor.x(), sensor.y(), z);
    return ray / ray.norm();
  }

  /// Pixel of a ray (any length). Returns false when the ray is outside the field of view or
  /// lands outside the image; `pixel` is then left unspecified.
  template <typename T>
  bool project(const Eigen::Matrix<T, 3, 1>& ray, Eigen::Matrix<T, 2, 1>* pixel,
               ProjectionMethod method = ProjectionMethod::kInversePolynomial) const {
    if (!in_field_of_view(ray)) return false;
    *pixel = project_unchecked(ray, method);
    return pixel->x() >= T(0.0) && pixel->y() >= T(0.0) && pixel->x() <= T(width() - 1.0) &&
           pixel->y() <= T(height() - 1.0);
  }

  /// project() for doubles, as an optional.
  std::optional<Eigen::Vector2d> project(
      const Eigen::Vector3d& ray,
      ProjectionMethod method = ProjectionMethod::kInversePolynomial) const {
    Eigen::Vector2d pixel;
    if (!project<double>(ray, &pixel, method)) return std::nullopt;
    return pixel;
  }

  /// Pixel of a ray without any field-of-view or image check (the polynomials extrapolate).
  template <typename T>
  Eigen::Matrix<T, 2, 1> project_unchecked(
      const Eigen::Matrix<T, 3, 1>& ray,
      ProjectionMethod method = ProjectionMethod::kInversePolynomial) const {
    using std::atan2;
    using std::sqrt;
    const T r_squared = ray.x() * ray.x() + ray.y() * ray.y();
    if (!(r_squared > T(0.0))) return params_.center.cast<T>();
    const T r = sqrt(r_squared);
    const T alpha = atan2(ray.z(), r);
    const T rho = method == ProjectionMethod::kExact
                      ? exact_rho(alpha)
                      : evaluate_polynomial(params_.project_poly, alpha);
    const Eigen::Matrix<T, 2, 1> sensor(ray.x() / r * rho, ray.y() / r * rho);
    return params_.center.cast<T>() + params_.affine.cast<T>() * sensor;
  }

  /// Angle off the optical axis (radians) of the ray through sensor radius rho.
  double angle_at_radius(double rho) const;

  /// Sensor radius whose ray has elevation alpha (radians above the sensor plane), by Newton
  /// on rho sin(alpha) - z(rho) cos(alpha) = 0. For Jets, the derivative comes from a last
  /// Newton step taken in T (implicit function theorem).
  template <typename T>
  T exact_rho(const T& alpha) const {
    using std::cos;
    using std::sin;
    const double rho0 = exact_rho_scalar(scalar_part(alpha));
    const T s = sin(alpha);
    const T c = cos(alpha);
    const T f = T(rho0) * s - evaluate_polynomial(params_.unproject_poly, T(rho0)) * c;
    const T df = s - evaluate_polynomial_derivative(params_.unproject_poly, T(rho0)) * c;
    return T(rho0) - f / df;
  }

 private:
  double exact_rho_scalar(double alpha) const;
  void derive_max_angle();
  void fit_inverse_poly_if_needed();
  double inverse_poly_error_px(const std::vector<double>& poly) const;

  static double scalar_part(double x) { return x; }
  template <typename J>
  static double scalar_part(const J& jet) {
    return jet.a;
  }

  OcamParams params_;
  Eigen::Matrix2d affine_inverse_ = Eigen::Matrix2d::Identity();
  double cos_max_angle_ = -1.0;
  double max_radius_ = 0.0;        ///< sensor radius at the edge of the field of view
  double monotonic_radius_ = 0.0;  ///< radius up to which the angle grows with the radius
  bool fov_from_image_extent_ = false;
  bool inverse_poly_fitted_ = false;
  double inverse_poly_max_error_px_ = 0.0;
};

}  // namespace cubemap
