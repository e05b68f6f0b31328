// Transport pieces that need no bus: pending-send queue and error-frame classification.
#include <catch2/catch.hpp>

#include <linux/can/error.h>

#include "stickslip/proto/can_socket.hpp"

using namespace stickslip::proto;

TEST_CASE("TxQueue keeps order and drops the oldest when full") {
  TxQueue q;
  can_frame f{};
  for (uint32_t i = 0; i < TxQueue::kCapacity; ++i) {
    f.can_id = i;
    REQUIRE(q.push(f));
  }
  f.can_id = 1000;
  CHECK_FALSE(q.push(f));
  CHECK(q.size() == TxQueue::kCapacity);
  CHECK(q.front().can_id == 1);
  for (uint32_t i = 1; i < TxQueue::kCapacity; ++i) q.pop();
  CHECK(q.front().can_id == 1000);
  q.pop();
  CHECK(q.empty());
}

TEST_CASE("error frames: bus-off counted once until restart, controller/protocol errors counted") {
  BusStats s;
  bool off = false;
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  classify_error_frame(f, s, off);
  classify_error_frame(f, s, off);
  CHECK(off);
  CHECK(s.bus_off == 1);
  f.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  classify_error_frame(f, s, off);
  CHECK_FALSE(off);
  f.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_PROT;
  classify_error_frame(f, s, off);
  CHECK(s.controller_errors == 1);
  CHECK(s.protocol_errors == 1);
  CHECK(s.restarts == 1);
  CHECK(s.error_frames == 4);
}

TEST_CASE("open names the interface when it fails") {
  CanSocket s;
  const std::string err = s.open("nosuchcan0", std::span<const uint32_t>{});
  CHECK(err.find("nosuchcan0") != std::string::npos);
  CHECK_FALSE(s.is_open());
  CHECK(s.open("waytoolonginterfacename0", std::span<const uint32_t>{}).find("bad interface name") !=
        std::string::npos);
}
