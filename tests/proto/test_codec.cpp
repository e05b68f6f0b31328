// Generated codec against byte images worked out by hand from the DBC layout, plus round trips
// and every decode rejection.
#include <catch2/catch.hpp>

#include <array>

#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/proto/lockstep.hpp"

using namespace stickslip::proto;

namespace {
can_frame frame_of(uint32_t id, std::array<uint8_t, 8> d, uint8_t len = 8) {
  can_frame f{};
  f.can_id = id;
  f.len = len;
  for (std::size_t i = 0; i < 8; ++i) f.data[i] = d[i];
  return f;
}
void reseal(can_frame& f) { f.data[0] = frame_crc(f.can_id & CAN_SFF_MASK, f.data, f.len); }
}  // namespace

TEST_CASE("SpeedSetpoint packs speed as 16-bit Intel at bit 16, 0.001 rad/s") {
  can_frame f;
  REQUIRE(encode(SpeedSetpoint{12.345}, 5, f) == EncodeResult::Ok);
  CHECK(f.can_id == 0x100);
  CHECK(f.len == 8);
  CHECK(f.data[1] == 0x05);  // alive counter
  CHECK(f.data[2] == 0x39);  // 12345 = 0x3039, little endian
  CHECK(f.data[3] == 0x30);
  const std::array<uint8_t, 9> stream{0x00, 0x01, 0x05, 0x39, 0x30, 0, 0, 0, 0};
  CHECK(f.data[0] == crc8_sae_j1850(stream.data(), stream.size()));
  SpeedSetpoint back;
  REQUIRE(decode(f, back) == DecodeResult::Ok);
  CHECK(back.speed == Approx(12.345).margin(1e-9));
}

TEST_CASE("TopDriveStatus packs signed speed and 18-bit torque across byte boundaries") {
  TopDriveStatus m;
  m.speed = -1.5;            // raw -750 = 0xFD12 (16 bits) at bit 12
  m.motor_torque = -100000;  // raw -100000 = 0x27960 (18 bits) at bit 28
  m.status_word = TopDriveStatus::kStatusWordFault | TopDriveStatus::kStatusWordEnabled;
  can_frame f;
  REQUIRE(encode(m, 15, f) == EncodeResult::Ok);
  const uint64_t expect = (uint64_t{15} << 8) | (uint64_t{0xFD12} << 12) |
                          (uint64_t{0x27960} << 28) | (uint64_t{0x18} << 48);
  for (unsigned i = 1; i < 8; ++i) CHECK(f.data[i] == static_cast<uint8_t>(expect >> (8 * i)));
  TopDriveStatus back;
  REQUIRE(decode(f, back) == DecodeResult::Ok);
  CHECK(back.speed == Approx(-1.5));
  CHECK(back.motor_torque == -100000.0);
  CHECK(back.status_word == 0x18);
}

TEST_CASE("every message round-trips at its range limits") {
  can_frame f;
  ControllerStatus cs{ControllerMode::Fault, ControllerKind::StiffPi, 16383, true, -60.0, 65535.0};
  REQUIRE(encode(cs, 0, f) == EncodeResult::Ok);
  ControllerStatus cs2;
  REQUIRE(decode(f, cs2) == DecodeResult::Ok);
  CHECK(cs2.mode == ControllerMode::Fault);
  CHECK(cs2.active_controller == ControllerKind::StiffPi);
  CHECK(cs2.deadline_misses == 16383);
  CHECK(cs2.model_mismatch);
  CHECK(cs2.est_bit_speed == Approx(-60.0));
  CHECK(cs2.last_solve_time == 65535.0);

  DrillerCommand dc{true, ControllerMode::Active, ControllerKind::LinearMpc, 50.0, 16000.0};
  REQUIRE(encode(dc, 9, f) == EncodeResult::Ok);
  DrillerCommand dc2;
  REQUIRE(decode(f, dc2) == DecodeResult::Ok);
  CHECK(dc2.enable);
  CHECK(dc2.mode_request == ControllerMode::Active);
  CHECK(dc2.controller_request == ControllerKind::LinearMpc);
  CHECK(dc2.target_bit_speed == Approx(50.0));
  CHECK(dc2.bit_depth == Approx(16000.0));

  ControllerHeartbeat hb{NodeState::Run, 4294967295.0};
  REQUIRE(encode(hb, 1, f) == EncodeResult::Ok);
  ControllerHeartbeat hb2;
  REQUIRE(decode(f, hb2) == DecodeResult::Ok);
  CHECK(hb2.uptime == 4294967295.0);

  SimTruth st{60.0, 100000};
  REQUIRE(encode(st, 2, f) == EncodeResult::Ok);
  SimTruth st2;
  REQUIRE(decode(f, st2) == DecodeResult::Ok);
  CHECK(st2.bit_speed == Approx(60.0));
  CHECK(st2.surface_torque == 100000.0);
}

