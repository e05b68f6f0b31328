#pragma once
// One message's receive path: frame checks, E2E sequence, ranges, freshness. Every failure is
// counted in the shared BusStats and the message is left untouched, so a rejected frame is
// never used.
#include "stickslip/proto/e2e.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::proto {

RxResult to_rx_result(DecodeResult r) noexcept;
// Counts a failed frame under its result in stats.
void count_rejection(RxResult r, BusStats& stats) noexcept;

template <class Msg>
class Receiver {
 public:
  explicit Receiver(BusStats& stats, uint64_t timeout_ns = Msg::kTimeoutNs,
                    uint8_t max_delta = kDefaultMaxDeltaCounter) noexcept
      : stats_(&stats), e2e_(timeout_ns, max_delta) {}

  // Feeds one frame with this message's id (dispatch on Msg::kId first). On Ok, latest() is
  // the new message. Does not count rx_frames (the caller counts each frame it reads once).
  RxResult on_frame(const can_frame& f, uint64_t now_ns) noexcept {
    RxResult r = to_rx_result(detail::verify(f, Msg::kId, Msg::kDlc));
    if (r == RxResult::Ok) r = e2e_.check_counter(detail::alive_counter(f), *stats_);
    Msg m;
    if (r == RxResult::Ok) r = to_rx_result(unpack(f, m));
    if (r != RxResult::Ok) {
      count_rejection(r, *stats_);
      return r;
    }
    latest_ = m;
    e2e_.accepted(now_ns);
    ++stats_->rx_ok;
    return r;
  }
  // Whether latest() may be used now (see E2EChecker::fresh).
  bool fresh(uint64_t now_ns) noexcept { return e2e_.fresh(now_ns, *stats_); }
  const Msg& latest() const noexcept { return latest_; }
  uint64_t last_rx_ns() const noexcept { return e2e_.last_ok_ns(); }

 private:
  BusStats* stats_;
  E2EChecker e2e_;
  Msg latest_{};
};

}  // namespace stickslip::proto

#include <tuple>

namespace stickslip::proto {

// The receive side of one node: a Receiver per consumed message, dispatching by id. Frames
// with any other id are counted as unknown_ids and dropped.
template <class... Msgs>
class RxSet {
 public:
  explicit RxSet(BusStats& stats) noexcept : stats_(&stats), rx_(Receiver<Msgs>(stats)...) {}

  RxResult on_frame(const can_frame& f, uint64_t now_ns) noexcept {
    ++stats_->rx_frames;
    RxResult r = RxResult::UnknownId;
    const bool known = !(f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) &&
                       ((dispatch<Msgs>(f, now_ns, r)) || ...);
    if (!known) count_rejection(r, *stats_);
    return r;
  }
  template <class M>
  Receiver<M>& get() noexcept { return std::get<Receiver<M>>(rx_); }
  // The ids to pass to CanSocket::open.
  static constexpr std::array<uint32_t, sizeof...(Msgs)> ids() noexcept { return {Msgs::kId...}; }

 private:
  template <class M>
  bool dispatch(const can_frame& f, uint64_t now_ns, RxResult& r) noexcept {
    if ((f.can_id & CAN_SFF_MASK) != M::kId) return false;
    r = get<M>().on_frame(f, now_ns);
    return true;
  }
  BusStats* stats_;
  std::tuple<Receiver<Msgs>...> rx_;
};

}  // namespace stickslip::proto
