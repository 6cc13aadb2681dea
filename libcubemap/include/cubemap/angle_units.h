#pragma once

namespace cubemap {

/// Radians in one degree: calibration files and reports speak degrees, the models radians.
constexpr double kRadiansPerDegree = 3.141592653589793 / 180.0;

}  // namespace cubemap
