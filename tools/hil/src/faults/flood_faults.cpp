// Real time: cangen floods vcan0 for 1.5 s on a foreign id and on an own id (TopDriveStatus),
// inside the link run of link_faults.cpp.
#include <cstdio>

#include "faults/checks.hpp"
#include "stickslip/hil/process.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::hil::faults {

void flood(const fs::path& dir, Flood& f, const char* log_name) {
  f.at = unix_now();
  char id[8];
  std::snprintf(id, sizeof id, "%X", static_cast<unsigned>(f.id));
  const pid_t fl = spawn({"cangen", "vcan0", "-g", "0", "-i", "-I", id, "-L", "8", "-D", "r"}, (dir / log_name).string());
  sleep_until_unix(f.at + kFloodFor);
  terminate(fl, 1.0);
}

Verdict judge_flood(const Flood& f, const Bus& b, const std::vector<double>& ut,
                    const std::vector<std::string>& mode, const std::map<std::string, uint64_t>& counters) {
  Verdict r;
  r.fault = f.label;
  r.expect = "rejected and counted (a burst on an own id may trip FAULT); ACTIVE within 1 s of its end";
  uint64_t n = 0;
  for (const auto& x : b.all)
    if (x.t >= f.at && x.t <= f.at + kFloodFor && x.id == f.id) ++n;
  const double left = first_row(ut, mode, f.at, f.at + kFloodFor, not_active);
  const double back = first_row(ut, mode, f.at + kFloodFor, f.at + kFloodFor + 1.0, is_active);
  r.reaction = std::to_string(n) + " frames on the bus; " + (std::isfinite(left) ? "FAULT during it" : "stayed ACTIVE");
  r.recover_ms = std::isfinite(left) ? 1e3 * (back - (f.at + kFloodFor)) : 0;
  fail_if(r, n < 100, "the flood did not reach the bus");
  if (f.id == proto::TopDriveStatus::kId) {  // random data on our id: refused by the CRC check
    const uint64_t crc = count_of(counters, "crc_errors");
    r.reaction += ", crc_errors " + std::to_string(crc);
    fail_if(r, crc == 0, "no CRC error counted");
  }
  fail_if(r, std::isfinite(left) && !std::isfinite(back), "not ACTIVE within 1 s of the flood's end");
  return r;
}

}  // namespace stickslip::hil::faults
