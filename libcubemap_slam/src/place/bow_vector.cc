#include "cubemap_slam/place/bow_vector.h"

#include <cmath>

namespace cubemap_slam {

double l1_score(const BowVector& a, const BowVector& b) {
  // Over the common words only: |x - y| - |x| - |y| is zero where either is zero.
  double sum = 0.0;
  auto i = a.entries.begin();
  auto j = b.entries.begin();
  while (i != a.entries.end() && j != b.entries.end()) {
    if (i->first < j->first) {
      ++i;
    } else if (j->first < i->first) {
      ++j;
    } else {
      sum += std::abs(i->second - j->second) - std::abs(i->second) - std::abs(j->second);
      ++i;
      ++j;
    }
  }
  return -0.5 * sum;
}

size_t shared_words(const BowVector& a, const BowVector& b) {
  size_t n = 0;
  auto i = a.entries.begin();
  auto j = b.entries.begin();
  while (i != a.entries.end() && j != b.entries.end()) {
    if (i->first < j->first) {
      ++i;
    } else if (j->first < i->first) {
      ++j;
    } else {
      ++n;
      ++i;
      ++j;
    }
  }
  return n;
}

}  // namespace cubemap_slam
