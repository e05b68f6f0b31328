#include "stickslip/proto/bus_log_check.hpp"

#include <linux/can.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <vector>

#include "stickslip/proto/candump_log.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::proto {

namespace {

struct Rec {
  uint64_t t_ns;
  uint64_t payload;  // 8 data bytes
  uint8_t len;
};
using ById = std::map<uint32_t, std::vector<Rec>>;

ById read_by_id(const std::filesystem::path& p, BusLogCheck* stats) {
  CandumpLogReader in(p.string());
  LogRecord r;
  ById out;
  while (in.next(r)) {
    // Error frames are the controller's own reports (candump -L shows them only with -e): not
    // bus traffic to compare.
    if (r.frame.can_id & CAN_ERR_FLAG) continue;
    Rec x{r.timestamp_ns, 0, r.frame.len};
    std::memcpy(&x.payload, r.frame.data, sizeof x.payload);
    out[r.frame.can_id].push_back(x);
    if (stats) {
      ++stats->frames;
      if (decode_any(r.frame, [](const auto&) {}) != DecodeResult::Ok)
        ++stats->decode_failures;
    }
  }
  return out;
}

std::string hex_id(uint32_t id) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", id);
  return b;
}

}  // namespace

BusLogCheck check_bus_log(const std::filesystem::path& process_log,
                          const std::filesystem::path& candump_log) {
  BusLogCheck c;
  const ById mine = read_by_id(process_log, &c);
  const ById bus = read_by_id(candump_log, nullptr);
  c.ids = mine.size();
  // Frames a process wrote before candump's socket was bound cannot be on candump's log.
  uint64_t bus_start = std::numeric_limits<uint64_t>::max();
  for (const auto& [id, b] : bus)
    if (!b.empty()) bus_start = std::min(bus_start, b.front().t_ns);
  for (const auto& [id, all] : mine) {
    std::vector<Rec> seq;
    for (const Rec& r : all)
      if (r.t_ns + 1'000'000u >= bus_start) seq.push_back(r);
    const auto it = bus.find(id);
    if (it == bus.end() || seq.empty()) {
      c.error = "id " + hex_id(id) + " is in " + process_log.filename().string() +
                " but never on the bus";
      return c;
    }
    const std::vector<Rec>& b = it->second;
    std::size_t start = b.size();
    uint64_t best = std::numeric_limits<uint64_t>::max();
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (b[j].payload != seq[0].payload || b[j].len != seq[0].len) continue;
      const uint64_t d = b[j].t_ns > seq[0].t_ns ? b[j].t_ns - seq[0].t_ns : seq[0].t_ns - b[j].t_ns;
      if (d < best) best = d, start = j;
    }
    if (start == b.size() || best > 50'000'000u) {
      c.error = "the first " + hex_id(id) + " frame of " + process_log.filename().string() +
                " is not on the bus within 50 ms";
      return c;
    }
    for (std::size_t i = 0; i < seq.size(); ++i) {
      if (start + i >= b.size() || b[start + i].payload != seq[i].payload ||
          b[start + i].len != seq[i].len) {
        c.error = hex_id(id) + " frame " + std::to_string(i + 1) + " of " +
                  process_log.filename().string() + " differs from the bus (candump)";
        return c;
      }
    }
  }
  return c;
}

}  // namespace stickslip::proto
