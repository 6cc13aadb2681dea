#include "cubemap/camera_models/kannala_brandt.h"

#include <algorithm>
#include <cmath>

namespace cubemap {

bool KannalaBrandtModel::solve_theta(double rho, double* theta) const {
  double low = 0.0, high = max_angle;
  if (!(rho >= 0.0) || rho > distorted_radius(high)) return false;  // beyond the field of view
  double t = std::min(rho, high);
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double f = distorted_radius(t) - rho;
    if (f == 0.0) break;
    (f > 0.0 ? high : low) = t;
    const double df = distorted_radius_derivative(t);
    double next = t - f / df;
    // Newton where it stays inside the bracket, bisection where it would leave it.
    if (!(df > 0.0) || !(next > low && next < high)) next = 0.5 * (low + high);
    const bool converged = std::abs(next - t) < kUnprojectTolerance;
    t = next;
    if (converged) break;
  }
  *theta = t;
  return true;
}

}  // namespace cubemap
