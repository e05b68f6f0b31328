// Receiver: E2E sequence, freshness and counting; every failure leaves latest() untouched.
#include <catch2/catch.hpp>

#include "stickslip/proto/receiver.hpp"

using namespace stickslip::proto;

namespace {
constexpr uint64_t kMs = 1000000;
can_frame setpoint(double v, uint8_t counter) {
  can_frame f;
  REQUIRE(encode(SpeedSetpoint{v}, counter, f) == EncodeResult::Ok);
  return f;
}
}  // namespace

TEST_CASE("in-sequence frames are accepted, counter wraps 15 -> 0") {
  BusStats s;
  Receiver<SpeedSetpoint> rx(s);
  for (unsigned i = 0; i < 40; ++i)
    REQUIRE(rx.on_frame(setpoint(i * 0.1, static_cast<uint8_t>(i & 15)), i * 20 * kMs) == RxResult::Ok);
  CHECK(s.rx_ok == 40);
  CHECK(s.rx_rejected() == 0);
  CHECK(rx.latest().speed == Approx(3.9));
}

TEST_CASE("repeats and jumps are rejected and counted; one lost frame is tolerated") {
  BusStats s;
  Receiver<SpeedSetpoint> rx(s);
  REQUIRE(rx.on_frame(setpoint(1.0, 3), 0) == RxResult::Ok);
  CHECK(rx.on_frame(setpoint(2.0, 3), 1) == RxResult::Repeated);
  CHECK(rx.latest().speed == 1.0);
  CHECK(rx.on_frame(setpoint(3.0, 5), 2) == RxResult::Ok);  // delta 2: one frame lost
  CHECK(s.lost_frames == 1);
  CHECK(rx.on_frame(setpoint(4.0, 9), 3) == RxResult::CounterJump);
  CHECK(rx.latest().speed == 3.0);
  CHECK(rx.on_frame(setpoint(5.0, 10), 4) == RxResult::Ok);  // resynchronised on 9
  CHECK(rx.on_frame(setpoint(6.0, 9), 5) == RxResult::CounterJump);  // backwards = jump of 15
  CHECK(s.repeats == 1);
  CHECK(s.counter_jumps == 2);
  CHECK(s.rx_ok == 3);
}

TEST_CASE("frame errors are counted once each and never reach latest()") {
  BusStats s;
  Receiver<SpeedSetpoint> rx(s);
  REQUIRE(rx.on_frame(setpoint(1.0, 0), 0) == RxResult::Ok);
  can_frame f = setpoint(2.0, 1);
  f.len = 6;
  CHECK(rx.on_frame(f, 1) == RxResult::WrongDlc);
  f = setpoint(2.0, 1);
  f.data[3] ^= 0x10;
  CHECK(rx.on_frame(f, 2) == RxResult::BadCrc);
  f = setpoint(2.0, 1);
  f.can_id |= CAN_RTR_FLAG;
  CHECK(rx.on_frame(f, 3) == RxResult::RemoteFrame);
  f = setpoint(2.0, 1);
  f.data[2] = 0xFF;
  f.data[3] = 0xFF;  // 65.535 rad/s
  f.data[0] = frame_crc(0x100, f.data, 8);
  CHECK(rx.on_frame(f, 4) == RxResult::OutOfRange);
  f = setpoint(2.0, 1);
  f.can_id = 0x200;
  CHECK(rx.on_frame(f, 5) == RxResult::UnknownId);
  CHECK(rx.latest().speed == 1.0);
  CHECK(s.dlc_errors == 1);
  CHECK(s.crc_errors == 1);
  CHECK(s.remote_frames == 1);
  CHECK(s.out_of_range == 1);
  CHECK(s.unknown_ids == 1);
  // The out-of-range frame had a valid CRC, so its counter (1) counts: 2 is in sequence.
  CHECK(rx.on_frame(setpoint(2.0, 2), 6) == RxResult::Ok);
  // A reserved bit set (byte 5, no signal there), CRC valid: a payload outside the DBC's
  // layout, counted with the out-of-range frames; its counter (3) still counts.
  f = setpoint(3.0, 3);
  f.data[5] = 0x01;
  f.data[0] = frame_crc(0x100, f.data, 8);
  CHECK(rx.on_frame(f, 7) == RxResult::OutOfRange);
  CHECK(s.out_of_range == 2);
  CHECK(rx.latest().speed == 2.0);
  CHECK(rx.on_frame(setpoint(3.0, 4), 8) == RxResult::Ok);
}

TEST_CASE("timeout after 3 cycles: counted once, then a fresh frame resynchronises") {
  BusStats s;
  Receiver<SpeedSetpoint> rx(s);
  CHECK_FALSE(rx.fresh(0));  // nothing received yet
  CHECK(s.timeouts == 0);
  REQUIRE(rx.on_frame(setpoint(1.0, 0), 100 * kMs) == RxResult::Ok);
  CHECK(rx.fresh(100 * kMs + SpeedSetpoint::kTimeoutNs));
  CHECK_FALSE(rx.fresh(100 * kMs + SpeedSetpoint::kTimeoutNs + 1));
  CHECK_FALSE(rx.fresh(500 * kMs));
  CHECK(s.timeouts == 1);
  // After the timeout any counter is accepted (sender may have restarted).
  CHECK(rx.on_frame(setpoint(2.0, 11), 600 * kMs) == RxResult::Ok);
  CHECK(rx.fresh(600 * kMs));
  CHECK(SpeedSetpoint::kTimeoutNs == 60 * kMs);
  CHECK(TopDriveStatus::kTimeoutNs == 30 * kMs);
}
