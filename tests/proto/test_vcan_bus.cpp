// Bus tests on a real vcan0: our sockets against each other and against can-utils.
#include <catch2/catch.hpp>

#include <linux/can/error.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>

#include "stickslip/proto/bus_log.hpp"
#include "stickslip/proto/receiver.hpp"
#include "stickslip/runtime/clock.hpp"
#include "vcan_helpers.hpp"

using namespace stickslip::proto;
using namespace vcan_test;

namespace {
CanSocket open_or_fail(std::span<const uint32_t> ids, OpenOptions opt = {}) {
  CanSocket s;
  const std::string err = s.open(kIf, ids, opt);
  INFO(err);
  REQUIRE(err.empty());
  return s;
}
can_frame setpoint(double v, uint8_t counter) {
  can_frame f;
  REQUIRE(encode(SpeedSetpoint{v}, counter, f) == EncodeResult::Ok);
  return f;
}
bool recv_one(CanSocket& s, RxFrame& rx, int timeout_ms = 1000) {
  const uint64_t end = mono_ns() + static_cast<uint64_t>(timeout_ms) * 1000000u;
  while (mono_ns() < end) {
    const IoResult r = s.recv(rx);
    if (r == IoResult::Ok || r == IoResult::ErrorFrame) return true;
    s.wait(10);
  }
  return false;
}
}  // namespace

TEST_CASE("controller and rig exchange frames through kernel id filters; round-trip time") {
  CanSocket ctrl = open_or_fail(rx::kStickslipd);
  CanSocket rig = open_or_fail(rx::kPlantSim);
  BusStats& cs = ctrl.stats();
  RxSet<TopDriveStatus, PlantHeartbeat, DrillerCommand> ctrl_rx(cs);
  RxSet<SpeedSetpoint, ControllerHeartbeat> rig_rx(rig.stats());

  std::vector<double> rtt_us;
  RxFrame rx;
  for (unsigned i = 0; i < 300; ++i) {
    const uint64_t t0 = mono_ns();
    REQUIRE(ctrl.send(setpoint(0.01 * i, static_cast<uint8_t>(i & 15))) == IoResult::Ok);
    REQUIRE(recv_one(rig, rx));
    REQUIRE(rig_rx.on_frame(rx.frame, mono_ns()) == RxResult::Ok);
    TopDriveStatus td;
    td.speed = rig_rx.get<SpeedSetpoint>().latest().speed;
    can_frame out;
    REQUIRE(encode(td, static_cast<uint8_t>(i & 15), out) == EncodeResult::Ok);
    REQUIRE(rig.send(out) == IoResult::Ok);
    SimTruth truth{1.0, 5.0};  // the controller's filter must keep this out
    REQUIRE(encode(truth, static_cast<uint8_t>(i & 15), out) == EncodeResult::Ok);
    REQUIRE(rig.send(out) == IoResult::Ok);
    REQUIRE(recv_one(ctrl, rx));
    rtt_us.push_back(static_cast<double>(mono_ns() - t0) / 1000.0);
    REQUIRE(ctrl_rx.on_frame(rx.frame, mono_ns()) == RxResult::Ok);
    CHECK(ctrl_rx.get<TopDriveStatus>().latest().speed == Approx(0.01 * i).margin(0.0011));
  }
  CHECK(ctrl.recv(rx) == IoResult::WouldBlock);  // no SimTruth got through
  CHECK(cs.unknown_ids == 0);
  CHECK(cs.rx_ok == 300);
  // Kernel receive timestamps are wall-clock and recent.
  const int64_t now = stickslip::runtime::realtime_ns();
  CHECK(static_cast<int64_t>(rx.timestamp_ns) > now - 10 * stickslip::runtime::kNsPerSec);
  std::sort(rtt_us.begin(), rtt_us.end());
  std::printf("vcan round trip (send, receive, decode, reply, receive) over %zu: median %.1f us, "
              "p99 %.1f us, max %.1f us\n",
              rtt_us.size(), rtt_us[rtt_us.size() / 2], rtt_us[rtt_us.size() * 99 / 100],
              rtt_us.back());
  CHECK(rtt_us[rtt_us.size() / 2] < 20000.0);  // sanity only: CI hosts are shared
}

