#pragma once
// Phase-locks the control tick to the plant's status frames. The loop keeps its fixed period on
// CLOCK_MONOTONIC, but the plant publishes on its own clock: at an arbitrary phase, the newest
// status is anywhere from 0 to one status interval old when the tick reads it, and so is the
// setpoint computed from it (status -> setpoint latency up to ~10 ms at 100 Hz). Each tick this
// measures the age of the newest status at the tick's due time and nudges the next due time so
// that the tick is due `margin` after a status frame arrives:
//
//   e = age - margin, wrapped into (-interval/2, interval/2]   (the nearest frame, either side)
//   shift = clamp(-gain * e, +-max_step)                       (negative: wake earlier)
//
// The margin absorbs the frames' arrival jitter (a tick that wakes before its frame reads a
// frame one interval old). A status older than `stale` intervals (frames lost) moves nothing.
// Pure arithmetic, no state but the counters: unit-tested in tests/daemon/test_supervisor.cpp.
#include <cstdint>

namespace stickslip::daemon::supervisor {

struct PhaseLockConfig {
  int64_t margin_ns = 500000;    // wake this long after the status frame (< interval / 2)
  double gain = 0.5;             // fraction of the phase error corrected per tick
  int64_t max_step_ns = 200000;  // at most this much shift per tick: a period varies by <= 1 %
  double stale = 1.5;            // ages beyond stale * interval: no correction
  int64_t period_ns = 0;         // the loop's period: lock only if it is a multiple of the
                                 // status interval (0: not checked)
};

class PhaseLock {
 public:
  explicit PhaseLock(PhaseLockConfig c = {}) noexcept : c_(c) {}

  // age_ns: the tick's due time minus the newest status frame's arrival (same clock; negative
  // if that frame came after the due time); interval_ns: the plant's status interval (measured;
  // <= 0: unknown). Returns the shift to apply to the next due time (0 if it cannot lock).
  int64_t update(int64_t age_ns, int64_t interval_ns) noexcept {
    if (!usable(age_ns, interval_ns)) {
      ++unlocked_;
      return 0;
    }
    // The error to the nearest frame, either side: (age - margin) wrapped into (-iv/2, iv/2].
    int64_t e = (age_ns - c_.margin_ns) % interval_ns;
    if (e < 0) e += interval_ns;
    if (e > interval_ns / 2) e -= interval_ns;
    int64_t shift = static_cast<int64_t>(-c_.gain * static_cast<double>(e));
    if (shift > c_.max_step_ns) shift = c_.max_step_ns;
    if (shift < -c_.max_step_ns) shift = -c_.max_step_ns;
    last_error_ = e;
    if (e > -c_.max_step_ns && e < c_.max_step_ns) ++locked_;
    return shift;
  }
  // A tick that cannot measure its phase (woke late, skipped ticks): counted, nothing moved.
  void skip() noexcept { ++unlocked_; }

  int64_t last_error_ns() const noexcept { return last_error_; }
  uint64_t locked_ticks() const noexcept { return locked_; }      // |error| < max_step
  uint64_t unlocked_ticks() const noexcept { return unlocked_; }  // no usable phase
  const PhaseLockConfig& config() const noexcept { return c_; }

 private:
  bool usable(int64_t age_ns, int64_t iv) const noexcept {
    if (iv <= 0 || 2 * c_.margin_ns >= iv) return false;
    if (age_ns > static_cast<int64_t>(c_.stale * static_cast<double>(iv)) || age_ns < -iv / 2)
      return false;  // frames lost, or a clock that does not match
    if (c_.period_ns > 0) {  // a tick every k status intervals, or no fixed phase to lock to
      const int64_t k = (c_.period_ns + iv / 2) / iv;
      const int64_t off = c_.period_ns - k * iv;
      if (k < 1 || off > iv / 50 || off < -iv / 50) return false;
    }
    return true;
  }

  PhaseLockConfig c_;
  int64_t last_error_ = 0;
  uint64_t locked_ = 0, unlocked_ = 0;
};

// Smoothed interval between consecutive arrivals of a periodic frame (for PhaseLock).
class IntervalEstimate {
 public:
  // arrival_ns: arrival time of a new frame. Gaps outside (0.5, 1.5) x the estimate (a lost
  // frame, a pause, a burst) and non-increasing times are left out; the eighth such gap in a
  // row is taken as a new rate.
  void on_arrival(int64_t arrival_ns) noexcept {
    if (last_ > 0 && arrival_ns > last_) {
      const int64_t d = arrival_ns - last_;
      if (est_ > 0 && 2 * d > est_ && 2 * d < 3 * est_) {
        est_ += (d - est_) / 8;
        rejected_ = 0;
      } else if (est_ <= 0 || ++rejected_ >= 8) {  // first, or the rate really changed
        est_ = d;
        rejected_ = 0;
      }
    }
    last_ = arrival_ns;
  }
  int64_t interval_ns() const noexcept { return est_; }
  int64_t last_arrival_ns() const noexcept { return last_; }

 private:
  int64_t last_ = 0, est_ = 0;
  int rejected_ = 0;
};

}  // namespace stickslip::daemon::supervisor
