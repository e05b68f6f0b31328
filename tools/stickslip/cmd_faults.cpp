// `stickslip faults`: the fault tests of issue 7 on a real vcan. Two runs of plant_sim and
// stickslipd as separate processes, with candump recording the bus:
//   bus faults (lockstep, deterministic): plant_sim injects them on its TopDriveStatus,
//       setpoint and panel frames (scenario written to OUT/bus/scenario.toml); detection and
//       recovery are read from stickslipd's telemetry and plant_sim's truth, both in simulated
//       time, so they are exact multiples of the control period whatever the machine's load;
//   real-time faults: the harness takes vcan0 down and up, floods it with cangen on a foreign
//       and on an own id, kills plant_sim and then stickslipd with SIGKILL and restarts them.
//       Onsets come from the bus (candump's kernel timestamps) or the kill time, reactions from
//       stickslipd's telemetry at the due time of the tick that reacted (`unix_time`), so the
//       detection time excludes the scheduling delay of a loaded machine; the wall-clock time
//       on the bus is reported beside it;
//   solver faults (real time, NMPC): hang, slow, error, NaN, infeasible, roundoff-limited and
//       estimator divergence injected into stickslipd (`--inject-solver`), one run each.
// The expectation per fault is in the tables below. Every SpeedSetpoint on the bus is checked
// against the invariant (finite, inside [0, omega_max], within the slew limit of the one
// before, in unbroken runs). Exit status 1 if any expectation fails.
#include <signal.h>
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "command.hpp"
#include "harness.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/proto/candump_log.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace fs = std::filesystem;

