#pragma once

#include <chrono>

namespace cubemap_slam {

/// Seconds from `mark` to now, and `mark` moved to now: one lap of a stopwatch, for timing
/// the stages of a unit one after the other.
inline double lap_seconds(std::chrono::steady_clock::time_point& mark) {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - mark).count();
  mark = now;
  return seconds;
}

}  // namespace cubemap_slam
