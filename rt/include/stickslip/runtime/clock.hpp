#pragma once
// CLOCK_MONOTONIC in integer nanoseconds, and absolute sleeps on it; CLOCK_REALTIME, the clock of
// the kernel's receive timestamps (SO_TIMESTAMP) and of candump logs, and its offset. Real-time safe: no
// allocation; clock_gettime is a vDSO call (no syscall) on x86-64 and arm64.
#include <time.h>

#include <cstdint>

namespace stickslip::runtime {

inline constexpr int64_t kNsPerSec = 1'000'000'000;
inline constexpr int64_t kNsPerMs = 1'000'000;
inline constexpr int64_t kNsPerUs = 1'000;

inline int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSec + ts.tv_nsec;
}

inline int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSec + ts.tv_nsec;
}

// CLOCK_REALTIME - CLOCK_MONOTONIC [s], sampled once by a log that stamps its monotonic times
// with unix time (to line up with candump and the other processes).
inline double realtime_offset_s() noexcept {
  timespec rt{}, mt{};
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mt);
  return static_cast<double>(rt.tv_sec - mt.tv_sec) +
         1e-9 * static_cast<double>(rt.tv_nsec - mt.tv_nsec);
}

inline timespec to_timespec(int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / kNsPerSec);
  ts.tv_nsec = static_cast<long>(ns % kNsPerSec);
  return ts;
}

// CPU time of this thread and of the whole process [s]: what a benchmark or a report states
// where wall time would follow the machine's load.
inline double thread_cpu_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
inline double process_cpu_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Sleeps until CLOCK_MONOTONIC reaches t_ns (clock_nanosleep with TIMER_ABSTIME; an absolute
// deadline does not drift when the sleep is interrupted and restarted).
inline void sleep_until(int64_t t_ns) noexcept {
  const timespec ts = to_timespec(t_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace stickslip::runtime
