#pragma once
// A fixed-rate schedule on CLOCK_MONOTONIC: tick k is due at start + k * period; wait_next()
// sleeps until the next due time with an absolute clock_nanosleep, so the rate does not drift
// with the work done in each tick. Lateness is how long after its due time the thread woke.
// A tick more than one period late is not run twice: the schedule skips to the next due time
// after now and counts the ticks skipped (an overrun).
#include <cstdint>

#include "stickslip/runtime/clock.hpp"

namespace stickslip::runtime {

struct Tick {
  uint64_t index = 0;        // number of the tick on the schedule (skipped ones included)
  int64_t due_ns = 0;        // when it was due
  int64_t woke_ns = 0;       // when the thread woke for it
  int64_t lateness_ns = 0;   // woke_ns - due_ns (>= 0 up to clock granularity)
  uint64_t skipped = 0;      // ticks skipped just before this one (overrun)
};

class FixedRateLoop {
 public:
  // The first tick is due at start_ns (default: one period from now).
  explicit FixedRateLoop(int64_t period_ns, int64_t start_ns = 0) noexcept
      : period_(period_ns), next_(start_ns > 0 ? start_ns : now_ns() + period_ns) {}

  Tick wait_next() noexcept {
    Tick t;
    const int64_t before = now_ns();
    if (before - next_ >= period_) {  // overrun: realign on the grid, after now
      const int64_t behind = (before - next_) / period_;
      t.skipped = static_cast<uint64_t>(behind);
      skipped_total_ += t.skipped;
      next_ += behind * period_;
      index_ += static_cast<uint64_t>(behind);
    }
    sleep_until(next_);
    t.woke_ns = now_ns();
    t.due_ns = next_;
    t.index = index_;
    t.lateness_ns = t.woke_ns - t.due_ns;
    next_ += period_;
    ++index_;
    return t;
  }

  // Moves the next due time (and the grid after it) by delta_ns: phase-locking to the plant
  // (daemon/app/include/stickslip/daemon/supervisor/phase_lock.hpp). Keep |delta| well under a period.
  void shift(int64_t delta_ns) noexcept { next_ += delta_ns; }

  int64_t period_ns() const noexcept { return period_; }
  int64_t next_due_ns() const noexcept { return next_; }
  uint64_t skipped_total() const noexcept { return skipped_total_; }

 private:
  int64_t period_;
  int64_t next_;
  uint64_t index_ = 0;
  uint64_t skipped_total_ = 0;
};

}  // namespace stickslip::runtime
