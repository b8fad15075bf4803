#pragma once
// Private to haptics/: the clocks the servo loop and the device I/O threads read, in nanoseconds, and the
// conversion for clock_nanosleep's absolute deadlines. No allocation, no locks: safe on the servo thread.
#include <time.h>

#include <cstdint>

namespace kinhaptics::haptics::internal {

/// CLOCK_MONOTONIC [ns].
inline std::uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

/// CPU time of the calling thread, CLOCK_THREAD_CPUTIME_ID [ns].
inline std::uint64_t ThreadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

/// ns [ns] as a timespec.
inline timespec ToTimespec(std::uint64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000ull);
  ts.tv_nsec = static_cast<long>(ns % 1000000000ull);
  return ts;
}

}  // namespace kinhaptics::haptics::internal
