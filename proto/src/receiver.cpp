#include "stickslip/proto/receiver.hpp"

namespace stickslip::proto {

RxResult to_rx_result(DecodeResult r) noexcept {
  switch (r) {
    case DecodeResult::Ok: return RxResult::Ok;
    case DecodeResult::UnknownId: return RxResult::UnknownId;
    case DecodeResult::RemoteFrame: return RxResult::RemoteFrame;
    case DecodeResult::WrongDlc: return RxResult::WrongDlc;
    case DecodeResult::BadCrc: return RxResult::BadCrc;
    case DecodeResult::OutOfRange: return RxResult::OutOfRange;
    // A payload outside the DBC's layout: counted with the out-of-range ones (BusStats).
    case DecodeResult::ReservedBits: return RxResult::OutOfRange;
  }
  return RxResult::OutOfRange;
}

void count_rejection(RxResult r, BusStats& s) noexcept {
  switch (r) {
    case RxResult::Ok: return;
    case RxResult::UnknownId: ++s.unknown_ids; return;
    case RxResult::RemoteFrame: ++s.remote_frames; return;
    case RxResult::WrongDlc: ++s.dlc_errors; return;
    case RxResult::BadCrc: ++s.crc_errors; return;
    case RxResult::Repeated: ++s.repeats; return;
    case RxResult::CounterJump: ++s.counter_jumps; return;
    case RxResult::OutOfRange: ++s.out_of_range; return;
  }
}

}  // namespace stickslip::proto