TEST_CASE("frames sent with cansend reach the codec; every bad one is rejected and counted") {
  CanSocket s = open_or_fail({}, OpenOptions{.all_ids = true});
  BusStats& st = s.stats();
  RxSet<SpeedSetpoint> rx(st);
  auto send_and_feed = [&](const std::string& arg) {
    REQUIRE(run({"cansend", kIf, arg}) == 0);
    RxFrame f;
    REQUIRE(recv_one(s, f));
    return rx.on_frame(f.frame, mono_ns());
  };
  CHECK(send_and_feed(cansend_arg(setpoint(4.5, 1))) == RxResult::Ok);
  CHECK(rx.get<SpeedSetpoint>().latest().speed == Approx(4.5));
  can_frame bad = setpoint(9.0, 2);
  bad.data[0] ^= 0x5A;
  CHECK(send_and_feed(cansend_arg(bad)) == RxResult::BadCrc);
  bad = setpoint(9.0, 2);
  bad.len = 7;
  CHECK(send_and_feed(cansend_arg(bad)) == RxResult::WrongDlc);
  CHECK(send_and_feed(cansend_arg(setpoint(9.0, 1))) == RxResult::Repeated);
  CHECK(send_and_feed(cansend_arg(setpoint(9.0, 8))) == RxResult::CounterJump);
  bad = setpoint(9.0, 9);
  bad.data[2] = 0xFF;
  bad.data[3] = 0xFF;
  bad.data[0] = frame_crc(0x100, bad.data, 8);
  CHECK(send_and_feed(cansend_arg(bad)) == RxResult::OutOfRange);
  CHECK(send_and_feed("100#R") == RxResult::RemoteFrame);
  CHECK(send_and_feed("7AB#0011") == RxResult::UnknownId);
  CHECK(send_and_feed("12345678#00") == RxResult::UnknownId);  // extended id
  CHECK(rx.get<SpeedSetpoint>().latest().speed == Approx(4.5));  // none of them was used
  CHECK(send_and_feed(cansend_arg(setpoint(6.0, 10))) == RxResult::Ok);
  CHECK(st.rx_frames == 10);
  CHECK(st.rx_ok == 2);
  CHECK(st.crc_errors == 1);
  CHECK(st.dlc_errors == 1);
  CHECK(st.repeats == 1);
  CHECK(st.counter_jumps == 1);
  CHECK(st.out_of_range == 1);
  CHECK(st.remote_frames == 1);
  CHECK(st.unknown_ids == 2);
  std::printf("bus stats after cansend checks: %s\n", describe(st).c_str());
}

TEST_CASE("candump logs the project's frames and the log decodes back") {
  const std::string path = "proto_vcan_candump.log";
  Child dump({"candump", "-L", "-n", "5", kIf}, path);
  sleep_ms(1000);  // let candump bind before we send (slow under a loaded UML)
  CanSocket s = open_or_fail({});
  for (uint8_t i = 0; i < 5; ++i) REQUIRE(s.send(setpoint(1.0 + i, i)) == IoResult::Ok);
  REQUIRE(dump.wait(3000) == 0);
  BusStats st;
  RxSet<SpeedSetpoint> rx(st);
  CandumpLogReader reader(path);
  LogRecord rec;
  int n = 0;
  while (reader.next(rec)) {
    CHECK(std::string(rec.ifname) == kIf);
    REQUIRE(rx.on_frame(rec.frame, rec.timestamp_ns) == RxResult::Ok);
    CHECK(rx.get<SpeedSetpoint>().latest().speed == Approx(1.0 + n));
    ++n;
  }
  CHECK(n == 5);
  std::remove(path.c_str());
}

TEST_CASE("canplayer replays a log we recorded, with its timing") {
  const std::string path = "proto_vcan_replay.log";
  {
    CandumpLogWriter w(kIf);
    LogFlusher flush(w, path);
    for (uint8_t i = 0; i < 10; ++i)
      REQUIRE(w.log(setpoint(0.5 * i, i), 1700000000000000000ull + i * 10000000ull));
  }
  CanSocket s = open_or_fail(rx::kPlantSim);
  RxSet<SpeedSetpoint, ControllerHeartbeat> rx(s.stats());
  REQUIRE(run({"canplayer", "-I", path}) == 0);
  std::vector<uint64_t> ts;
  drain(s, 300, [&](const RxFrame& f) {
    CHECK(rx.on_frame(f.frame, mono_ns()) == RxResult::Ok);
    ts.push_back(f.timestamp_ns);
  });
  REQUIRE(ts.size() == 10);
  CHECK(rx.get<SpeedSetpoint>().latest().speed == Approx(4.5));
  const double span_ms = static_cast<double>(ts.back() - ts.front()) / 1e6;
  std::printf("canplayer replayed 10 frames logged 10 ms apart over %.1f ms\n", span_ms);
  CHECK(span_ms > 60.0);
  std::remove(path.c_str());
}

TEST_CASE("cangen floods do not break the receiver; every frame is accounted for") {
  // Kernel drops beyond the receive buffer are expected and counted (rx_overflows).
  CanSocket s = open_or_fail({}, OpenOptions{.all_ids = true, .rcvbuf_bytes = 1 << 20});
  BusStats& st = s.stats();
  RxSet<SpeedSetpoint, ControllerHeartbeat> rx(st);
  // Random ids and lengths, then random payloads on our own id, as fast as possible.
  Child any({"cangen", kIf, "-g", "0", "-n", "3000"});
  Child ours({"cangen", kIf, "-g", "0", "-n", "3000", "-I", "100", "-L", "8", "-D", "r"});
  drain(s, 1500, [&](const RxFrame& f) { rx.on_frame(f.frame, mono_ns()); });
  CHECK(any.wait(5000) == 0);
  CHECK(ours.wait(5000) == 0);
  drain(s, 200, [&](const RxFrame& f) { rx.on_frame(f.frame, mono_ns()); });
  std::printf("after cangen flood: %s\n", describe(st).c_str());
  CHECK(st.rx_frames + st.rx_overflows >= 5000);
  CHECK(st.rx_frames == st.rx_ok + st.rx_rejected());
  CHECK(st.crc_errors > 100);
  CHECK(st.unknown_ids > 100);
  // Still working: two in-sequence frames, the second is accepted whatever came before.
  REQUIRE(s.send(setpoint(2.0, 0)) == IoResult::Ok);  // not received: no own messages
  CanSocket tx = open_or_fail({});
  REQUIRE(tx.send(setpoint(2.0, 0)) == IoResult::Ok);
  REQUIRE(tx.send(setpoint(3.0, 1)) == IoResult::Ok);
  RxResult last = RxResult::UnknownId;
  drain(s, 200, [&](const RxFrame& f) { last = rx.on_frame(f.frame, mono_ns()); });
  CHECK(last == RxResult::Ok);
  CHECK(rx.get<SpeedSetpoint>().latest().speed == Approx(3.0));
}

