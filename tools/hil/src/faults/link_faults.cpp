// Real time: vcan0 taken down and up with `ip link`, then the floods of flood_faults.cpp, in one
// run (stickslipd ends normally: its counters count).
#include <cstdio>
#include <cstdlib>

#include "faults/checks.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::hil::faults {
namespace {

// Seconds after stickslipd went ACTIVE (wait_until_active; ~0.6 s after plant_sim started on an
// idle machine, up to 5 s on a loaded one: the run is long enough for that).
constexpr double kLinkDownAt = 2.4, kLinkDownFor = 0.5;
constexpr double kFloodForeignAt = 5.4, kFloodOwnAt = 8.4;
constexpr double kRtBusDuration = 15.0;

struct LinkDown {
  double down_at = 0, up_at = 0;  // unix time
};

LinkDown take_link_down(Suite& s, RigProcesses& rig, double t0) {
  LinkDown l;
  sleep_until_unix(t0 + kLinkDownAt);
  l.down_at = unix_now();
  if (std::system("ip link set vcan0 down") != 0) s.run_errors += "ip link set vcan0 down failed; ";
  sleep_until_unix(l.down_at + kLinkDownFor);
  l.up_at = unix_now();
  if (std::system("ip link set vcan0 up") != 0) s.run_errors += "ip link set vcan0 up failed; ";
  rig.restart_candump();
  return l;
}

Verdict judge_link_down(const LinkDown& l, const RigProcesses& rig, const Csv& tele,
                        const std::map<std::string, uint64_t>& counters) {
  const auto& ut = tele.col("unix_time");
  const auto& mode = tele.txt("mode");
  Verdict r;
  r.fault = "link down 0.5 s (ip link)";
  r.expect = "sends fail (counted), FAULT; ACTIVE again after up";
  // Onset: the last TopDriveStatus stickslipd received before the link went down, from its own
  // bus log (SO_TIMESTAMP). candump is no witness here: on ENETDOWN the kernel reports the
  // error before the frames still queued, and `ip` itself takes a while under UML.
  const double last = last_before(read_bus(rig.daemon_bus_logs().at(0)), proto::TopDriveStatus::kId, l.up_at);
  const double trip = first_row(ut, mode, last, l.up_at + 0.5, is_fault);
  const double back = first_row(ut, mode, l.up_at, l.up_at + 2.0, is_active);
  precondition_if(r, mode_before(ut, mode, last) != "ACTIVE", "not ACTIVE when the link went down");
  guarantee_if(r, sent_in_fault(tele, ut, last, l.up_at + 2.0) > 0, "setpoints sent in FAULT");
  r.bound_ms = 60;
  r.detect_ms = 1e3 * (trip - last);
  r.recover_ms = 1e3 * (back - l.up_at);
  const uint64_t ioe = count_of(counters, "socket.io_errors");
  r.reaction = (std::isfinite(trip) ? "FAULT" : std::string("no trip")) + ", socket io_errors " + std::to_string(ioe);
  fail_if(r, !std::isfinite(last) || last < l.down_at - 0.1, "no status frame received before the link went down");
  fail_if(r, !std::isfinite(trip), "never left ACTIVE");
  // +1 ms: the telemetry's CLOCK_REALTIME offset is sampled once, the bus time is the kernel's.
  fail_if(r, std::isfinite(trip) && r.detect_ms > r.bound_ms + 1.0, "detected too late");
  fail_if(r, !std::isfinite(back), "not ACTIVE again within 2 s");
  fail_if(r, ioe == 0, "no failed send counted");
  return r;
}

}  // namespace

std::vector<Verdict> link_and_flood_faults(Suite& s, const fs::path& dir) {
  RigProcesses rig(fault_rig(s.opts, dir, false));
  const double start = start_steady_run(rig, s.opts.controller, kRtBusDuration, "link down/up, floods").t0;
  const double t0 = wait_until_active(rig, start, 6.0, start + 0.6);
  const LinkDown link = take_link_down(s, rig, t0);
  Flood floods[] = {{"cangen flood 1.5 s, foreign id 0x5A5", 0x5A5u}, {"cangen flood 1.5 s, own id 0x200", 0x200u}};
  sleep_until_unix(t0 + kFloodForeignAt);
  flood(dir, floods[0], "cangen-foreign.log");
  sleep_until_unix(t0 + kFloodOwnAt);
  flood(dir, floods[1], "cangen-own.log");
  s.run_errors += finish(rig, kRtBusDuration + 30);
  s.add_logs(rig);

  const Bus b = read_bus(rig.bus_log());
  const Csv tele = read_csv(rig.telemetries().at(0));
  const auto counters = daemon_counters(rig.daemon_logs());
  std::vector<Verdict> results{judge_link_down(link, rig, tele, counters)};
  for (const Flood& f : floods) results.push_back(judge_flood(f, b, tele.col("unix_time"), tele.txt("mode"), counters));
  results.push_back(judge_run_guarantees(rig.telemetries(), "link-down and flood"));
  return results;
}

}  // namespace stickslip::hil::faults
