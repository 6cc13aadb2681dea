#pragma once

#include <optional>
#include <string_view>

namespace cubemap_slam {

/// The error metrics of the paper's section 2.4 (notation of Zhang et al. 2016).
enum class ResidualMetric {
  kReprojection,      ///< r_u: reprojection error on the measured cube face (the paper's), 2-D
  kAngle,             ///< r_a1: angle between measured and predicted bearing, 1-D
  kOneMinusCos,       ///< r_a2: 1 - cos of that angle, 1-D
  kTangent,           ///< r_t: predicted bearing on the tangent plane at the measurement, 2-D
  kVectorDifference,  ///< r_f: predicted minus measured unit bearing, 3-D
};

std::string_view residual_metric_name(ResidualMetric metric);  ///< "ru", "ra1", "ra2", "rt", "rf"
std::optional<ResidualMetric> residual_metric_from_name(std::string_view name);
int residual_dimension(ResidualMetric metric);

}  // namespace cubemap_slam