TEST_CASE("error frames on the bus are received and counted (bus-off)") {
  CanSocket s = open_or_fail(rx::kStickslipd);
  CanSocket tx = open_or_fail({});
  can_frame e{};
  e.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  e.len = CAN_ERR_DLC;
  if (tx.send(e) != IoResult::Ok) {
    WARN("this kernel refuses to send error frames on vcan; classification is unit-tested");
    return;
  }
  RxFrame f;
  REQUIRE(recv_one(s, f));
  CHECK(s.stats().error_frames == 1);
  CHECK(s.stats().bus_off == 1);
  CHECK(s.bus_off());
}

TEST_CASE("a socket's bus log (--bus-log) holds what it sent and received, and canplayer replays it") {
  const std::string path = "proto_vcan_socket.log";
  CanSocket ctrl = open_or_fail(rx::kStickslipd);
  CanSocket rig = open_or_fail(rx::kPlantSim);
  {
    BusLog log(ctrl, path);
    RxFrame rx;
    for (uint8_t i = 0; i < 8; ++i) {
      REQUIRE(ctrl.send(setpoint(2.0 + i, i)) == IoResult::Ok);  // logged as sent
      REQUIRE(recv_one(rig, rx));
      TopDriveStatus td;
      td.speed = 3.0 + i;
      can_frame out;
      REQUIRE(encode(td, i, out) == EncodeResult::Ok);
      REQUIRE(rig.send(out) == IoResult::Ok);
      REQUIRE(recv_one(ctrl, rx));  // logged as received, with its SO_TIMESTAMP
    }
    CHECK(log.logged() == 16);
    CHECK(log.dropped() == 0);
  }  // detached and flushed
  REQUIRE(ctrl.send(setpoint(9.0, 8)) == IoResult::Ok);  // after detach: not in the log
  {
    // vcan delivers from the softirq backlog, later than send() returns: wait until the rig
    // has it, or the listener opened below may still receive it (a fresh-clone CI saw 17).
    RxFrame late;
    REQUIRE(recv_one(rig, late));
  }

  CandumpLogReader reader(path);
  LogRecord rec;
  BusStats st;
  RxSet<SpeedSetpoint, TopDriveStatus> dec(st);
  int n = 0, sp = 0, td = 0;
  uint64_t prev_t = 0;
  while (reader.next(rec)) {
    CHECK(std::string(rec.ifname) == kIf);
    CHECK(rec.timestamp_ns >= prev_t);  // in order: each status after the setpoint it answers
    prev_t = rec.timestamp_ns;
    REQUIRE(dec.on_frame(rec.frame, rec.timestamp_ns) == RxResult::Ok);
    const uint32_t id = rec.frame.can_id & CAN_SFF_MASK;
    if (id == SpeedSetpoint::kId) CHECK(dec.get<SpeedSetpoint>().latest().speed == Approx(2.0 + sp++));
    if (id == TopDriveStatus::kId) CHECK(dec.get<TopDriveStatus>().latest().speed == Approx(3.0 + td++));
    CHECK((n % 2 == 0 ? id == SpeedSetpoint::kId : id == TopDriveStatus::kId));
    ++n;
  }
  CHECK(n == 16);
  CHECK(sp == 8);
  CHECK(td == 8);

  // canplayer puts the logged frames back on the bus.
  CanSocket listen = open_or_fail({}, OpenOptions{.all_ids = true});
  REQUIRE(run({"canplayer", "-I", path}) == 0);
  // Count the logged ids only: a frame from an earlier test's cangen can still be in flight.
  int replayed = 0;
  drain(listen, 300, [&](const RxFrame& f) {
    const uint32_t id = f.frame.can_id & CAN_SFF_MASK;
    if (id == SpeedSetpoint::kId || id == TopDriveStatus::kId) ++replayed;
  });
  CHECK(replayed == 16);
  std::remove(path.c_str());
}

TEST_CASE("a bus log that cannot be created is refused naming the file") {
  CanSocket s = open_or_fail({});
  CHECK_THROWS_WITH(BusLog(s, "/nonexistent-dir/bus.log"),
                    Catch::Contains("/nonexistent-dir/bus.log") && Catch::Contains("bus log"));
}
