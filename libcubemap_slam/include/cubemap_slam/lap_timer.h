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

/// CPU time used so far, seconds, by the calling thread (CLOCK_THREAD_CPUTIME_ID: what a
/// thread costs, whether or not it was waiting for a core) or by the whole process.
inline double cpu_seconds(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
inline double thread_cpu_seconds() { return cpu_seconds(CLOCK_THREAD_CPUTIME_ID); }
inline double process_cpu_seconds() { return cpu_seconds(CLOCK_PROCESS_CPUTIME_ID); }

}  // namespace cubemap_slam
