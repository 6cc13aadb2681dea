#pragma once

namespace cubemap {

/// The value of a double or of a ceres::Jet (its `a`), for iterations run in double whose
/// last step is taken in the caller's scalar type (the implicit function theorem gives the
/// derivatives: one Newton step from the converged value carries them exactly).
inline double scalar_part(double x) { return x; }
template <typename Jet>
double scalar_part(const Jet& jet) {
  return jet.a;
}

}  // namespace cubemap
