#include "stickslip/proto/e2e.hpp"

namespace stickslip::proto {

RxResult E2EChecker::check_counter(uint8_t counter, BusStats& stats) noexcept {
  counter &= 0x0Fu;
  if (!have_counter_ || stale_) {  // (re)synchronise: nothing to compare against
    have_counter_ = true;
    last_counter_ = counter;
    return RxResult::Ok;
  }
  const auto delta = static_cast<uint8_t>((counter - last_counter_) & 0x0Fu);
  last_counter_ = counter;  // also on a jump: resynchronise so the next frame is in sequence
  if (delta == 0) return RxResult::Repeated;
  if (delta > max_delta_) return RxResult::CounterJump;
  stats.lost_frames += delta - 1u;
  return RxResult::Ok;
}

bool E2EChecker::fresh(uint64_t now_ns, BusStats& stats) noexcept {
  if (!seen_) return false;
  if (now_ns - last_ok_ns_ <= timeout_ns_) return true;
  if (!stale_) {
    stale_ = true;
    ++stats.timeouts;
  }
  return false;
}

const char* to_string(RxResult r) noexcept {
  switch (r) {
    case RxResult::Ok: return "ok";
    case RxResult::UnknownId: return "unknown id";
    case RxResult::RemoteFrame: return "remote frame";
    case RxResult::WrongDlc: return "wrong DLC";
    case RxResult::BadCrc: return "bad CRC";
    case RxResult::Repeated: return "repeated counter";
    case RxResult::CounterJump: return "counter jump";
    case RxResult::OutOfRange: return "out of range";
  }
  return "?";
}

}  // namespace stickslip::proto
