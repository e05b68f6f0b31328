// check_bus_log: a process's own log against candump's, on synthetic logs (the real pair is
// checked by `stickslip hil` in daemon_hil_lockstep).
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "stickslip/proto/bus_log_check.hpp"
#include "stickslip/proto/candump_log.hpp"
#include "stickslip/proto/rig_messages.hpp"

using namespace stickslip::proto;

namespace {
std::string line(const can_frame& f, uint64_t ns) {
  char b[128];
  const std::size_t n = format_candump_line(f, ns, "vcan0", b, sizeof b);
  return std::string(b, n);
}
can_frame sp(double v, uint8_t c) {
  can_frame f;
  REQUIRE(encode(SpeedSetpoint{v}, c, f) == EncodeResult::Ok);
  return f;
}
can_frame td(double v, uint8_t c) {
  TopDriveStatus s;
  s.speed = v;
  can_frame f;
  REQUIRE(encode(s, c, f) == EncodeResult::Ok);
  return f;
}
void write(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream o(path);
  for (const auto& l : lines) o << l;
}
constexpr uint64_t kT0 = 1700000000000000000ull, kMs = 1000000ull;

struct Logs {
  std::vector<std::string> bus, mine;
  Logs() {
    // The bus: setpoints and statuses interleaved; the process saw a contiguous part of it.
    for (uint8_t i = 0; i < 40; ++i) {
      bus.push_back(line(sp(1.0 + 0.1 * i, i & 15), kT0 + i * 20 * kMs));
      bus.push_back(line(td(1.0 + 0.1 * i, i & 15), kT0 + i * 20 * kMs + 2 * kMs));
      if (i >= 5 && i < 35) {
        mine.push_back(line(sp(1.0 + 0.1 * i, i & 15), kT0 + i * 20 * kMs - 30'000));
        mine.push_back(line(td(1.0 + 0.1 * i, i & 15), kT0 + i * 20 * kMs + 2 * kMs + 40'000));
      }
    }
  }
  BusLogCheck check() {
    write("blc_bus.log", bus);
    write("blc_mine.log", mine);
    BusLogCheck c = check_bus_log("blc_mine.log", "blc_bus.log");
    std::remove("blc_bus.log");
    std::remove("blc_mine.log");
    return c;
  }
};
}  // namespace

TEST_CASE("bus log check: a contiguous part of the bus passes", "[proto][log]") {
  Logs l;
  const BusLogCheck c = l.check();
  INFO(c.error);
  CHECK(c.error.empty());
  CHECK(c.frames == 60);
  CHECK(c.ids == 2);
  CHECK(c.decode_failures == 0);
}

TEST_CASE("bus log check: a frame missing, altered or foreign is found", "[proto][log]") {
  SECTION("missing in the process log") {
    Logs l;
    l.mine.erase(l.mine.begin() + 10);
    CHECK_THAT(l.check().error, Catch::Contains("differs from the bus"));
  }
  SECTION("altered payload") {
    Logs l;
    l.mine[7] = line(td(9.9, 8), kT0 + 8 * 20 * kMs + 2 * kMs);
    CHECK_THAT(l.check().error, Catch::Contains("frame 4 of blc_mine.log differs from the bus"));
  }
  SECTION("an id never on the bus") {
    Logs l;
    ControllerHeartbeat hb{};
    can_frame f;
    REQUIRE(encode(hb, 0, f) == EncodeResult::Ok);
    l.mine.push_back(line(f, kT0 + 500 * kMs));
    CHECK_THAT(l.check().error, Catch::Contains("never on the bus"));
  }
  SECTION("first frame too far in time from its twin on the bus") {
    Logs shifted;  // the same setpoints, logged 2 s later than the bus had them
    shifted.mine.clear();
    for (uint8_t i = 5; i < 35; ++i)
      shifted.mine.push_back(line(sp(1.0 + 0.1 * i, i & 15), kT0 + i * 20 * kMs + 2000 * kMs));
    CHECK_THAT(shifted.check().error, Catch::Contains("within 50 ms"));
  }
  SECTION("a frame the codec refuses is counted") {
    Logs l;
    can_frame bad = sp(2.0, 3);
    bad.data[1] ^= 0x40;  // CRC no longer matches
    l.mine.push_back(line(bad, kT0 + 900 * kMs));
    l.bus.push_back(line(bad, kT0 + 900 * kMs));
    const BusLogCheck c = l.check();
    CHECK(c.decode_failures == 1);
  }
}

TEST_CASE("bus log check: an unreadable or malformed log is refused naming the file", "[proto][log]") {
  CHECK_THROWS_WITH(check_bus_log("/nonexistent/a.log", "/nonexistent/b.log"),
                    Catch::Contains("/nonexistent/a.log"));
  write("blc_bad.log", {"(1.000000) vcan0 1G0#00\n"});
  CHECK_THROWS_WITH(check_bus_log("blc_bad.log", "blc_bad.log"), Catch::Contains("blc_bad.log:1"));
  std::remove("blc_bad.log");
}
