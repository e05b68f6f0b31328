#pragma once
// Receiver-side E2E state of one message id: alive-counter sequence and freshness.
// Time is a monotonic clock in ns passed in by the caller (no clock reads here).
#include <linux/can.h>

#include <cstdint>

#include "stickslip/proto/bus_stats.hpp"

namespace stickslip::proto {

enum class RxResult : uint8_t {
  Ok,
  UnknownId,
  RemoteFrame,
  WrongDlc,
  BadCrc,
  Repeated,     // same counter as the last accepted frame: a stuck or replaying sender
  CounterJump,  // counter advanced by more than max_delta: frames lost or sender restarted
  OutOfRange,
};
const char* to_string(RxResult r) noexcept;

// Allowed counter advance per frame: 1 is in sequence, 2 tolerates one lost frame.
inline constexpr uint8_t kDefaultMaxDeltaCounter = 2;

class E2EChecker {
 public:
  E2EChecker(uint64_t timeout_ns, uint8_t max_delta = kDefaultMaxDeltaCounter) noexcept
      : timeout_ns_(timeout_ns), max_delta_(max_delta) {}

  // Sequence check of a frame whose CRC already passed. The first frame (and the first after
  // a timeout) is accepted as is. A jump resynchronises to the new counter, so only the
  // jumping frame is rejected.
  RxResult check_counter(uint8_t counter, BusStats& stats) noexcept;
  // Records an accepted frame's arrival.
  void accepted(uint64_t now_ns) noexcept {
    last_ok_ns_ = now_ns;
    seen_ = true;
    stale_ = false;
  }
  // False before the first accepted frame and once timeout_ns passed since the last one;
  // counts one timeout per stale episode.
  bool fresh(uint64_t now_ns, BusStats& stats) noexcept;
  uint64_t last_ok_ns() const noexcept { return last_ok_ns_; }
  uint64_t timeout_ns() const noexcept { return timeout_ns_; }

 private:
  uint64_t timeout_ns_;
  uint64_t last_ok_ns_ = 0;
  uint8_t max_delta_;
  uint8_t last_counter_ = 0;
  bool have_counter_ = false;
  bool seen_ = false;
  bool stale_ = false;
};

}  // namespace stickslip::proto
