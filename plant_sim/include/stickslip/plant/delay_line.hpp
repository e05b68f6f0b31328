#pragma once
// The rig's two delays, shared by plant_sim's rig and `stickslip eval` so that both delay a
// loop the same way (and lockstep HIL still agrees with eval trace for trace):
//   sensor delay:    what a status frame reports at t is the drive's state at t - sensor_delay
//                    (SensorDelay: samples of each plant step, read back at an earlier time);
//   actuation delay: a setpoint that arrives at t takes effect at t + actuation_delay
//                    (ActuationDelay: setpoints queued with their arrival time).
// Both hold a fixed number of entries, allocated at construction; push and read allocate
// nothing. A delay that needs more entries than they hold is refused when they are built.
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "stickslip/common/error.hpp"

namespace stickslip::plant {

// The delays of one rig [s].
struct LoopDelays {
  double sensor = 0;     // status frames report the state this long before they are sent
  double actuation = 0;  // a setpoint takes effect this long after it arrives
  double total() const { return sensor + actuation; }
};

// Throws InputError naming `what` unless 0 <= delay <= kMaxLoopDelay.
constexpr double kMaxLoopDelay = 0.5;  // [s]
inline void check_delay(const std::string& what, double delay) {
  if (!(delay >= 0 && delay <= kMaxLoopDelay))
    throw InputError(what, "is " + std::to_string(delay) + " s; a loop delay must be in [0, " +
                               std::to_string(kMaxLoopDelay) + "] s");
}

// Samples of K values at nondecreasing times, read back linearly interpolated at an earlier
// time (clamped to the oldest sample kept). `step` is the sampling interval the capacity is
// sized for.
template <int K>
class SensorDelay {
 public:
  using Row = std::array<double, K>;
  SensorDelay(double delay, double step)
      : delay_(delay),
        rows_(static_cast<std::size_t>(std::ceil(delay / step + 1e-9)) + 3),
        times_(rows_.size()) {}

  double delay() const { return delay_; }
  void push(double t, const Row& v) noexcept {
    head_ = (head_ + 1) % rows_.size();
    rows_[head_] = v;
    times_[head_] = t;
    if (n_ < rows_.size()) ++n_;
  }
  // The values at now - delay (the newest sample if the delay is 0 or none is older).
  Row at(double now) const noexcept {
    const double t = now - delay_;
    std::size_t i = head_;
    for (std::size_t k = 1; k < n_; ++k) {
      const std::size_t j = (i + rows_.size() - 1) % rows_.size();
      if (times_[i] <= t + 1e-9) break;
      if (times_[j] <= t + 1e-9) return lerp(j, i, t);
      i = j;
    }
    return rows_[i];
  }

 private:
  Row lerp(std::size_t a, std::size_t b, double t) const noexcept {
    const double span = times_[b] - times_[a];
    const double f = span > 0 ? (t - times_[a]) / span : 1.0;
    if (f <= 1e-9) return rows_[a];
    Row r;
    for (int k = 0; k < K; ++k) r[k] = rows_[a][k] + f * (rows_[b][k] - rows_[a][k]);
    return r;
  }
  double delay_;
  std::vector<Row> rows_;
  std::vector<double> times_;
  std::size_t head_ = 0, n_ = 0;
};

// Setpoints queued at their arrival time; each takes effect `delay` later. `max_rate` is the
// highest setpoint rate the capacity is sized for [1/s]; a queue that is full drops its oldest.
class ActuationDelay {
 public:
  ActuationDelay(double delay, double max_rate)
      : delay_(delay), q_(static_cast<std::size_t>(std::ceil(delay * max_rate + 1e-9)) + 4) {}

  double delay() const { return delay_; }
  void push(double arrival, double value) noexcept {
    if (n_ == q_.size()) pop();
    q_[(first_ + n_) % q_.size()] = {arrival, value};
    ++n_;
  }
  // The newest setpoint whose time has come at `now` (arrival + delay <= now), removed with
  // those before it; false if none has come due.
  bool due(double now, double& value, double& effective_time) noexcept {
    bool any = false;
    while (n_ > 0 && q_[first_].arrival + delay_ <= now + 1e-9) {
      value = q_[first_].value;
      effective_time = q_[first_].arrival + delay_;
      pop();
      any = true;
    }
    return any;
  }
  std::size_t pending() const { return n_; }

 private:
  struct Entry {
    double arrival = 0, value = 0;
  };
  void pop() noexcept {
    first_ = (first_ + 1) % q_.size();
    --n_;
  }
  double delay_;
  std::vector<Entry> q_;
  std::size_t first_ = 0, n_ = 0;
};

}  // namespace stickslip::plant
