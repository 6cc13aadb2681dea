#include "cubemap_slam/optim/residual_metric.h"

namespace cubemap_slam {

std::string_view residual_metric_name(ResidualMetric metric) {
  switch (metric) {
    case ResidualMetric::kReprojection:
      return "ru";
    case ResidualMetric::kAngle:
      return "ra1";
    case ResidualMetric::kOneMinusCos:
      return "ra2";
    case ResidualMetric::kTangent:
      return "rt";
    case ResidualMetric::kVectorDifference:
      return "rf";
  }
  return "";
}

std::optional<ResidualMetric> residual_metric_from_name(std::string_view name) {
  for (ResidualMetric m :
       {ResidualMetric::kReprojection, ResidualMetric::kAngle, ResidualMetric::kOneMinusCos,
        ResidualMetric::kTangent, ResidualMetric::kVectorDifference}) {
    if (residual_metric_name(m) == name) return m;
  }
  return std::nullopt;
}

int residual_dimension(ResidualMetric metric) {
  switch (metric) {
    case ResidualMetric::kReprojection:
      return 2;
    case ResidualMetric::kAngle:
      return 1;
    case ResidualMetric::kOneMinusCos:
      return 1;
    case ResidualMetric::kTangent:
      return 2;
    case ResidualMetric::kVectorDifference:
      return 3;
  }
  return 0;
}

}  // namespace cubemap_slam