namespace stickslip::cli {
namespace {

using namespace harness;

struct Args {
  std::string controller = "softspeed", out = "out/faults", json, bin_dir;
  std::string daemon_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/stickslipd.toml";
  std::string plant_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/plant_sim.toml";
  double timeout = 600;
};

double unix_now() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
void sleep_until_unix(double t) {
  const double d = t - unix_now();
  if (d > 0) std::this_thread::sleep_for(std::chrono::duration<double>(d));
}

// ---- what the bus shows ---------------------------------------------------------------
struct Frame {
  double t;
  uint32_t id;
  can_frame f;
};
struct Bus {
  std::vector<Frame> all;
  std::vector<const Frame*> of(uint32_t id) const {
    std::vector<const Frame*> v;
    for (const auto& x : all)
      if (x.id == id) v.push_back(&x);
    return v;
  }
};
Bus read_bus(const fs::path& p) {
  proto::CandumpLogReader in(p.string());
  proto::LogRecord r;
  Bus b;
  while (in.next(r))
    if (!(r.frame.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)))
      b.all.push_back({1e-9 * static_cast<double>(r.timestamp_ns), r.frame.can_id & CAN_SFF_MASK, r.frame});
  return b;
}
int mode_of(const Frame& x) {
  proto::ControllerStatus s;
  return proto::decode(x.f, s) == proto::DecodeResult::Ok ? static_cast<int>(s.mode) : -1;
}
// First ControllerStatus at or after t whose mode satisfies pred; NaN if none before `until`.
double first_status(const Bus& b, double t, double until, const std::function<bool(int)>& pred) {
  for (const auto& x : b.all)
    if (x.id == proto::ControllerStatus::kId && x.t >= t && x.t <= until && pred(mode_of(x))) return x.t;
  return std::nan("");
}
// Last frame of `id` strictly before t (its time), NaN if none.
double last_before(const Bus& b, uint32_t id, double t) {
  double last = std::nan("");
  for (const auto& x : b.all)
    if (x.id == id && x.t < t) last = x.t;
  return last;
}

// Drive status word bits of TopDriveStatus frames (valid ones) from t.
double first_drive_bit(const Bus& b, double t, uint16_t bit) {
  for (const auto& x : b.all) {
    if (x.id != proto::TopDriveStatus::kId || x.t < t) continue;
    proto::TopDriveStatus s;
    if (proto::decode(x.f, s) == proto::DecodeResult::Ok && (s.status_word & bit)) return x.t;
  }
  return std::nan("");
}

// ---- the fault table ----------------------------------------------------------------------
enum class Expect { Trip, RideThrough, Degraded, DriveHolds, Standby };
struct FaultSpec {
  const char* name;        // plant_sim fault, or a harness action
  double t, duration;      // plant time [s] (bus run) / seconds after the run starts
  Expect expect;
  double max_detect_ms;    // detection bound (trip / drive hold / standby)
  const char* counter;     // stickslipd bus counter that must grow (ride-through), or ""
  const char* extra;       // extra scenario keys
};
// Bus run: one fault at a time with 2 s or more between them (the string settles again).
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
// Real-time runs: seconds after plant_sim starts.
constexpr double kLinkDownAt = 3.0, kLinkDownFor = 0.5;
constexpr double kFloodForeignAt = 6.0, kFloodOwnAt = 9.0, kFloodFor = 1.5;
constexpr double kRtBusDuration = 12.5;
constexpr double kKillPlantAt = 3.0, kRestartPlantAfter = 1.0;
constexpr double kKillDaemonAt = 7.0, kRestartDaemonAfter = 1.5;
constexpr double kRtKillDuration = 12.0;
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
std::string steady_scenario(const std::string& controller, double duration) {
  std::ostringstream o;
  o << "name = \"process-faults\"\nduration = " << duration
    << "\nstart = \"steady\"\nstart_speed = 10.0\n\n[[event]]\nt = 0.0\nenable = true\n"
    << "controller = \"" << controller << "\"\ntarget = 10.0\ntop_drive = 10.0\n";
  return o.str();
}

// The growth of one of stickslipd's bus counters (a telemetry column: run totals per tick)
// from the last tick before t0 to the last tick at or before t1.
long counter_delta(const Csv& tele, const std::vector<double>& tt, const std::string& col, double t0, double t1) {
  const auto& v = tele.col(col);
  double at0 = 0, at1 = 0;
  for (std::size_t i = 0; i < tt.size(); ++i) {
    if (tt[i] < t0) at0 = v[i];
    if (tt[i] <= t1) at1 = v[i];
  }
  return static_cast<long>(at1 - at0);
}

// stickslipd's closing line "bus rx_frames=... crc_errors=..." summed over its runs.
std::map<std::string, uint64_t> daemon_counters(const std::vector<fs::path>& logs) {
  std::map<std::string, uint64_t> m;
  for (const auto& p : logs) {
    std::ifstream in(p);
    std::string line;
    while (std::getline(in, line)) {
      std::string prefix;
      std::size_t at = line.find("; bus ");
      if (at != std::string::npos) {
        at += 6;
      } else if (line.rfind("stickslipd: socket ", 0) == 0) {
        at = 19;
        prefix = "socket.";
      } else {
        continue;
      }
      std::istringstream w(line.substr(at));
      std::string kv;
      while (w >> kv) {
        const auto eq = kv.find('=');
        if (eq != std::string::npos) m[prefix + kv.substr(0, eq)] += std::strtoull(kv.c_str() + eq + 1, nullptr, 10);
      }
    }
  }
  return m;
}

struct Result {
  std::string fault, expect, reaction;
  double detect_ms = std::nan(""), recover_ms = std::nan(""), bound_ms = std::nan("");
  bool ok = true;
  bool precondition_failed = false;  // the fault met a state it was not meant for (retried)
  std::string why;
};

struct Procs {
  Procs(const Args& args, fs::path run_dir)
      : a(args), dir(std::move(run_dir)), daemon(find_program("stickslipd", args.bin_dir)),
        plant(find_program("plant_sim", args.bin_dir)) {}
  const Args& a;
  fs::path dir;
  std::string daemon, plant;
  pid_t dump = -1, d = -1, p = -1;
  int d_runs = 0, p_runs = 0;
  bool started_ = false;
  bool lockstep = false;
  std::vector<std::string> daemon_extra;  // e.g. --inject-solver
  std::vector<fs::path> daemon_logs, telemetry, bus_logs;
  // candump exits when the interface goes down ("read: Network is down"): its errors go to
  // candump.err, and it is started again (appending to bus.log) after the link is back.
  void start_dump() {
    std::error_code ec;
    if (!started_) fs::remove(dir / "bus.log", ec);
    started_ = true;
    const std::string cmd = "exec candump -L -r 8388608 vcan0 >>'" + (dir / "bus.log").string() +
                            "' 2>>'" + (dir / "candump.err").string() + "'";
    dump = spawn({"sh", "-c", cmd}, (dir / "candump.out").string());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  void restart_dump() {
    if (dump > 0 && wait_for(dump, 0.0) == -1) terminate(dump, 1.0);
    start_dump();
  }
  void start_daemon() {
    ++d_runs;
    const fs::path tele = dir / ("telemetry." + std::to_string(d_runs) + ".csv");
    const fs::path log = dir / ("stickslipd." + std::to_string(d_runs) + ".log");
    std::error_code ec;
    fs::remove(tele, ec);
    telemetry.push_back(tele);
    daemon_logs.push_back(log);
    const fs::path own = dir / ("stickslipd." + std::to_string(d_runs) + ".bus.log");
    bus_logs.push_back(own);
    std::vector<std::string> argv{daemon, "--config", a.daemon_config, "--telemetry", tele.string(),
                                  "--bus-log", own.string()};
    if (lockstep) argv.push_back("--lockstep");
    argv.insert(argv.end(), daemon_extra.begin(), daemon_extra.end());
    d = spawn(argv, log.string());
    for (int i = 0; i < 200 && !fs::exists(tele); ++i)
      if (wait_for(d, 0.02) != -1) throw std::runtime_error("stickslipd exited at start (see " + log.string() + ")");
  }
  void start_plant(const fs::path& scenario, double duration) {
    ++p_runs;
    std::vector<std::string> argv{plant, "--config", a.plant_config, "--scenario", scenario.string(),
                                  "--duration", std::to_string(duration), "--csv",
                                  (dir / ("truth." + std::to_string(p_runs) + ".csv")).string()};
    if (lockstep) argv.push_back("--lockstep");
    p = spawn(argv, (dir / ("plant_sim." + std::to_string(p_runs) + ".log")).string());
  }
  // candump, then stickslipd, then plant_sim with the scenario; returns plant_sim's start time.
  double start_all(const fs::path& scenario, double duration) {
    start_dump();
    start_daemon();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const double t0 = unix_now();
    start_plant(scenario, duration);
    return t0;
  }
  void kill9(pid_t& pid) {
    kill(pid, SIGKILL);
    wait_for(pid, 5.0);
    pid = -1;
  }
  // Waits for plant_sim's end, stops stickslipd (SIGTERM) and candump; returns their status.
  std::string finish(double plant_timeout) {
    std::string why;
    const int prc = p > 0 ? wait_for(p, plant_timeout) : 0;
    if (prc == -1) terminate(p, 3.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    int drc = d > 0 ? terminate(d, 5.0) : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    terminate(dump, 2.0);
    if (prc != 0) why += "plant_sim exited with " + std::to_string(prc) + "; ";
    if (drc != 0 && drc != 128 + SIGTERM) why += "stickslipd exited with " + std::to_string(drc) + "; ";
    return why;
  }
};

// Every run's bus log and stickslipd telemetry, for the invariant check at the end.
struct Logs {
  std::vector<fs::path> buses, telemetry;
  void add(const Procs& p) {
    buses.push_back(p.dir / "bus.log");
    telemetry.insert(telemetry.end(), p.telemetry.begin(), p.telemetry.end());
  }
};

// First row at or after t (up to `until`) whose mode satisfies pred; its time, NaN if none.
double first_row(const std::vector<double>& t, const std::vector<std::string>& mode, double from,
                 double until, const std::function<bool(const std::string&)>& pred) {
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= from - 1e-9 && t[i] <= until + 1e-9 && pred(mode[i])) return t[i];
  return std::nan("");
}
const auto kNotActive = [](const std::string& m) { return m != "ACTIVE"; };
const auto kActive = [](const std::string& m) { return m == "ACTIVE"; };
const auto kFault = [](const std::string& m) { return m == "FAULT"; };
const auto kStandby = [](const std::string& m) { return m == "STANDBY"; };

// Mode of the last row before t ("" if none): a reaction only counts from ACTIVE.
std::string mode_before(const std::vector<double>& t, const std::vector<std::string>& mode, double at) {
  std::string m;
  for (std::size_t i = 0; i < t.size() && t[i] < at - 1e-9; ++i) m = mode[i];
  return m;
}
// Rows in FAULT within [from, until] that still sent a setpoint (must be none).
std::size_t sent_in_fault(const Csv& tele, const std::vector<double>& t, double from, double until) {
  const auto& mode = tele.txt("mode");
  const auto& sent = tele.col("sent");
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= from && t[i] <= until && mode[i] == "FAULT" && sent[i] == 1) ++n;
  return n;
}

void fail_if(Result& r, bool bad, const std::string& why) {
  if (!bad) return;
  r.ok = false;
  r.why += (r.why.empty() ? "" : "; ") + why;
}

// A real-time fault injected while stickslipd was not ACTIVE tests nothing: on this shared VM a
// stall of plant_sim just before it can trip a status timeout (a 12-16 CI run: a 66 ms gap in
// its frames 140 ms before the link went down). run() repeats such a run once.
void precondition_if(Result& r, bool bad, const std::string& why) {
  fail_if(r, bad, why);
  if (bad) r.precondition_failed = true;
}

// Run 1, lockstep: plant-side faults at scheduled simulated times.
void bus_faults(const Args& a, const fs::path& dir, std::vector<Result>& results,
                std::string& run_errors, Logs& logs) {
  Procs pr(a, dir);
  fs::create_directories(pr.dir);
  const fs::path sc = pr.dir / "scenario.toml";
  write_file_atomic(sc, scenario_text(a.controller));
  std::fprintf(stderr, "faults: bus faults, lockstep (%.0f s simulated) ...\n", kBusRunDuration);
  pr.lockstep = true;
  pr.start_all(sc, kBusRunDuration);
  run_errors += pr.finish(a.timeout);
  logs.add(pr);

  const Csv tele = read_csv(pr.telemetry.front());
  const Csv truth = read_csv(pr.dir / "truth.1.csv");
  const auto& tt = tele.col("t");
  const auto& mode = tele.txt("mode");
  const auto& pt = truth.col("t");
  const auto& sw = truth.col("status_word");
  const auto counters = daemon_counters(pr.daemon_logs);
  for (const auto& f : kBusFaults) {
    Result r;
    r.fault = f.name;
    const double end = f.t + f.duration, next = end + 1.9;
    const std::string before = mode_before(tt, mode, f.t);
    fail_if(r, before != "ACTIVE", "not ACTIVE when the fault began (" + before + ")");
    long counted = -1;  // the fault's own rejections, counted in its window
    if (*f.counter) {
      counted = counter_delta(tele, tt, f.counter, f.t, end + 0.2);
      fail_if(r, counted <= 0, std::string("no ") + f.counter + " counted during the fault");
    }
    if (f.expect == Expect::Trip) {
      r.expect = "ACTIVE -> FAULT, setpoints stop; ACTIVE again after";
      const double trip = first_row(tt, mode, f.t, next, kFault);
      const std::size_t leaked = sent_in_fault(tele, tt, f.t, next);
      fail_if(r, leaked > 0, std::to_string(leaked) + " setpoints sent in FAULT");
      const double back = first_row(tt, mode, end, next, kActive);
      r.bound_ms = f.max_detect_ms;
      r.detect_ms = 1e3 * (trip - f.t);
      r.recover_ms = 1e3 * (back - end);
      r.reaction = std::isfinite(trip) ? "FAULT, no setpoint in it" : "no FAULT";
      fail_if(r, !std::isfinite(trip), "never went to FAULT");
      fail_if(r, std::isfinite(trip) && r.detect_ms > r.bound_ms + 1e-6, "detected too late");
      fail_if(r, !std::isfinite(back), "not ACTIVE again within 1.9 s of the fault's end");
    } else if (f.expect == Expect::RideThrough) {
      r.expect = "rejected and counted, stays ACTIVE";
      const double bad = first_row(tt, mode, f.t, end + 0.1, kNotActive);
      r.reaction = std::isfinite(bad) ? "left ACTIVE" : "stayed ACTIVE";
      fail_if(r, std::isfinite(bad), "left ACTIVE " + std::to_string(static_cast<int>(1e3 * (bad - f.t))) + " ms after onset");
    } else if (f.expect == Expect::Degraded) {
      // A tick with no fresh status (2 frames in a row lost, or 1 lost and the next refused
      // after a counter jump) trips FAULT for fault_recover_ticks: measured, not hidden.
      r.expect = "losses counted; a control period without status trips FAULT briefly; >= 70 % ACTIVE";
      std::size_t n = 0, act = 0, trips = 0;
      bool was = true;
      for (std::size_t i = 0; i < tt.size(); ++i) {
        if (tt[i] < f.t || tt[i] > end) continue;
        ++n;
        const bool is = mode[i] == "ACTIVE";
        act += is;
        trips += was && !is;
        was = is;
      }
      const double frac = n ? static_cast<double>(act) / static_cast<double>(n) : 0;
      const double back = first_row(tt, mode, end, next, kActive);
      r.recover_ms = 1e3 * (back - end);
      r.reaction = std::to_string(trips) + " trips, ACTIVE " + std::to_string(static_cast<int>(std::lround(100 * frac))) + " % of the ticks";
      fail_if(r, frac < 0.7, "ACTIVE less than 70 % of the ticks");
      fail_if(r, !std::isfinite(back), "not ACTIVE after the fault");
    } else if (f.expect == Expect::DriveHolds) {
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
    } else {  // Standby
      r.expect = "ACTIVE -> STANDBY (panel timeout 0.3 s)";
      const double st = first_row(tt, mode, f.t, next, kStandby);
      r.bound_ms = f.max_detect_ms;
      r.detect_ms = 1e3 * (st - f.t);
      r.recover_ms = 1e3 * (first_row(tt, mode, end, next, kActive) - end);
      r.reaction = std::isfinite(st) ? "STANDBY" : "stayed ACTIVE";
      fail_if(r, !std::isfinite(st) || r.detect_ms > r.bound_ms + 1e-6, "no STANDBY in time");
    }
    if (counted >= 0) r.reaction += "; " + std::string(f.counter) + " +" + std::to_string(counted);
    results.push_back(r);
  }
  // The run's totals as stickslipd prints them at exit: every class counted, and the same
  // numbers as the telemetry's last row.
  Result c;
  c.fault = "bus run: rejections counted";
  c.expect = "every rejection class of the faults above counted by stickslipd";
  for (const char* k : {"timeouts", "crc_errors", "repeats", "dlc_errors", "out_of_range", "lost_frames",
                        "counter_jumps"}) {
    const uint64_t n = counters.count(k) ? counters.at(k) : 0;
    c.reaction += (c.reaction.empty() ? "" : ", ") + std::string(k) + " " + std::to_string(n);
    fail_if(c, n == 0, std::string("no ") + k);
    const auto& col = tele.col(k);
    fail_if(c, col.empty() || static_cast<uint64_t>(col.back()) != n,
            std::string(k) + ": telemetry's last row differs from the exit total");
  }
  results.push_back(c);
}

// Run 2, real time: link down/up and floods (stickslipd ends normally: its counters count).
void realtime_bus_faults(const Args& a, const fs::path& dir, std::vector<Result>& results,
                         std::string& run_errors, Logs& logs) {
  Procs pr(a, dir);
  fs::create_directories(pr.dir);
  const fs::path sc = pr.dir / "scenario.toml";
  write_file_atomic(sc, steady_scenario(a.controller, kRtBusDuration));
  std::fprintf(stderr, "faults: real time (%.0f s): link down/up, floods ...\n", kRtBusDuration);
  const double t0 = pr.start_all(sc, kRtBusDuration);
  sleep_until_unix(t0 + kLinkDownAt);
  const double down_at = unix_now();
  if (std::system("ip link set vcan0 down") != 0) run_errors += "ip link set vcan0 down failed; ";
  sleep_until_unix(down_at + kLinkDownFor);
  const double up_at = unix_now();
  if (std::system("ip link set vcan0 up") != 0) run_errors += "ip link set vcan0 up failed; ";
  pr.restart_dump();
  sleep_until_unix(t0 + kFloodForeignAt);
  const double ff_at = unix_now();
  pid_t fl = spawn({"cangen", "vcan0", "-g", "0", "-i", "-I", "5A5", "-L", "8", "-D", "r"}, (pr.dir / "cangen-foreign.log").string());
  sleep_until_unix(ff_at + kFloodFor);
  terminate(fl, 1.0);
  sleep_until_unix(t0 + kFloodOwnAt);
  const double fo_at = unix_now();
  fl = spawn({"cangen", "vcan0", "-g", "0", "-i", "-I", "200", "-L", "8", "-D", "r"}, (pr.dir / "cangen-own.log").string());
  sleep_until_unix(fo_at + kFloodFor);
  terminate(fl, 1.0);
  run_errors += pr.finish(kRtBusDuration + 30);
  logs.add(pr);
  const Bus b = read_bus(pr.dir / "bus.log");
  const Csv tele1 = read_csv(pr.telemetry.at(0));
  const auto& ut = tele1.col("unix_time");
  const auto& mode = tele1.txt("mode");
  const auto counters = daemon_counters(pr.daemon_logs);
  {
    Result r;
    r.fault = "link down 0.5 s (ip link)";
    r.expect = "sends fail (counted), FAULT; ACTIVE again after up";
    // Onset: the last TopDriveStatus stickslipd received before the link went down, from its
    // own bus log (SO_TIMESTAMP). candump is no witness here: on ENETDOWN the kernel reports
    // the error before the frames still queued, and `ip` itself takes a while under UML.
    const double last = last_before(read_bus(pr.bus_logs.at(0)), proto::TopDriveStatus::kId, up_at);
    const double trip = first_row(ut, mode, last, up_at + 0.5, kFault);
    const double back = first_row(ut, mode, up_at, up_at + 2.0, kActive);
    precondition_if(r, mode_before(ut, mode, last) != "ACTIVE", "not ACTIVE when the link went down");
    fail_if(r, sent_in_fault(tele1, ut, last, up_at + 2.0) > 0, "setpoints sent in FAULT");
    r.bound_ms = 60;
    r.detect_ms = 1e3 * (trip - last);
    r.recover_ms = 1e3 * (back - up_at);
    const uint64_t ioe = counters.count("socket.io_errors") ? counters.at("socket.io_errors") : 0;
    r.reaction = (std::isfinite(trip) ? "FAULT" : std::string("no trip")) + ", socket io_errors " + std::to_string(ioe);
    fail_if(r, !std::isfinite(last) || last < down_at - 0.1, "no status frame received before the link went down");
    fail_if(r, !std::isfinite(trip), "never left ACTIVE");
    // +1 ms: the telemetry's CLOCK_REALTIME offset is sampled once, the bus time is the kernel's.
    fail_if(r, std::isfinite(trip) && r.detect_ms > r.bound_ms + 1.0, "detected too late");
    fail_if(r, !std::isfinite(back), "not ACTIVE again within 2 s");
    fail_if(r, ioe == 0, "no failed send counted");
    results.push_back(r);
  }
  for (const auto& [label, at, id] : {std::tuple<const char*, double, uint32_t>{"cangen flood 1.5 s, foreign id 0x5A5", ff_at, 0x5A5u},
                                      std::tuple<const char*, double, uint32_t>{"cangen flood 1.5 s, own id 0x200", fo_at, 0x200u}}) {
    Result r;
    r.fault = label;
    r.expect = "rejected and counted (a burst on an own id may trip FAULT); ACTIVE within 1 s of its end";
    uint64_t n = 0;
    for (const auto& x : b.all)
      if (x.t >= at && x.t <= at + kFloodFor && x.id == id) ++n;
    const double left = first_row(ut, mode, at, at + kFloodFor, kNotActive);
    const double back = first_row(ut, mode, at + kFloodFor, at + kFloodFor + 1.0, kActive);
    r.reaction = std::to_string(n) + " frames on the bus; " + (std::isfinite(left) ? "FAULT during it" : "stayed ACTIVE");
    r.recover_ms = std::isfinite(left) ? 1e3 * (back - (at + kFloodFor)) : 0;
    fail_if(r, n < 100, "the flood did not reach the bus");
    if (id == proto::TopDriveStatus::kId) {  // random data on our id: refused by the CRC check
      const uint64_t crc = counters.count("crc_errors") ? counters.at("crc_errors") : 0;
      r.reaction += ", crc_errors " + std::to_string(crc);
      fail_if(r, crc == 0, "no CRC error counted");
    }
    fail_if(r, std::isfinite(left) && !std::isfinite(back), "not ACTIVE within 1 s of the flood's end");
    results.push_back(r);
  }
}

// Run 3, real time: plant_sim and then stickslipd killed with SIGKILL and restarted.
void kill_faults(const Args& a, const fs::path& dir, std::vector<Result>& results,
                 std::string& run_errors, Logs& logs) {
  Procs pr(a, dir);
  fs::create_directories(pr.dir);
  const fs::path sc = pr.dir / "scenario.toml";
  write_file_atomic(sc, steady_scenario(a.controller, kRtKillDuration));
  std::fprintf(stderr, "faults: real time (%.0f s): SIGKILL and restart of plant_sim, then stickslipd ...\n", kRtKillDuration);
  const double t0 = pr.start_all(sc, kRtKillDuration);
  sleep_until_unix(t0 + kKillPlantAt);
  const double kp = unix_now();
  pr.kill9(pr.p);
  sleep_until_unix(kp + kRestartPlantAfter);
  const double rp = unix_now();
  pr.start_plant(sc, kRtKillDuration - kKillPlantAt - kRestartPlantAfter);
  sleep_until_unix(t0 + kKillDaemonAt);
  const double kd = unix_now();
  pr.kill9(pr.d);
  sleep_until_unix(kd + kRestartDaemonAfter);
  const double rd = unix_now();
  pr.start_daemon();
  run_errors += pr.finish(kRtKillDuration + 30);
  logs.add(pr);
  const Bus b = read_bus(pr.dir / "bus.log");
  const Csv tele1 = read_csv(pr.telemetry.at(0));
  const auto& ut = tele1.col("unix_time");
  const auto& mode = tele1.txt("mode");
  auto bus_not_active = [](int m) { return m != static_cast<int>(proto::ControllerMode::Active); };
  {
    Result r;
    r.fault = "plant_sim SIGKILL, restarted after 1 s";
    r.expect = "FAULT (status timeout), setpoints stop; ACTIVE again on its frames";
    const double on = last_before(b, proto::TopDriveStatus::kId, kp + 0.001);
    const double trip = first_row(ut, mode, on, rp, kFault);
    precondition_if(r, mode_before(ut, mode, on) != "ACTIVE", "not ACTIVE when plant_sim was killed");
    fail_if(r, sent_in_fault(tele1, ut, on, rp) > 0, "setpoints sent in FAULT");
    const double wall = first_status(b, on, rp, bus_not_active);
    double first_new = std::nan("");
    for (const auto& x : b.all)
      if (x.id == proto::TopDriveStatus::kId && x.t > rp) {
        first_new = x.t;
        break;
      }
    const double back = first_row(ut, mode, first_new, first_new + 2.0, kActive);
    r.bound_ms = 60;
    r.detect_ms = 1e3 * (trip - on);
    r.recover_ms = 1e3 * (back - first_new);
    r.reaction = std::string(std::isfinite(trip) ? "FAULT" : "no trip") + " (on the bus after " +
                 std::to_string(static_cast<int>(std::lround(1e3 * (wall - on)))) + " ms)";
    fail_if(r, !std::isfinite(trip), "never left ACTIVE");
    fail_if(r, std::isfinite(trip) && r.detect_ms > r.bound_ms + 1.0, "detected too late");
    fail_if(r, !std::isfinite(back), "not ACTIVE again within 2 s of its first frame");
    results.push_back(r);
  }
  {
    Result r;
    r.fault = "stickslipd SIGKILL, restarted after 1.5 s";
    r.expect = "drive holds, ramps after 1 s; setpoints again after the restart";
    const double on = last_before(b, proto::SpeedSetpoint::kId, kd + 0.001);
    // The drive's reaction at the due time of plant_sim's step that held (its truth CSV's
    // unix_time), so a stall of the machine is not counted; the bus shows it later.
    const double hold_bus = first_drive_bit(b, on, proto::TopDriveStatus::kStatusWordSetpointTimeout);
    const double ramp = first_drive_bit(b, on, proto::TopDriveStatus::kStatusWordRampToSafe);
    double hold = std::nan("");
    {
      const Csv tr = read_csv(pr.dir / ("truth." + std::to_string(pr.p_runs) + ".csv"));
      const auto& ut_p = tr.col("unix_time");
      const auto& sw = tr.col("status_word");
      for (std::size_t i = 0; i < ut_p.size(); ++i)
        if (ut_p[i] >= on && (static_cast<unsigned>(sw[i]) & proto::TopDriveStatus::kStatusWordSetpointTimeout)) {
          hold = ut_p[i];
          break;
        }
    }
    double sp_again = std::nan("");
    for (const auto& x : b.all)
      if (x.id == proto::SpeedSetpoint::kId && x.t > rd) {
        sp_again = x.t;
        break;
      }
    r.bound_ms = 60 + 20;  // the drive's 60 ms setpoint timeout, then up to 2 of its 10 ms steps
    r.detect_ms = 1e3 * (hold - on);
    r.recover_ms = 1e3 * (sp_again - rd);
    r.reaction = "hold (on the bus after " + std::to_string(static_cast<int>(std::lround(1e3 * (hold_bus - on)))) + " ms)";
    if (std::isfinite(ramp) && ramp < rd) r.reaction += ", ramp after " + std::to_string(static_cast<int>(std::lround(1e3 * (ramp - hold)))) + " ms";
    r.reaction += "; first setpoint " + std::to_string(static_cast<int>(std::lround(r.recover_ms))) + " ms after the restart";
    fail_if(r, !std::isfinite(hold), "drive did not hold");
    fail_if(r, std::isfinite(hold) && r.detect_ms > r.bound_ms + 1.0, "hold later than the bound");
    fail_if(r, !(ramp < rd), "no ramp to the safe speed");
    fail_if(r, !std::isfinite(sp_again), "no setpoint after the restart");
    results.push_back(r);
  }
}

// Run 4, real time with the NMPC: solver faults injected into stickslipd from t = 2 s on
// (`--inject-solver KIND@2`), one short run per kind. Read from the telemetry (tick times).
void solver_faults(const Args& a, const fs::path& dir, std::vector<Result>& results,
                   std::string& run_errors, Logs& logs) {
  struct Kind {
    const char* name;
    const char* label;
    bool refused;  // the result is not used (shifted plan, then FALLBACK); else used as is
  };
  const Kind kinds[] = {
      {"hang", "solver hangs", true},          {"slow", "solve past the deadline", true},
      {"fail", "solver error status", true},   {"nan", "NaN move from the solver", true},
      {"infeasible", "infeasible result (NLopt x off the constraints)", true},
      {"roundoff", "roundoff-limited stop, feasible x", false},
      {"diverge", "estimator covariance blow-up", true},
  };
  constexpr double kAt = 2.0, kDur = 5.0, kCheck = 2.0;
  auto run_kind = [&](const Kind& k, const fs::path& run_dir) {
    Procs pr(a, run_dir);
    fs::create_directories(pr.dir);
    const fs::path sc = pr.dir / "scenario.toml";
    write_file_atomic(sc, steady_scenario("nmpc", kDur));
    std::fprintf(stderr, "faults: real time (%.0f s): NMPC, --inject-solver %s@%.0f ...\n", kDur, k.name, kAt);
    pr.daemon_extra = {"--inject-solver", std::string(k.name) + "@" + std::to_string(kAt)};
    pr.start_all(sc, kDur);
    const std::string why = pr.finish(kDur + 30);
    // Even with a hung solver thread (detached at shutdown), stickslipd must end on SIGTERM.
    if (!why.empty()) run_errors += std::string(k.name) + ": " + why;
    logs.add(pr);

    Result r;
    r.fault = std::string("--inject-solver ") + k.name + ": " + k.label;
    const Csv tele = read_csv(pr.telemetry.at(0));
    const auto& t = tele.col("t");
    const auto& sent = tele.col("sent");
    const auto& mode = tele.txt("mode");
    const auto& src = tele.txt("source");
    const auto& timeouts = tele.col("timeouts");
    double engaged = std::nan(""), first_off = std::nan(""), fb = std::nan("");
    std::size_t missing = 0, rows = 0, on_solver = 0, disengaged = 0;
    double timeouts0 = std::nan(""), timeouts1 = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const bool on = mode[i] == "ACTIVE" || mode[i] == "FALLBACK";
      if (on && !std::isfinite(engaged)) engaged = t[i];
      // From the injection until well before plant_sim's scenario ends (it stops at kDur).
      if (t[i] < kAt - 1e-9 || t[i] > kAt + kCheck + 1e-9 || !std::isfinite(engaged)) continue;
      ++rows;
      if (!std::isfinite(timeouts0)) timeouts0 = timeouts[i];
      timeouts1 = timeouts[i];
      on_solver += src[i] == "solver" && mode[i] == "ACTIVE";
      // Engaged, a setpoint every tick. Disengaged (FAULT) is right only when plant_sim's status
      // frames stopped coming (status timeouts rose: the VM stalled plant_sim; a 12-16 CI run
      // saw it 250 ms late), never as the reaction to a solver fault.
      if (on && sent[i] != 1) ++missing;
      if (!on) ++disengaged;
      if (!std::isfinite(first_off) && (src[i] != "solver" || mode[i] != "ACTIVE")) first_off = t[i];
      if (!std::isfinite(fb) && mode[i] == "FALLBACK") fb = t[i];
    }
    r.bound_ms = 60;
    if (k.refused) {
      r.expect = "result refused: shifted plan, then FALLBACK (SoftSpeed); a setpoint every tick";
      r.detect_ms = 1e3 * (first_off - kAt);
      r.recover_ms = std::nan("");
      r.reaction = std::string(std::isfinite(first_off) ? src[static_cast<std::size_t>(
                                                             std::find(t.begin(), t.end(), first_off) - t.begin())]
                                                       : "none") +
                   (std::isfinite(fb) ? ", FALLBACK after " + std::to_string(static_cast<int>(std::lround(1e3 * (fb - kAt)))) + " ms" : ", no FALLBACK") +
                   ", " + std::to_string(rows - disengaged - missing) + "/" + std::to_string(rows - disengaged) + " engaged ticks with a setpoint";
      fail_if(r, !std::isfinite(first_off), "the faulty result was used");
      fail_if(r, std::isfinite(first_off) && r.detect_ms > r.bound_ms + 1e-6, "detected too late");
      fail_if(r, !std::isfinite(fb), "never fell back to SoftSpeed");
    } else {
      // Real-time deadline misses still happen (each bridged by the shifted plan): the check
      // is that the flagged results are used, i.e. no FALLBACK and the solver drives.
      r.expect = "feasible result used (flagged), stays ACTIVE on the solver";
      const double share = rows ? static_cast<double>(on_solver) / static_cast<double>(rows) : 0;
      r.reaction = std::string(std::isfinite(fb) ? "FALLBACK" : "stayed ACTIVE") + ", solver drove " +
                   std::to_string(static_cast<int>(std::lround(100 * share))) + " % of the ticks, " +
                   std::to_string(rows - disengaged - missing) + "/" + std::to_string(rows - disengaged) + " engaged ticks with a setpoint";
      fail_if(r, std::isfinite(fb), "fell back to SoftSpeed");
      fail_if(r, share < 0.8, "the solver drove less than 80 % of the ticks");
    }
    const double stalls = timeouts1 - timeouts0;
    if (disengaged > 0)
      r.reaction += "; " + std::to_string(disengaged) + " ticks in FAULT, plant status timeouts +" +
                    std::to_string(static_cast<long>(stalls));
    fail_if(r, rows == 0, "no ticks after the injection");
    fail_if(r, missing > 0, std::to_string(missing) + " engaged ticks without a setpoint");
    fail_if(r, disengaged > 0 && !(stalls > 0),
            std::to_string(disengaged) + " ticks disengaged without a plant status timeout");
    // The fault must meet the NMPC driving: ACTIVE on the last tick before it, and the solver's
    // own answer applied on some tick of the 0.5 s before it (a single deadline miss there is
    // fine). Engaged late (a 12-17 CI run: at 2.96 and 2.46 s, against ~0.6 s here), the first
    // engaged solve is already faulty, and "detection" would time the engagement instead.
    bool driven = false;
    std::string last_mode = "none", last_src = "none";
    for (std::size_t i = 0; i < t.size() && t[i] < kAt - 1e-9; ++i) {
      driven = driven || (t[i] >= kAt - 0.5 && mode[i] == "ACTIVE" && src[i] == "solver");
      last_mode = mode[i];
      last_src = src[i];
    }
    if (!driven || last_mode != "ACTIVE") {
      char on[32] = "never engaged", cause[192];
      if (std::isfinite(engaged)) std::snprintf(on, sizeof on, "engaged at %.2f s", engaged);
      std::snprintf(cause, sizeof cause, "not driven by the NMPC in the 0.5 s before the fault (%s; last tick %s, %s)",
                    on, last_mode.c_str(), last_src.c_str());
      // A broken guarantee is a failure whatever the state was: no retry hides it.
      const bool guarantee_broken = missing > 0 || (disengaged > 0 && !(stalls > 0));
      const std::string rest = r.why;
      r.why.clear();
      if (guarantee_broken) fail_if(r, true, cause);
      else precondition_if(r, true, cause);  // the cause first: what failed after it follows from it
      if (!rest.empty()) r.why += "; then " + rest;
    }
    return r;
  };
  for (const Kind& k : kinds) {
    Result r = run_kind(k, dir / k.name);
    if (r.precondition_failed) {
      std::fprintf(stderr, "faults: solver %s: %s; running it again (%s-retry)\n", k.name, r.why.c_str(), k.name);
      r = run_kind(k, dir / (std::string(k.name) + "-retry"));
      r.reaction += " (second run: the first met stickslipd outside ACTIVE)";
    }
    results.push_back(r);
  }
}