TEST_CASE("encode refuses values outside the DBC range and NaN") {
  can_frame f;
  CHECK(encode(SpeedSetpoint{50.0006}, 0, f) == EncodeResult::OutOfRange);
  CHECK(encode(SpeedSetpoint{-0.001}, 0, f) == EncodeResult::OutOfRange);
  CHECK(encode(SpeedSetpoint{std::nan("")}, 0, f) == EncodeResult::OutOfRange);
  CHECK(encode(DrillerCommand{true, ControllerMode::Fault, ControllerKind::Nmpc, 1.0}, 0, f) ==
        EncodeResult::OutOfRange);  // the panel may only request STANDBY or ACTIVE
  TopDriveStatus t;
  t.status_word = 1u << 5;  // undefined status bit
  CHECK(encode(t, 0, f) == EncodeResult::OutOfRange);
}

TEST_CASE("decode rejects wrong id, remote frames, wrong DLC, bad CRC and out-of-range values") {
  can_frame good;
  REQUIRE(encode(SpeedSetpoint{1.0}, 3, good) == EncodeResult::Ok);
  SpeedSetpoint m{7.0};

  can_frame f = good;
  f.can_id = 0x101;
  CHECK(decode(f, m) == DecodeResult::UnknownId);
  f = good;
  f.can_id = 0x100 | CAN_EFF_FLAG;
  CHECK(decode(f, m) == DecodeResult::UnknownId);
  f = good;
  f.can_id |= CAN_RTR_FLAG;
  CHECK(decode(f, m) == DecodeResult::RemoteFrame);
  f = good;
  f.len = 7;
  CHECK(decode(f, m) == DecodeResult::WrongDlc);
  f = good;
  f.data[4] ^= 0x01;  // a flipped bit in a spare byte
  CHECK(decode(f, m) == DecodeResult::BadCrc);
  f = good;
  f.data[0] ^= 0x80;
  CHECK(decode(f, m) == DecodeResult::BadCrc);
  f = frame_of(0x100, {0, 0, 0x51, 0xC3, 0, 0, 0, 0});  // 50001 = 50.001 rad/s
  reseal(f);
  CHECK(decode(f, m) == DecodeResult::OutOfRange);
  CHECK(m.speed == 7.0);  // untouched on every failure

  ControllerStatus cs;
  f = frame_of(0x110, {0, 0x40, 0x01, 0, 0, 0, 0, 0});  // ActiveController (bits 14..16) = 5
  reseal(f);
  CHECK(decode(f, cs) == DecodeResult::OutOfRange);
}

