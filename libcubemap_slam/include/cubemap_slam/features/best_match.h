#pragma once

#include <cstddef>
#include <limits>

namespace cubemap_slam {

/// The nearest and second-nearest descriptor distances seen among candidates, and the
/// nearest candidate's index: the bookkeeping of every ratio-tested descriptor search.
struct BestMatch {
  static constexpr int kNone = std::numeric_limits<int>::max();
  int best = kNone, second = kNone;
  long index = -1;

  void offer(int distance, size_t candidate) {
    if (distance < best) {
      second = best;
      best = distance;
      index = static_cast<long>(candidate);
    } else if (distance < second) {
      second = distance;
    }
  }
  /// A match within `max_distance` whose best is below `ratio` x the second best (when there
  /// is a second candidate). `strict`: best < ratio * second, else best <= ratio * second.
  bool accepted(int max_distance, double ratio, bool strict = false) const {
    if (index < 0 || best > max_distance) return false;
    if (second == kNone) return true;
    return strict ? best < ratio * second : best <= ratio * second;
  }
};

}  // namespace cubemap_slam
