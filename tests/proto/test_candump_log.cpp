// candump log format: writer output, parser acceptance and its line-numbered errors.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

#include "stickslip/common/error.hpp"
#include "stickslip/proto/candump_log.hpp"
#include "stickslip/proto/rig_messages.hpp"

using namespace stickslip::proto;

namespace {
constexpr uint64_t kT = 1436509052249713000ull;  // (1436509052.249713)
can_frame frame(uint32_t id, std::initializer_list<uint8_t> d) {
  can_frame f{};
  f.can_id = id;
  for (uint8_t b : d) f.data[f.len++] = b;
  return f;
}
}  // namespace

TEST_CASE("writer emits candump -L lines") {
  CandumpLogWriter w("vcan0", 4096);
  REQUIRE(w.log(frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}), kT));
  REQUIRE(w.log(frame(0x12345678 | CAN_EFF_FLAG, {0x01}), kT + 1000));
  can_frame r = frame(0x100 | CAN_RTR_FLAG, {});
  r.len = 8;
  REQUIRE(w.log(r, kT));
  REQUIRE(w.log(frame(0x7FF, {}), kT));
  std::string out;
  w.drain(out);
  CHECK(out ==
        "(1436509052.249713) vcan0 123#DEADBEEF\n"
        "(1436509052.249714) vcan0 12345678#01\n"
        "(1436509052.249713) vcan0 100#R8\n"
        "(1436509052.249713) vcan0 7FF#\n");
}

TEST_CASE("writer ring drops (and counts) lines when full, never blocks, wraps cleanly") {
  CandumpLogWriter w("vcan0", 200);  // room for 4 lines of 48 bytes
  const can_frame f = frame(0x100, {1, 2, 3, 4, 5, 6, 7, 8});
  int ok = 0;
  for (int i = 0; i < 6; ++i) ok += w.log(f, kT) ? 1 : 0;
  CHECK(ok == 4);
  CHECK(w.dropped() == 2);
  std::string out;
  for (int round = 0; round < 10; ++round) {  // wrap around the ring many times
    out.clear();
    w.drain(out);
    REQUIRE(w.log(f, kT));
    REQUIRE(w.log(f, kT));
  }
  out.clear();
  w.drain(out);
  CHECK(out == std::string("(1436509052.249713) vcan0 100#0102030405060708\n") +
                   "(1436509052.249713) vcan0 100#0102030405060708\n");
}

TEST_CASE("parser reads standard, extended, remote, error frames and dotted data") {
  LogRecord r;
  REQUIRE(parse_candump_line("(1436509052.249713) vcan0 123#DEADBEEF", r) == nullptr);
  CHECK(r.timestamp_ns == kT);
  CHECK(std::string(r.ifname) == "vcan0");
  CHECK(r.frame.can_id == 0x123);
  CHECK(r.frame.len == 4);
  CHECK(r.frame.data[3] == 0xEF);
  REQUIRE(parse_candump_line("(0.000001) can1 12345678#01.02", r) == nullptr);
  CHECK(r.frame.can_id == (0x12345678u | CAN_EFF_FLAG));
  CHECK(r.frame.len == 2);
  REQUIRE(parse_candump_line("(1.000000) vcan0 100#R", r) == nullptr);
  CHECK(r.frame.can_id == (0x100u | CAN_RTR_FLAG));
  CHECK(r.frame.len == 0);
  REQUIRE(parse_candump_line("(1.000000) vcan0 100#R3", r) == nullptr);
  CHECK(r.frame.len == 3);
  REQUIRE(parse_candump_line("(1.000000) vcan0 20000040#0000000000000000", r) == nullptr);
  CHECK((r.frame.can_id & CAN_ERR_FLAG) != 0);
  REQUIRE(parse_candump_line("(1.000000) vcan0 200#", r) == nullptr);
  CHECK(r.frame.len == 0);
}

TEST_CASE("parser rejects malformed lines with a reason") {
  LogRecord r;
  CHECK(parse_candump_line("1.0 vcan0 123#00", r) != nullptr);
  CHECK(parse_candump_line("(1.0) vcan0 123#00", r) != nullptr);  // 6 usec digits
  CHECK(parse_candump_line("(1.000000) vcan0 1234#00", r) != nullptr);
  CHECK(parse_candump_line("(1.000000) vcan0 800#00", r) != nullptr);
  CHECK(parse_candump_line("(1.000000) vcan0 123#0", r) != nullptr);
  CHECK(parse_candump_line("(1.000000) vcan0 123#000102030405060708", r) != nullptr);
  CHECK(parse_candump_line("(1.000000) vcan0 123#GG", r) != nullptr);
  CHECK(std::string(parse_candump_line("(1.000000) vcan0 123##1DEAD", r)).find("FD") !=
        std::string::npos);
  CHECK(parse_candump_line("(1.000000) vcan0 123", r) != nullptr);
}

TEST_CASE("parser rejects what the fuzzer found: huge timestamps, control chars, bad error ids") {
  LogRecord r;
  // KI-1: nanoseconds would not fit in 64 bits
  CHECK(parse_candump_line("(18446744073.000000) vcan0 123#00", r) != nullptr);
  CHECK(parse_candump_line("(18446744072.000000) vcan0 123#00", r) == nullptr);
  // KI-2: NUL or control characters in the interface name
  for (char bad : {'\0', '\t', '\x7f'}) {
    std::string line = "(1.000000) vcXan0 123#00";
    line[13] = bad;
    CHECK(parse_candump_line(line, r) != nullptr);
  }
  // KI-3: an error-frame id may not carry the extended or remote flag
  CHECK(parse_candump_line("(1.000000) vcan0 E0000040#0000000000000000", r) != nullptr);
  CHECK(parse_candump_line("(1.000000) vcan0 60000040#0000000000000000", r) != nullptr);
}

TEST_CASE("reader names the file and line of a malformed line; writer output reads back") {
  const std::string path = "proto_log_test.log";
  CandumpLogWriter w("vcan0");
  can_frame f;
  REQUIRE(encode(SpeedSetpoint{3.25}, 7, f) == EncodeResult::Ok);
  REQUIRE(w.log(f, kT));
  {
    std::string text;
    w.drain(text);
    std::ofstream(path) << text << "\n(2.000000) vcan0 100#XYZ\n";
  }
  CandumpLogReader reader(path);
  LogRecord rec;
  REQUIRE(reader.next(rec));
  SpeedSetpoint m;
  REQUIRE(decode(rec.frame, m) == DecodeResult::Ok);
  CHECK(m.speed == Approx(3.25));
  try {
    reader.next(rec);
    FAIL("no error");
  } catch (const stickslip::InputError& e) {
    CHECK(e.where() == path + ":3");
  }
  std::remove(path.c_str());
  CHECK_THROWS_AS(CandumpLogReader("/nonexistent/x.log"), stickslip::InputError);
}
