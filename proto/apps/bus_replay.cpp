// stickslip-bus-replay LOG: replays a candump log through the codec and the E2E checks, printing
// each frame decoded (or why it was rejected) and the bus counters. Exit 1 if any frame was
// rejected, 2 on a malformed log.
#include <cstdio>
#include <exception>
#include <type_traits>

#include "stickslip/proto/candump_log.hpp"
#include "stickslip/proto/receiver.hpp"

using namespace stickslip::proto;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: stickslip-bus-replay LOG\n");
    return 2;
  }
  try {
    BusStats stats;
    RxSet<SpeedSetpoint, ControllerStatus, ControllerHeartbeat, TopDriveStatus, SimTruth,
          PlantHeartbeat, DrillerCommand>
        rx(stats);
    CandumpLogReader reader(argv[1]);
    LogRecord rec;
    while (reader.next(rec)) {
      const RxResult r = rx.on_frame(rec.frame, rec.timestamp_ns);
      std::printf("(%llu.%06llu) %s ", static_cast<unsigned long long>(rec.timestamp_ns / 1000000000u),
                  static_cast<unsigned long long>(rec.timestamp_ns / 1000u % 1000000u), rec.ifname);
      if (r == RxResult::Ok) {
        decode_any(rec.frame, [](const auto& m) { std::printf("%s\n", describe(m).c_str()); });
      } else {
        std::printf("%03X rejected: %s\n", rec.frame.can_id & CAN_EFF_MASK, to_string(r));
      }
    }
    std::printf("stats: %s\n", describe(stats).c_str());
    return stats.rx_rejected() ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stickslip-bus-replay: %s\n", e.what());
    return 2;
  }
}
