#pragma once
// Minimal futex wrappers over a std::atomic<uint32_t> (Linux). wait_until takes an absolute
// CLOCK_MONOTONIC deadline (FUTEX_WAIT_BITSET), so a wait restarted after a signal or a
// spurious wake-up does not extend the deadline.
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>

#include "stickslip/runtime/clock.hpp"

namespace stickslip::runtime {

static_assert(sizeof(std::atomic<uint32_t>) == sizeof(uint32_t));

inline uint32_t* futex_word(std::atomic<uint32_t>& a) noexcept {
  return reinterpret_cast<uint32_t*>(&a);
}

// Wakes every thread waiting on `a`.
inline void futex_wake_all(std::atomic<uint32_t>& a) noexcept {
  syscall(SYS_futex, futex_word(a), FUTEX_WAKE_PRIVATE, INT32_MAX, nullptr, nullptr, 0);
}

// Blocks while a == expected, until woken or until deadline_ns (0: no deadline).
// Returns false on timeout. Spurious returns are possible; callers re-check their condition.
inline bool futex_wait_until(std::atomic<uint32_t>& a, uint32_t expected,
                             int64_t deadline_ns) noexcept {
  timespec ts{};
  timespec* pts = nullptr;
  if (deadline_ns > 0) {
    ts = to_timespec(deadline_ns);
    pts = &ts;
  }
  const long r = syscall(SYS_futex, futex_word(a), FUTEX_WAIT_BITSET_PRIVATE, expected, pts,
                         nullptr, FUTEX_BITSET_MATCH_ANY);
  return !(r == -1 && errno == ETIMEDOUT);
}

}  // namespace stickslip::runtime
