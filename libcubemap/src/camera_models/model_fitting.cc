#include "cubemap/camera_models/model_fitting.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "cubemap/angle_units.h"

namespace cubemap {
namespace {

struct Sample {
  Eigen::Vector3d ray;
  Eigen::Vector2d pixel;
  double angle = 0.0;  ///< off the axis, radians
};

std::vector<Sample> sample_rays(const CameraModel& source, double max_angle) {
  std::vector<Sample> samples;
  for (int step = 0; step * 0.5 * kRadiansPerDegree <= max_angle + 1e-9; ++step) {
    const double theta = step * 0.5 * kRadiansPerDegree;
    for (double phi = 0.0; phi < 360.0 * kRadiansPerDegree - 1e-9; phi += 5.0 * kRadiansPerDegree) {
      const Eigen::Vector3d ray(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta));
      Eigen::Vector2d pixel;
      if (project(source, ray, &pixel)) samples.push_back({ray, pixel, theta});
      if (theta == 0.0) break;
    }
  }
  return samples;
}

/// The target with parameters `p` (its intrinsics in a fixed order).
template <typename Model>
struct Parametrized;

template <>
struct Parametrized<KannalaBrandtModel> {
  static constexpr int kSize = 8;  // fx fy cx cy k1 k2 k3 k4
  static KannalaBrandtModel make(const double* p, const KannalaBrandtModel& base) {
    KannalaBrandtModel m = base;
    m.fx = p[0], m.fy = p[1], m.cx = p[2], m.cy = p[3];
    m.k1 = p[4], m.k2 = p[5], m.k3 = p[6], m.k4 = p[7];
    return m;
  }
};
template <>
struct Parametrized<DoubleSphereModel> {
  static constexpr int kSize = 6;  // fx fy cx cy xi alpha
  static DoubleSphereModel make(const double* p, const DoubleSphereModel& base) {
    DoubleSphereModel m = base;
    m.fx = p[0], m.fy = p[1], m.cx = p[2], m.cy = p[3], m.xi = p[4], m.alpha = p[5];
    return m;
  }
};
template <>
struct Parametrized<ExtendedUnifiedModel> {
  static constexpr int kSize = 6;  // fx fy cx cy alpha beta
  static ExtendedUnifiedModel make(const double* p, const ExtendedUnifiedModel& base) {
    ExtendedUnifiedModel m = base;
    m.fx = p[0], m.fy = p[1], m.cx = p[2], m.cy = p[3], m.alpha = p[4], m.beta = p[5];
    return m;
  }
};

template <>
struct Parametrized<UnifiedModel> {
  static constexpr int kSize = 5;  // fx fy cx cy xi
  static UnifiedModel make(const double* p, const UnifiedModel& base) {
    UnifiedModel m = base;
    m.fx = p[0], m.fy = p[1], m.cx = p[2], m.cy = p[3], m.xi = p[4];
    return m;
  }
};

/// The ray turned by `roll` radians about the optical axis (x toward y).
Eigen::Vector3d rolled(const Eigen::Vector3d& ray, double roll) {
  const double c = std::cos(roll), s = std::sin(roll);
  return Eigen::Vector3d(c * ray.x() - s * ray.y(), s * ray.x() + c * ray.y(), ray.z());
}

template <typename Model>
struct PixelResidual {
  const Sample* sample;
  const Model* base;
  bool operator()(const double* p, const double* roll, double* residual) const {
    const Model model = Parametrized<Model>::make(p, *base);
    const Eigen::Vector2d pixel = model.project_unchecked(rolled(sample->ray, *roll));
    if (!pixel.allFinite()) return false;
    residual[0] = pixel.x() - sample->pixel.x();
    residual[1] = pixel.y() - sample->pixel.y();
    return true;
  }
};

/// Fits the parameters `p` (and, when `free_roll`, a roll about the axis) to the samples.
template <typename Model>
Model fit_parametric(const std::vector<Sample>& samples, const Model& base, std::vector<double> p,
                     const std::vector<std::pair<int, std::pair<double, double>>>& bounds,
                     bool free_roll, double* roll) {
  constexpr int n = Parametrized<Model>::kSize;
  ceres::Problem problem;
  *roll = 0.0;
  for (const Sample& s : samples) {
    problem.AddResidualBlock(
        new ceres::NumericDiffCostFunction<PixelResidual<Model>, ceres::CENTRAL, 2, n, 1>(
            new PixelResidual<Model>{&s, &base}),
        nullptr, p.data(), roll);
  }
  if (!free_roll) problem.SetParameterBlockConstant(roll);
  for (const auto& [index, range] : bounds) {
    problem.SetParameterLowerBound(p.data(), index, range.first);
    problem.SetParameterUpperBound(p.data(), index, range.second);
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return Parametrized<Model>::make(p.data(), base);
}

/// OCamCalib's z(rho) = a0 + a2 rho^2 + a3 rho^3 + a4 rho^4 from z sin(theta) = rho cos(theta),
/// linear in the coefficients, about the source's axis pixel with no affine skew.
OcamModel fit_ocam(const std::vector<Sample>& samples, const Eigen::Vector2d& center,
                   const Eigen::Matrix2d& affine, int width, int height, double max_angle) {
  const Eigen::Matrix2d affine_inverse = affine.inverse();
  const int powers[] = {0, 2, 3, 4};
  Eigen::MatrixXd a(samples.size(), 4);
  Eigen::VectorXd b(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const double rho = (affine_inverse * (samples[i].pixel - center)).norm();
    const double s = std::sin(samples[i].angle), c = std::cos(samples[i].angle);
    for (int j = 0; j < 4; ++j) a(i, j) = std::pow(rho, powers[j]) * s;
    b(i) = rho * c;
    if (samples[i].angle == 0.0) {  // the axis: z(0) = a0 > 0 is all it says; weight it out
      a.row(i).setZero();
      b(i) = 0.0;
    }
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  OcamParams params;
  params.width = width;
  params.height = height;
  params.center = center;
  params.affine = affine;
  params.unproject_poly = {x(0), 0.0, x(1), x(2), x(3)};
  params.max_angle = max_angle;
  return OcamModel(params);
}

}  // namespace

bool parse_fit_target(std::string_view name, FitTarget* target) {
  if (name == "ocam") *target = FitTarget::kOcam;
  else if (name == "kb") *target = FitTarget::kKannalaBrandt;
  else if (name == "ds") *target = FitTarget::kDoubleSphere;
  else if (name == "eucm") *target = FitTarget::kExtendedUnified;
  else if (name == "ucm") *target = FitTarget::kUnified;
  else return false;
  return true;
}

CameraModel fit_camera_model(const CameraModel& source, FitTarget target, FitReport* report) {
  const double max_angle = field_of_view_half_angle(source);
  const std::vector<Sample> samples = sample_rays(source, max_angle);
  if (samples.size() < 50)
    throw std::invalid_argument("the camera projects too few rays into its image to fit");
  const Eigen::Vector2i size = image_size(source);
  const Eigen::Vector2d center = samples.front().pixel;  // the axis
  // The focal lengths near the axis: pixel offset over the normalized coordinate, on the rays
  // within 5 degrees of it that lean along each image axis.
  Eigen::Vector2d focal_sum = Eigen::Vector2d::Zero(), focal_count = Eigen::Vector2d::Zero();
  for (const Sample& s : samples) {
    if (s.angle == 0.0 || s.angle > 5.0 * kRadiansPerDegree) continue;
    for (int axis = 0; axis < 2; ++axis) {
      if (std::abs(s.ray(axis)) < 0.5 * std::sin(s.angle)) continue;
      focal_sum(axis) += (s.pixel(axis) - center(axis)) / (s.ray(axis) / s.ray.z());
      focal_count(axis) += 1.0;
    }
  }
  const double fx = focal_sum.x() / std::max(focal_count.x(), 1.0);
  const double fy = focal_sum.y() / std::max(focal_count.y(), 1.0);

  // OCamCalib's affine matrix turns and shears the image; the other models neither. An OCam
  // target keeps it; the others fit a roll about the axis too (the shear left is small).
  const OcamModel* ocam_source = std::get_if<OcamModel>(&source);
  const Eigen::Matrix2d affine =
      ocam_source ? ocam_source->params().affine : Eigen::Matrix2d::Identity();
  const bool free_roll = std::abs(affine(0, 1)) + std::abs(affine(1, 0)) > 0.0;
  double roll = 0.0;
  const auto fit = [&]() -> CameraModel {
    switch (target) {
      case FitTarget::kOcam:
        return fit_ocam(samples, center, affine, size.x(), size.y(), max_angle);
      case FitTarget::kKannalaBrandt: {
        KannalaBrandtModel base;
        base.width = size.x(), base.height = size.y(), base.max_angle = max_angle;
        return fit_parametric(samples, base, {fx, fy, center.x(), center.y(), 0, 0, 0, 0}, {},
                              free_roll, &roll);
      }
      case FitTarget::kDoubleSphere: {
        DoubleSphereModel base;
        base.width = size.x(), base.height = size.y(), base.max_angle = max_angle;
        return fit_parametric(samples, base, {fx, fy, center.x(), center.y(), 0.0, 0.5},
                              {{4, {-1.0, 1.0}}, {5, {0.0, 0.99}}}, free_roll, &roll);
      }
      case FitTarget::kExtendedUnified: {
        ExtendedUnifiedModel base;
        base.width = size.x(), base.height = size.y(), base.max_angle = max_angle;
        return fit_parametric(samples, base, {fx, fy, center.x(), center.y(), 0.5, 1.0},
                              {{4, {0.0, 0.99}}, {5, {0.01, 10.0}}}, free_roll, &roll);
      }
      case FitTarget::kUnified: {
        // Near the axis a unified camera's focal length is (1 + xi) times the pixel scale.
        UnifiedModel base;
        base.width = size.x(), base.height = size.y(), base.max_angle = max_angle;
        return fit_parametric(samples, base, {2 * fx, 2 * fy, center.x(), center.y(), 1.0},
                              {{4, {0.0, 10.0}}}, free_roll, &roll);
      }
    }
    throw std::invalid_argument("unknown target model");
  };
  const CameraModel fitted = fit();
  FitReport r;
  r.rays = samples.size();
  r.roll_deg = roll / kRadiansPerDegree;
  r.fitted_up_to_deg = samples.back().angle / kRadiansPerDegree;
  double squares = 0.0;
  double first_over = 1e9;  // the smallest angle with an error over 0.1 px
  for (const Sample& s : samples) {
    const double e = (project_unchecked(fitted, rolled(s.ray, roll)) - s.pixel).norm();
    squares += e * e;
    r.max_px = std::max(r.max_px, e);
    if (!(e <= 0.1)) first_over = std::min(first_over, s.angle);
  }
  r.rms_px = std::sqrt(squares / samples.size());
  double holds = 0.0;
  for (const Sample& s : samples)
    if (s.angle < first_over) holds = std::max(holds, s.angle);
  r.holds_up_to_deg = holds / kRadiansPerDegree;
  if (report) *report = r;
  return fitted;
}

}  // namespace cubemap
