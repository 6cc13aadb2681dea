#pragma once

#include <chrono>
#include <ctime>

namespace cubemap_slam {

/// Seconds from `mark` to now, and `mark` moved to now: one lap of a stopwatch, for timing
/// the stages of a unit one after the other.
inline double lap_seconds(std::chrono::steady_clock::time_point& mark) {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - mark).count();
  mark = now;
  return seconds;
}

/// CPU time the calling thread has used, seconds (what a thread costs, whether or not it was
/// waiting for a core).
inline double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace cubemap_slam
