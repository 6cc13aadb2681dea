#pragma once

#include <vector>

namespace cubemap {

/// Evaluates sum_i coeffs[i] * x^i (Horner). Works for double and ceres::Jet.
template <typename T>
T evaluate_polynomial(const std::vector<double>& coeffs, const T& x) {
  T value = T(0.0);
  for (auto it = coeffs.rbegin(); it != coeffs.rend(); ++it) {
    value = value * x + T(*it);
  }
  return value;
}

/// Evaluates the derivative d/dx of sum_i coeffs[i] * x^i.
template <typename T>
T evaluate_polynomial_derivative(const std::vector<double>& coeffs, const T& x) {
  T value = T(0.0);
  for (size_t i = coeffs.size(); i-- > 1;) {
    value = value * x + T(static_cast<double>(i) * coeffs[i]);
  }
  return value;
}

}  // namespace cubemap
