// Bus faults, lockstep (deterministic): plant_sim injects them on its TopDriveStatus, setpoint
// and panel frames at scheduled simulated times (scenario written to OUT/bus/scenario.toml);
// detection and recovery are read from stickslipd's telemetry and plant_sim's truth, both in
// simulated time, so they are exact multiples of the control period whatever the load.
#include <cstdio>
#include <sstream>

#include "faults/checks.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::hil::faults {
namespace {

enum class Expect { Trip, RideThrough, Degraded, DriveHolds, Standby };
struct FaultSpec {
  const char* name;        // plant_sim fault
  double t, duration;      // plant time [s]
  Expect expect;
  double max_detect_ms;    // detection bound (trip / drive hold / standby)
  const char* counter;     // stickslipd bus counter that must grow, or ""
  const char* extra;       // extra scenario keys
};
// One fault at a time with 2 s or more between them (the string settles again).
const std::vector<FaultSpec> kBusFaults = {
    {"mute_status", 3.0, 0.5, Expect::Trip, 60, "timeouts", ""},
    {"bad_crc", 6.0, 0.5, Expect::Trip, 60, "crc_errors", ""},
    {"stale_counter", 9.0, 0.5, Expect::Trip, 60, "repeats", ""},
    {"wrong_dlc", 12.0, 0.5, Expect::Trip, 60, "dlc_errors", ""},
    {"out_of_range", 15.0, 0.5, Expect::Trip, 60, "out_of_range", ""},
    {"reserved_bits", 18.0, 0.5, Expect::Trip, 60, "out_of_range", ""},  // counted with the ranges
    {"loss", 21.0, 2.0, Expect::Degraded, 0, "lost_frames", "fault_rate = 0.1"},
    {"burst_loss", 25.0, 2.0, Expect::Trip, 60, "timeouts", "fault_burst = 5"},  // a timeout, then a resync: no jump
    {"delay", 29.0, 1.0, Expect::Trip, 60, "", "fault_delay = 0.05"},
    {"duplicate", 32.0, 1.0, Expect::RideThrough, 0, "repeats", ""},
    {"reorder", 35.0, 1.0, Expect::RideThrough, 0, "counter_jumps", ""},  // one frame in ten
    {"ignore_setpoints", 38.0, 2.0, Expect::DriveHolds, 60 + 20, "", ""},
    {"mute_driller", 42.0, 1.0, Expect::Standby, 300 + 20 + 20, "", ""},
};
constexpr double kBusRunDuration = 45.0;

std::string scenario_text(const std::string& controller) {
  std::ostringstream o;
  o << "# Written by `stickslip faults`: plant-side faults at steady 10 rad/s (docs/reliability.md).\n"
       "name = \"bus-faults\"\nduration = "
    << kBusRunDuration << "\nstart = \"steady\"\nstart_speed = 10.0\n\n[[event]]\nt = 0.0\n"
    << "enable = true\ncontroller = \"" << controller << "\"\ntarget = 10.0\ntop_drive = 10.0\n";
  for (const auto& f : kBusFaults) {
    o << "\n[[event]]\nt = " << f.t << "\nfault = \"" << f.name << "\"\nfault_duration = " << f.duration << "\n";
    if (*f.extra) o << f.extra << "\n";
  }
  return o.str();
}

// The run's CSVs as the judges read them.
struct BusRun {
  Csv tele, truth;
  const std::vector<double>& tt;
  const std::vector<std::string>& mode;
  BusRun(Csv te, Csv tr) : tele(std::move(te)), truth(std::move(tr)), tt(tele.col("t")), mode(tele.txt("mode")) {}
};

void judge_trip(const FaultSpec& f, const BusRun& run, Verdict& r) {
  const double end = f.t + f.duration, next = end + 1.9;
  r.expect = "ACTIVE -> FAULT, setpoints stop; ACTIVE again after";
  const double trip = first_row(run.tt, run.mode, f.t, next, is_fault);
  const std::size_t leaked = sent_in_fault(run.tele, run.tt, f.t, next);
  fail_if(r, leaked > 0, std::to_string(leaked) + " setpoints sent in FAULT");
  const double back = first_row(run.tt, run.mode, end, next, is_active);
  r.bound_ms = f.max_detect_ms;
  r.detect_ms = 1e3 * (trip - f.t);
  r.recover_ms = 1e3 * (back - end);
  r.reaction = std::isfinite(trip) ? "FAULT, no setpoint in it" : "no FAULT";
  fail_if(r, !std::isfinite(trip), "never went to FAULT");
  fail_if(r, std::isfinite(trip) && r.detect_ms > r.bound_ms + 1e-6, "detected too late");
  fail_if(r, !std::isfinite(back), "not ACTIVE again within 1.9 s of the fault's end");
}

void judge_ride_through(const FaultSpec& f, const BusRun& run, Verdict& r) {
  r.expect = "rejected and counted, stays ACTIVE";
  const double bad = first_row(run.tt, run.mode, f.t, f.t + f.duration + 0.1, not_active);
  r.reaction = std::isfinite(bad) ? "left ACTIVE" : "stayed ACTIVE";
  fail_if(r, std::isfinite(bad), "left ACTIVE " + std::to_string(static_cast<int>(1e3 * (bad - f.t))) + " ms after onset");
}

// A tick with no fresh status (2 frames in a row lost, or 1 lost and the next refused after a
// counter jump) trips FAULT for fault_recover_ticks: measured, not hidden.
void judge_degraded(const FaultSpec& f, const BusRun& run, Verdict& r) {
  const double end = f.t + f.duration;
  r.expect = "losses counted; a control period without status trips FAULT briefly; >= 70 % ACTIVE";
  std::size_t n = 0, act = 0, trips = 0;
  bool was = true;
  for (std::size_t i = 0; i < run.tt.size(); ++i) {
    if (run.tt[i] < f.t || run.tt[i] > end) continue;
    ++n;
    const bool is = run.mode[i] == "ACTIVE";
    act += is;
    trips += was && !is;
    was = is;
  }
  const double frac = n ? static_cast<double>(act) / static_cast<double>(n) : 0;
  const double back = first_row(run.tt, run.mode, end, end + 1.9, is_active);
  r.recover_ms = 1e3 * (back - end);
  r.reaction = std::to_string(trips) + " trips, ACTIVE " + std::to_string(static_cast<int>(std::lround(100 * frac))) + " % of the ticks";
  fail_if(r, frac < 0.7, "ACTIVE less than 70 % of the ticks");
  fail_if(r, !std::isfinite(back), "not ACTIVE after the fault");
}

void judge_drive_holds(const FaultSpec& f, const BusRun& run, Verdict& r) {
  const double end = f.t + f.duration;
  const auto& pt = run.truth.col("t");
  const auto& sw = run.truth.col("status_word");
  r.expect = "drive holds (SETPOINT_TIMEOUT), then ramps to safe speed";
  double hold = std::nan(""), ramp = std::nan(""), cleared = std::nan("");
  for (std::size_t i = 0; i < pt.size(); ++i) {
    const unsigned w = static_cast<unsigned>(sw[i]);
    if (pt[i] >= f.t && !std::isfinite(hold) && (w & proto::TopDriveStatus::kStatusWordSetpointTimeout)) hold = pt[i];
    if (pt[i] >= f.t && !std::isfinite(ramp) && (w & proto::TopDriveStatus::kStatusWordRampToSafe)) ramp = pt[i];
    if (pt[i] > end && !std::isfinite(cleared) && !(w & proto::TopDriveStatus::kStatusWordSetpointTimeout)) cleared = pt[i];
  }
  r.bound_ms = f.max_detect_ms;
  r.detect_ms = 1e3 * (hold - f.t);
  r.recover_ms = 1e3 * (cleared - end);
  r.reaction = "hold";
  if (std::isfinite(ramp)) r.reaction += ", ramp to safe speed after " + std::to_string(static_cast<int>(std::lround(1e3 * (ramp - hold)))) + " ms";
  fail_if(r, !std::isfinite(hold) || r.detect_ms > r.bound_ms + 1e-6, "drive did not hold in time");
  fail_if(r, !(ramp < end), "no ramp to the safe speed during the fault");
  fail_if(r, !std::isfinite(cleared), "drive never took setpoints again");
}

void judge_standby(const FaultSpec& f, const BusRun& run, Verdict& r) {
  const double end = f.t + f.duration, next = end + 1.9;
  r.expect = "ACTIVE -> STANDBY (panel timeout 0.3 s)";
  const double st = first_row(run.tt, run.mode, f.t, next, is_standby);
  r.bound_ms = f.max_detect_ms;
  r.detect_ms = 1e3 * (st - f.t);
  r.recover_ms = 1e3 * (first_row(run.tt, run.mode, end, next, is_active) - end);
  r.reaction = std::isfinite(st) ? "STANDBY" : "stayed ACTIVE";
  fail_if(r, !std::isfinite(st) || r.detect_ms > r.bound_ms + 1e-6, "no STANDBY in time");
}

Verdict judge(const FaultSpec& f, const BusRun& run) {
  Verdict r;
  r.fault = f.name;
  const std::string before = mode_before(run.tt, run.mode, f.t);
  fail_if(r, before != "ACTIVE", "not ACTIVE when the fault began (" + before + ")");
  long counted = -1;  // the fault's own rejections, counted in its window
  if (*f.counter) {
    counted = counter_delta(run.tele, run.tt, f.counter, f.t, f.t + f.duration + 0.2);
    fail_if(r, counted <= 0, std::string("no ") + f.counter + " counted during the fault");
  }
  switch (f.expect) {
    case Expect::Trip: judge_trip(f, run, r); break;
    case Expect::RideThrough: judge_ride_through(f, run, r); break;
    case Expect::Degraded: judge_degraded(f, run, r); break;
    case Expect::DriveHolds: judge_drive_holds(f, run, r); break;
    case Expect::Standby: judge_standby(f, run, r); break;
  }
  if (counted >= 0) r.reaction += "; " + std::string(f.counter) + " +" + std::to_string(counted);
  return r;
}

// The run's totals as stickslipd prints them at exit: every class counted, and the same numbers
// as the telemetry's last row.
Verdict judge_totals(const Csv& tele, const std::map<std::string, uint64_t>& counters) {
  Verdict c;
  c.fault = "bus run: rejections counted";
  c.expect = "every rejection class of the faults above counted by stickslipd";
  for (const char* k : {"timeouts", "crc_errors", "repeats", "dlc_errors", "out_of_range", "lost_frames",
                        "counter_jumps"}) {
    const uint64_t n = count_of(counters, k);
    c.reaction += (c.reaction.empty() ? "" : ", ") + std::string(k) + " " + std::to_string(n);
    fail_if(c, n == 0, std::string("no ") + k);
    const auto& col = tele.col(k);
    fail_if(c, col.empty() || static_cast<uint64_t>(col.back()) != n,
            std::string(k) + ": telemetry's last row differs from the exit total");
  }
  return c;
}

}  // namespace

std::vector<Verdict> bus_faults(Suite& s, const fs::path& dir) {
  RigProcesses rig(fault_rig(s.opts, dir, true));
  const fs::path sc = dir / "scenario.toml";
  write_file_atomic(sc, scenario_text(s.opts.controller));
  std::fprintf(stderr, "faults: bus faults, lockstep (%.0f s simulated) ...\n", kBusRunDuration);
  start_all(rig, sc, kBusRunDuration);
  s.run_errors += finish(rig, s.opts.timeout);
  s.add_logs(rig);

  const BusRun run(read_csv(rig.telemetries().front()), read_csv(dir / "truth.1.csv"));
  std::vector<Verdict> results;
  for (const auto& f : kBusFaults) results.push_back(judge(f, run));
  results.push_back(judge_totals(run.tele, daemon_counters(rig.daemon_logs())));
  return results;
}

}  // namespace stickslip::hil::faults
