#pragma once

#include <Eigen/Core>

namespace cubemap {

/// True when pixel (u, v) lies where bilinear interpolation has all four neighbours in a
/// width x height image (what every model's project() checks last).
template <typename T>
bool within_image(const Eigen::Matrix<T, 2, 1>& p, int width, int height) {
  return p.x() >= T(0.0) && p.y() >= T(0.0) && p.x() <= T(width - 1.0) &&
         p.y() <= T(height - 1.0);
}

}  // namespace cubemap
