#pragma once
// Counters of everything that went wrong (and right) on the bus. Plain integers written by the
// one thread that owns the socket/receivers; copy the struct out to report it elsewhere.
#include <cstdint>
#include <string>

namespace stickslip::proto {

struct BusStats {
  // Receive path, per frame (a rejected frame is counted once, under its first failure).
  uint64_t rx_frames = 0;      // every frame read from the socket or log
  uint64_t rx_ok = 0;          // frames accepted and used
  uint64_t unknown_ids = 0;    // ids this node does not consume
  uint64_t remote_frames = 0;  // RTR frames on a data id
  uint64_t dlc_errors = 0;
  uint64_t crc_errors = 0;
  uint64_t repeats = 0;        // alive counter unchanged
  uint64_t counter_jumps = 0;  // alive counter advanced by more than the allowed delta
  uint64_t lost_frames = 0;    // frames skipped within the allowed delta (frame still used)
  uint64_t out_of_range = 0;   // payload outside the DBC: a signal's range, or a reserved bit set
  uint64_t timeouts = 0;       // a message went stale (counted once per episode)
  // Socket and controller.
  uint64_t rx_overflows = 0;   // frames the kernel dropped because we read too slowly
  uint64_t error_frames = 0;
  uint64_t bus_off = 0;
  uint64_t controller_errors = 0;  // CAN_ERR_CRTL: error passive/warning, buffer overflows
  uint64_t protocol_errors = 0;    // CAN_ERR_PROT / CAN_ERR_ACK / CAN_ERR_BUSERROR
  uint64_t restarts = 0;           // CAN_ERR_RESTARTED
  uint64_t tx_frames = 0;
  uint64_t tx_retries = 0;     // ENOBUFS/EAGAIN: queued and sent later
  uint64_t tx_dropped = 0;     // pending queue full: oldest frame dropped
  uint64_t io_errors = 0;      // other send/recv errors

  // Sum of all receive failures (what a health check compares against zero).
  uint64_t rx_rejected() const noexcept {
    return unknown_ids + remote_frames + dlc_errors + crc_errors + repeats + counter_jumps +
           out_of_range;
  }
};

// Calls f(name, value) for every counter, in declaration order (for reports and JSON).
template <class F>
void for_each_counter(const BusStats& s, F&& f) {
#define STICKSLIP_PROTO_C(n) f(#n, s.n)
  STICKSLIP_PROTO_C(rx_frames); STICKSLIP_PROTO_C(rx_ok); STICKSLIP_PROTO_C(unknown_ids);
  STICKSLIP_PROTO_C(remote_frames); STICKSLIP_PROTO_C(dlc_errors); STICKSLIP_PROTO_C(crc_errors);
  STICKSLIP_PROTO_C(repeats); STICKSLIP_PROTO_C(counter_jumps); STICKSLIP_PROTO_C(lost_frames);
  STICKSLIP_PROTO_C(out_of_range); STICKSLIP_PROTO_C(timeouts); STICKSLIP_PROTO_C(rx_overflows);
  STICKSLIP_PROTO_C(error_frames); STICKSLIP_PROTO_C(bus_off);
  STICKSLIP_PROTO_C(controller_errors); STICKSLIP_PROTO_C(protocol_errors);
  STICKSLIP_PROTO_C(restarts); STICKSLIP_PROTO_C(tx_frames); STICKSLIP_PROTO_C(tx_retries);
  STICKSLIP_PROTO_C(tx_dropped); STICKSLIP_PROTO_C(io_errors);
#undef STICKSLIP_PROTO_C
}

// "rx_frames=12 rx_ok=10 ..." (allocates; not for the real-time path).
std::string describe(const BusStats& s);

}  // namespace stickslip::proto