TEST_CASE("decode rejects a set bit that no signal of the message defines, CRC valid") {
  // SpeedSetpoint defines bits 0..11 (CRC, counter) and 16..31 (Speed): 12..15 and 32..63 are
  // reserved. A sender on another layout of the message would set them.
  can_frame good;
  REQUIRE(encode(SpeedSetpoint{7.0}, 3, good) == EncodeResult::Ok);
  CHECK(SpeedSetpoint::kDefinedBits == 0x00000000FFFF0FFFu);
  SpeedSetpoint m{1.0};
  for (unsigned bit : {12u, 15u, 32u, 47u, 63u}) {
    can_frame f = good;
    f.data[bit / 8] = static_cast<uint8_t>(f.data[bit / 8] | (1u << (bit % 8)));
    reseal(f);
    CAPTURE(bit);
    CHECK(decode(f, m) == DecodeResult::ReservedBits);
    CHECK(m.speed == 1.0);  // untouched
  }
  CHECK(std::string(to_string(DecodeResult::ReservedBits)) == "reserved bit set");
  // A message whose signals cover every bit has none to reject.
  CHECK(ControllerStatus::kDefinedBits == ~uint64_t{0});
  // DrillerCommand: bit 15 between ModeRequest and ControllerRequest is reserved.
  can_frame d;
  REQUIRE(encode(DrillerCommand{true, ControllerMode::Active, ControllerKind::Nmpc, 7.0}, 1, d) ==
          EncodeResult::Ok);
  DrillerCommand dc;
  REQUIRE(decode(d, dc) == DecodeResult::Ok);
  d.data[1] = static_cast<uint8_t>(d.data[1] | 0x80u);
  reseal(d);
  CHECK(decode(d, dc) == DecodeResult::ReservedBits);
}

TEST_CASE("Motorola (@0) helpers follow DBC sawtooth bit numbering") {
  uint8_t d[8] = {};
  detail::put_motorola(d, 7, 16, 0x1234);  // MSB at byte 0 bit 7: plain big endian
  CHECK(d[0] == 0x12);
  CHECK(d[1] == 0x34);
  CHECK(detail::get_motorola(d, 7, 16) == 0x1234);
  uint8_t e[8] = {};
  detail::put_motorola(e, 3, 8, 0xAB);  // byte 0 bits 3..0, then byte 1 bits 7..4
  CHECK(e[0] == 0x0A);
  CHECK(e[1] == 0xB0);
  CHECK(detail::get_motorola_signed(e, 3, 8) == static_cast<int8_t>(0xAB));
}

TEST_CASE("decode_any dispatches by id and the DBC receiver lists keep SimTruth from the controller") {
  can_frame f;
  REQUIRE(encode(PlantHeartbeat{NodeState::Run, 12.0}, 4, f) == EncodeResult::Ok);
  bool got = false;
  CHECK(decode_any(f, [&](const auto& m) {
          if constexpr (std::is_same_v<std::decay_t<decltype(m)>, PlantHeartbeat>) got = m.uptime == 12.0;
        }) == DecodeResult::Ok);
  CHECK(got);
  f.can_id = 0x7FF;
  CHECK(decode_any(f, [](const auto&) {}) == DecodeResult::UnknownId);
  for (uint32_t id : rx::kStickslipd) CHECK(id != SimTruth::kId);
  CHECK(rx::kStickslipd.size() == 3);
  // plant_sim: the setpoint, the heartbeat, and the controller's status (its lockstep tick).
  CHECK(rx::kPlantSim == std::array<uint32_t, 3>{SpeedSetpoint::kId, ControllerStatus::kId,
                                                 ControllerHeartbeat::kId});
  CHECK(rx::kLogger.size() == kMessages.size());
  CHECK(describe(SpeedSetpoint{1.5}) == "SpeedSetpoint speed=1.500 rad/s");
}

TEST_CASE("the lockstep handshake: a PlantHeartbeat closes the period, a ControllerStatus ends the tick") {
  using namespace stickslip::proto;
  can_frame hb{}, st{}, sp{};
  hb.can_id = PlantHeartbeat::kId;
  st.can_id = ControllerStatus::kId;
  sp.can_id = SpeedSetpoint::kId;
  CHECK(lockstep::closes_period(hb));
  CHECK_FALSE(lockstep::closes_period(st));
  CHECK_FALSE(lockstep::closes_period(sp));
  CHECK(lockstep::ends_tick(st));
  CHECK_FALSE(lockstep::ends_tick(hb));
  CHECK_FALSE(lockstep::ends_tick(sp));
  // The same 11 bits in an extended or an error frame are neither.
  can_frame eff = hb, err = st;
  eff.can_id |= CAN_EFF_FLAG;
  err.can_id |= CAN_ERR_FLAG;
  CHECK_FALSE(lockstep::closes_period(eff));
  CHECK_FALSE(lockstep::ends_tick(err));
}