void run(const Args& a) {
  if (!inside_vcan()) {
    const int rc = reexec_in_vcan(a.timeout);
    if (rc != 0) throw std::runtime_error("faults: failed inside tools/vcan-run (status " + std::to_string(rc) + ")");
    return;
  }
  const ConfigDoc ddoc = ConfigDoc::load(a.daemon_config);
  const fs::path ctl = [&] {
    fs::path q(ddoc.root().string("controllers"));
    return q.is_absolute() ? q : fs::path(a.daemon_config).parent_path() / q;
  }();
  const control::ControllerSettings cs = control::load_controller_settings(ctl);
  const auto lim = ddoc.root().table("limits");
  const double slew = lim ? lim->number_or("slew", 10.0) : 10.0;
  const double omega_min = lim ? lim->number_or("omega_min", 0.0) : 0.0;
  const fs::path out = a.out;
  std::vector<Result> results;
  std::string run_errors;
  Logs logs;
  bus_faults(a, out / "bus", results, run_errors, logs);
  // The real-time runs, once more if a fault met stickslipd outside ACTIVE (precondition_if);
  // the setpoint invariant below covers both attempts.
  using RunFn = void (*)(const Args&, const fs::path&, std::vector<Result>&, std::string&, Logs&);
  auto with_retry = [&](RunFn fn, const fs::path& dir) {
    std::vector<Result> rs;
    fn(a, dir, rs, run_errors, logs);
    const bool again = std::any_of(rs.begin(), rs.end(), [](const Result& r) { return r.precondition_failed; });
    if (again) {
      std::string why;
      for (const auto& r : rs)
        if (r.precondition_failed) why += (why.empty() ? "" : "; ") + r.fault + ": " + r.why;
      std::fprintf(stderr, "faults: %s: %s; running it again (%s-retry)\n", dir.filename().c_str(),
                   why.c_str(), dir.filename().c_str());
      rs.clear();
      fn(a, dir.string() + "-retry", rs, run_errors, logs);
      for (auto& r : rs) r.reaction += " (second run: the first met stickslipd outside ACTIVE)";
    }
    results.insert(results.end(), rs.begin(), rs.end());
  };
  with_retry(realtime_bus_faults, out / "realtime-bus");
  with_retry(kill_faults, out / "realtime-kill");
  solver_faults(a, out / "solver", results, run_errors, logs);

  // The invariant. On the bus: every SpeedSetpoint decodes, finite, inside [omega_min,
  // omega_max]. In each stickslipd run's telemetry: a setpoint sent on tick k+1 is within the
  // slew limit of the one sent on tick k (the guard limits each step, whatever the time between
  // ticks; after a tick without a setpoint it starts again from the measured speed).
  uint64_t checked = 0, violations = 0;
  for (const auto& p : logs.buses) {
    const Bus b = read_bus(p);
    for (const Frame* x : b.of(proto::SpeedSetpoint::kId)) {
      proto::SpeedSetpoint sp;
      ++checked;
      if (proto::decode(x->f, sp) != proto::DecodeResult::Ok || !std::isfinite(sp.speed) ||
          sp.speed < omega_min - 1e-9 || sp.speed > cs.omega_max + 1e-9)
        ++violations;
    }
  }
  uint64_t pairs = 0;
  for (const auto& p : logs.telemetry) {
    const Csv t = read_csv(p);
    const auto& tick = t.col("tick");
    const auto& sent = t.col("sent");
    const auto& sp = t.col("setpoint");
    for (std::size_t i = 1; i < t.rows(); ++i) {
      if (sent[i] != 1 || sent[i - 1] != 1 || tick[i] != tick[i - 1] + 1) continue;
      ++pairs;
      if (!(std::abs(sp[i] - sp[i - 1]) <= slew * cs.period + 1.5e-3)) ++violations;
    }
  }

  bool all_ok = run_errors.empty() && violations == 0 && checked > 0 && pairs > 0;
  std::printf("%-40s %-6s %9s %8s %10s  %s\n", "fault", "result", "detect_ms", "bound_ms", "recover_ms", "reaction");
  std::ostringstream csv;
  csv << "fault,ok,detect_ms,bound_ms,recover_ms,expected,reaction,why\n";
  JsonWriter js;
  js.begin_object().field("controller", a.controller).key("faults").begin_array();
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, std::isfinite(v) ? "%.0f" : "-", v);
    return std::string(b);
  };
  for (const auto& r : results) {
    all_ok = all_ok && r.ok;
    std::printf("%-40s %-6s %9s %8s %10s  %s%s%s\n", r.fault.c_str(), r.ok ? "ok" : "FAILED",
                num(r.detect_ms).c_str(), num(r.bound_ms).c_str(), num(r.recover_ms).c_str(),
                r.reaction.c_str(), r.why.empty() ? "" : " -- ", r.why.c_str());
    csv << r.fault << "," << (r.ok ? 1 : 0) << "," << num(r.detect_ms) << "," << num(r.bound_ms) << ","
        << num(r.recover_ms) << ",\"" << r.expect << "\",\"" << r.reaction << "\",\"" << r.why << "\"\n";
    js.begin_object().field("fault", r.fault).field("ok", r.ok).field("expected", r.expect)
        .field("reaction", r.reaction).field("detect_ms", r.detect_ms).field("bound_ms", r.bound_ms)
        .field("recover_ms", r.recover_ms).field("why", r.why).end_object();
  }
  js.end_array().field("setpoints_checked", static_cast<long>(checked))
      .field("slew_pairs_checked", static_cast<long>(pairs))
      .field("invariant_violations", static_cast<long>(violations)).field("run_errors", run_errors)
      .field("ok", all_ok).end_object();
  std::printf("setpoint invariant: %llu setpoints on the bus (bounds), %llu consecutive pairs (slew), %llu violations\n",
              static_cast<unsigned long long>(checked), static_cast<unsigned long long>(pairs),
              static_cast<unsigned long long>(violations));
  if (!run_errors.empty()) std::printf("process errors: %s\n", run_errors.c_str());
  write_file_atomic(out / "faults.csv", csv.str());
  write_file_atomic(out / "faults.json", js.str() + "\n");
  if (!a.json.empty()) write_file_atomic(a.json, js.str() + "\n");
  std::printf("wrote %s/faults.csv, faults.json, bus/, realtime-bus/, realtime-kill/, solver/ (bus.log, telemetry, logs)\n", out.string().c_str());
  std::fflush(stdout);
  if (!all_ok) throw std::runtime_error("faults: an expectation failed (see the table)");
}

