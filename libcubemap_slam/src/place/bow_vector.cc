#include "cubemap_slam/place/bow_vector.h"

#include <cmath>

namespace cubemap_slam {

double l1_score(const BowVector& a, const BowVector& b) {
  // Over the common words only: |x - y| - |x| - |y| is zero where either is zero.
  double sum = 0.0;
  for_each_shared_key(a.entries, b.entries, [&](double x, double y) {
    sum += std::abs(x - y) - std::abs(x) - std::abs(y);
  });
  return -0.5 * sum;
}

std::size_t shared_words(const BowVector& a, const BowVector& b) {
  std::size_t n = 0;
  for_each_shared_key(a.entries, b.entries, [&](double, double) { ++n; });
  return n;
}

}  // namespace cubemap_slam
