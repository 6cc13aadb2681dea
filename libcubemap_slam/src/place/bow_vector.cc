#include "cubemap_slam/place/bow_vector.h"

#include <cmath>

namespace cubemap_slam {
namespace {

/// Calls f(weight in a, weight in b) for every word both bags hold (both sorted by word).
template <typename F>
void for_each_shared_word(const BowVector& a, const BowVector& b, F f) {
  auto i = a.entries.begin();
  auto j = b.entries.begin();
  while (i != a.entries.end() && j != b.entries.end()) {
    if (i->first < j->first) {
      ++i;
    } else if (j->first < i->first) {
      ++j;
    } else {
      f(i->second, j->second);
      ++i;
      ++j;
    }
  }
}

}  // namespace

double l1_score(const BowVector& a, const BowVector& b) {
  // Over the common words only: |x - y| - |x| - |y| is zero where either is zero.
  double sum = 0.0;
  for_each_shared_word(
      a, b, [&](double x, double y) { sum += std::abs(x - y) - std::abs(x) - std::abs(y); });
  return -0.5 * sum;
}

std::size_t shared_words(const BowVector& a, const BowVector& b) {
  std::size_t n = 0;
  for_each_shared_word(a, b, [&](double, double) { ++n; });
  return n;
}

}  // namespace cubemap_slam