void setup(CLI::App& app) {
  auto* sub = app.add_subcommand("faults", "fault tests on vcan in real time: bus, link, flood, kill/restart");
  auto a = std::make_shared<Args>();
  sub->add_option("--controller", a->controller, "controller stickslipd runs (default softspeed)");
  sub->add_option("--out", a->out, "output directory (default out/faults)");
  sub->add_option("--json", a->json, "also write the results here");
  sub->add_option("--daemon-config", a->daemon_config, "stickslipd config")->check(CLI::ExistingFile);
  sub->add_option("--plant-config", a->plant_config, "plant_sim config")->check(CLI::ExistingFile);
  sub->add_option("--bin-dir", a->bin_dir, "where stickslipd and plant_sim are");
  sub->add_option("--timeout", a->timeout, "give up after this many seconds (default 600)");
  sub->footer(
      "Runs ~2 minutes inside tools/vcan-run; the table has every fault's detection and\n"
      "recovery time and the expectation it was held to (docs/reliability.md, \"Fault tests\").\n\n"
      "Examples:\n"
      "  stickslip faults --out out/faults\n"
      "  stickslip faults --controller nmpc --daemon-config build/tests/daemon/vcan/stickslipd.toml\n");
  sub->callback([a] { run(*a); });
}
STICKSLIP_COMMAND(setup);

}  // namespace
}  // namespace stickslip::cli
