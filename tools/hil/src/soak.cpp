#include "stickslip/hil/soak.hpp"
#include "stickslip/hil/well_goal.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"
#include "soak_cycle.hpp"
#include "stickslip/eval/trace_io.hpp"
#include "stickslip/hil/logs.hpp"
#include "stickslip/hil/rig_processes.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/well_figures.hpp"
#include "stickslip/eval/well_targets.hpp"
#include "stickslip/daemon/well_inputs.hpp"
#include "stickslip/proto/candump_log.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::hil {
namespace {

struct Dist {
  double p50 = 0, p90 = 0, p99 = 0, p999 = 0, max = 0;
  std::size_t n = 0;
};
Dist dist(const std::vector<double>& v) {
  Dist d;
  for (double x : v)
    if (std::isfinite(x)) {
      ++d.n;
      d.max = std::max(d.max, x);
    }
  d.p50 = percentile(v, 50);
  d.p90 = percentile(v, 90);
  d.p99 = percentile(v, 99);
  d.p999 = percentile(v, 99.9);
  return d;
}

std::string histogram(const std::vector<double>& us) {
  static const double edges[] = {10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 20000, 50000};
  std::vector<std::size_t> n(std::size(edges) + 1, 0);
  std::size_t total = 0;
  for (double x : us) {
    if (!std::isfinite(x)) continue;
    std::size_t i = 0;
    while (i < std::size(edges) && x >= edges[i]) ++i;
    ++n[i];
    ++total;
  }
  std::string out;
  double lo = 0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double hi = i < std::size(edges) ? edges[i] : INFINITY;
    if (n[i] > 0) {
      char line[160];
      const int bar = static_cast<int>(std::ceil(50.0 * static_cast<double>(n[i]) / static_cast<double>(total)));
      std::snprintf(line, sizeof line, "    %7.0f..%-7.0f us %10zu |%.*s\n", lo, hi, n[i], bar,
                    "##################################################");
      out += line;
    }
    lo = hi;
  }
  return out;
}

void print_dist(const char* what, const Dist& d) {
  std::printf("  %-26s n=%-8zu p50 %8.0f  p90 %8.0f  p99 %8.0f  p99.9 %8.0f  max %8.0f us\n",
              what, d.n, d.p50, d.p90, d.p99, d.p999, d.max);
}

void put(JsonWriter& js, const char* k, const Dist& d) {
  js.key(k).begin_object().field("n", static_cast<long>(d.n)).field("p50_us", d.p50)
      .field("p90_us", d.p90).field("p99_us", d.p99).field("p999_us", d.p999)
      .field("max_us", d.max).end_object();
}

// The last complete row of a telemetry file being written: its tick and miss count (-1 when
// there is none yet). Reads only the file's last few kilobytes.
struct TelemetryTail {
  long tick = -1, misses = -1;
};
TelemetryTail telemetry_tail(const fs::path& file) {
  TelemetryTail r;
  std::ifstream in(file, std::ios::binary);
  std::string header;
  if (!in || !std::getline(in, header)) return r;
  int c_tick = -1, c_miss = -1, k = 0;
  std::istringstream hs(header);
  for (std::string name; std::getline(hs, name, ','); ++k) {
    if (name == "tick") c_tick = k;
    if (name == "misses") c_miss = k;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  // From the header's newline at the earliest, so that a first row is found too.
  const std::streamoff from = std::max<std::streamoff>(static_cast<std::streamoff>(header.size()), size - 4096);
  if (from >= size) return r;
  std::string buf(static_cast<std::size_t>(size - from), '\0');
  in.seekg(from);
  in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
  const std::size_t end = buf.rfind('\n');
  if (end == std::string::npos || end == 0) return r;
  const std::size_t start = buf.rfind('\n', end - 1);
  if (start == std::string::npos) return r;
  std::istringstream row(buf.substr(start + 1, end - start - 1));
  k = 0;
  for (std::string v; std::getline(row, v, ','); ++k) {
    if (k == c_tick) r.tick = std::strtol(v.c_str(), nullptr, 10);
    if (k == c_miss) r.misses = std::strtol(v.c_str(), nullptr, 10);
  }
  return r;
}

double load_average() {
  double load = 0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0;
    std::fclose(f);
  }
  return load;
}

// The soak's cycle for the duration as a plant_sim scenario (soak_cycle.hpp), at the well's
// speeds (eval's targets for it), each episode held for the bound plus the band's tail.
soak::Schedule schedule_for(const SoakOptions& o) {
  const ConfigDoc wdoc = ConfigDoc::load(o.well.well);
  const plant::CheckedWell w = plant::load_checked_well(wdoc.root());
  const eval::WellTargets t = eval::well_targets(w, plant::load_sim_options(wdoc.root()));
  return soak::make_schedule(o.duration, o.controller, w.model.nominal.bit.normal,
                             soak::well_cycle(t, o.max_cure_s), o.rop, o.time_compression);
}

soak::Schedule write_soak_scenario(const SoakOptions& o, const fs::path& out) {
  soak::Schedule sc = schedule_for(o);
  write_file_atomic(out / "soak_scenario.toml", sc.scenario);
  return sc;
}

// --report-only: the schedule of the run in `out`, which must be the one these options make.
soak::Schedule schedule_of_run(const SoakOptions& o, const fs::path& out) {
  soak::Schedule sc = schedule_for(o);
  std::ifstream in(out / "soak_scenario.toml");
  if (!in) throw InputError((out / "soak_scenario.toml").string(), "cannot open (no soak ran in --out?)");
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str() != sc.scenario)
    throw InputError("--duration", "the run in " + out.string() + " was made with another --duration, "
                     "--controller or well (its soak_scenario.toml differs from this one's)");
  return sc;
}

RigSetup soak_setup(const SoakOptions& o, const fs::path& out) {
  RigSetup s = rig_setup(out, o.well, o.daemon_config, o.plant_config, o.bin_dir);
  s.daemon_extra = {"--duration", std::to_string(o.duration)};
  if (o.fifo > 0) s.daemon_extra.insert(s.daemon_extra.end(), {"--fifo", std::to_string(o.fifo), "--lock-memory"});
  if (!o.inject_solver.empty()) s.daemon_extra.insert(s.daemon_extra.end(), {"--inject-solver", o.inject_solver});
  return s;
}

// Waits for stickslipd's end (it stops itself after the duration), saying how far it is:
// an hour-long soak is otherwise silent. Elapsed time, ticks and the misses so far, from the
// telemetry file's last complete row.
int wait_with_progress(const SoakOptions& o, const RigProcesses& rig) {
  const double every = std::clamp(o.duration / 10.0, 10.0, 60.0);
  const auto started = std::chrono::steady_clock::now();
  int drc = -1;
  for (double waited = 0; drc == -1 && waited < o.duration + 60; waited += every) {
    drc = rig.wait_daemon(std::min(every, o.duration + 60 - waited));
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (drc == -1 && el < o.duration) {
      const TelemetryTail tt = telemetry_tail(rig.telemetry());
      std::fprintf(stderr, "soak: %.0f of %.0f s, %ld ticks, %ld deadline misses so far\n", el,
                   o.duration, tt.tick + 1, tt.misses);
    }
  }
  return drc;
}

soak::Schedule run_processes(const SoakOptions& o, const fs::path& out) {
  soak::Schedule sc = write_soak_scenario(o, out);
  RigProcesses rig(soak_setup(o, out));
  rig.start_candump();
  rig.start_daemon();
  rig.start_plant(out / "soak_scenario.toml");
  int drc = wait_with_progress(o, rig);
  if (drc == -1) drc = rig.stop_daemon(3.0);
  rig.stop_plant(3.0);
  rig.stop_candump();
  if (drc != 0) throw std::runtime_error("stickslipd exited with " + std::to_string(drc) +
                                         " (see " + rig.daemon_log().string() + ")");
  return sc;
}

double budget_ms(const std::string& daemon_config) {
  const ConfigDoc doc = ConfigDoc::load(daemon_config);
  const auto dt = doc.root().table("daemon");
  return dt ? dt->number_or("budget_ms", 10.0) : 10.0;
}

// Why the solver's plan did not drive an engaged tick. An ACTIVE tick on the shifted plan (or
// on SoftSpeed once the plan ran out) has one cause, in this order: the solver answered with a
// failed status (refused); the tick woke after its own deadline (no time left to wait); the
// solve did not answer by the deadline, or the worker was still on the last job (over
// budget). Ticks in FALLBACK (SoftSpeed drives, the optimizer only tracks) are counted apart.
struct Causes {
  long failure = 0, late_wakeup = 0, over_budget = 0, other = 0;
  long fallback_mode = 0;  // ticks in FALLBACK
  long exhausted = 0;      // ACTIVE ticks on SoftSpeed (the shifted plan ran out), of the above
  long total() const { return failure + late_wakeup + over_budget + other; }
};

// A run of FAULT ticks and what started it (the bus counters that rose on its first tick,
// checked against candump's log of plant_sim's TopDriveStatus frames).
struct FaultEpisode {
  double unix_t = 0, plant_t = std::nan("");
  long ticks = 0;
  std::string reason;
  bool explained = false;
  double silent_ms = std::nan("");  // plant_sim's TopDriveStatus gap on the bus around it
};

struct SoakStats {
  std::size_t ticks = 0, active = 0, fallback = 0, gaps = 0, woke_late = 0, engaged = 0,
              on_solver = 0, sent_disengaged = 0, fault_ticks = 0;
  long misses = 0, solver_failures = 0, solver_busy = 0, guard_trips = 0;
  double budget_ms = 10;
  soak::Cycle cycle;
  Causes causes;
  std::vector<FaultEpisode> faults;
  std::vector<soak::EpisodeResult> episodes;
  std::map<std::string, long> transitions;  // stickslipd's state changes by kind
  Dist late, solve, latency, plant_late;
  std::vector<double> lateness_us, solve_us, latency_us;  // for the histograms
  uint64_t frames = 0, lost = 0;
  SolverHeap heap;
  // Drilling: the reported bit depth first and last, and each model the NMPC used from when.
  double depth_first = 0, depth_last = 0;
  std::vector<std::pair<double, double>> models;  // (t, model depth)
  std::size_t unexplained() const {
    return static_cast<std::size_t>(std::count_if(faults.begin(), faults.end(), [](const FaultEpisode& f) { return !f.explained; }));
  }
};

bool engaged_mode(const std::string& m) { return m == "ACTIVE" || m == "FALLBACK"; }

// Tick i missed its deadline (the optimizer's answer, or its tracking answer in FALLBACK, was
// not in by due + budget, or the worker was still busy), or woke after it: the machine's timing.
bool timing_miss(const Csv& t, std::size_t i, double budget_ms) {
  const auto& misses = t.col("misses");
  const auto& busy = t.col("solver_busy");
  const bool rose = i > 0 && (misses[i] > misses[i - 1] || busy[i] > busy[i - 1]);
  return rose || t.col("lateness_us")[i] > 1e3 * budget_ms;
}

// Per tick of the telemetry: mode counts, the setpoint guarantees, the misses by cause, timings.
void count_ticks(const Csv& t, SoakStats& s) {
  const auto& mode = t.txt("mode");
  const auto& source = t.txt("source");
  const auto& solve = t.col("solve_us");
  const auto& lat = t.col("latency_us");
  const auto& sent = t.col("sent");
  const auto& lateness = t.col("lateness_us");
  const auto& misses = t.col("misses");
  const auto& failures = t.col("solver_failures");
  const auto& busy = t.col("solver_busy");
  s.ticks = t.rows();
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const bool engaged = engaged_mode(mode[i]);
    s.engaged += engaged;
    if (mode[i] == "ACTIVE") ++s.active;
    if (mode[i] == "FAULT") ++s.fault_ticks;
    // The guarantees: an engaged tick always sends a setpoint (solver, shifted plan or
    // fallback); STANDBY and FAULT never do (the drive's own watchdog holds).
    if (engaged && sent[i] != 1) ++s.gaps;
    if (!engaged && sent[i] == 1) ++s.sent_disengaged;
    // A tick that woke after its own deadline cannot have put its setpoint out in time.
    const bool late = lateness[i] > 1e3 * s.budget_ms;
    if (late) ++s.woke_late;
    if (mode[i] == "FALLBACK" || source[i] == "fallback") ++s.fallback;
    if (engaged && source[i] == "solver" && solve[i] > 0) s.solve_us.push_back(solve[i]);
    if (sent[i] == 1 && lat[i] > 0) s.latency_us.push_back(lat[i]);
    if (engaged && source[i] == "solver") ++s.on_solver;
    if (mode[i] == "FALLBACK") ++s.causes.fallback_mode;
    if (mode[i] != "ACTIVE" || source[i] == "solver") continue;
    auto rose = [&](const std::vector<double>& c) { return i > 0 && c[i] > c[i - 1]; };
    if (source[i] == "fallback") ++s.causes.exhausted;
    if (rose(failures)) ++s.causes.failure;
    else if (late) ++s.causes.late_wakeup;
    else if (rose(misses) || rose(busy)) ++s.causes.over_budget;
    else ++s.causes.other;
  }
  s.lateness_us = lateness;
  if (t.rows() > 0) {
    s.misses = static_cast<long>(misses.back());
    s.solver_failures = static_cast<long>(failures.back());
    s.solver_busy = static_cast<long>(busy.back());
    s.guard_trips = static_cast<long>(t.col("guard_trips").back());
  }
}

// The plant time of a unix time, from the truth's rows (each step's due time).
double plant_time_at(const Csv& truth, double unix_t) {
  const auto& ut = truth.col("unix_time");
  const auto& t = truth.col("t");
  const auto it = std::upper_bound(ut.begin(), ut.end(), unix_t);
  if (it == ut.begin()) return ut.empty() ? std::nan("") : t.front();
  return t[static_cast<std::size_t>(it - ut.begin() - 1)];
}

// The FAULT episodes of the telemetry, each with its reason: the bus counters that rose on its
// first tick. A status timeout is explained only if candump saw plant_sim's TopDriveStatus
// frames stop for longer than their timeout just before it (the plant, not stickslipd, went
// silent); a start before plant_sim's first frame is the start-up.
constexpr double kSilenceWindow = 0.1;  // s before a FAULT tick searched for plant_sim's silence

void fault_episodes(const Csv& t, const Csv& truth, const std::vector<double>& status_times, SoakStats& s) {
  static const char* kCounters[] = {"timeouts", "crc_errors", "repeats", "dlc_errors",
                                    "out_of_range", "lost_frames", "counter_jumps"};
  const auto& mode = t.txt("mode");
  const auto& ut = t.col("unix_time");
  const double timeout_s = 1e-9 * static_cast<double>(proto::TopDriveStatus::kTimeoutNs);
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (mode[i] != "FAULT") continue;
    if (i > 0 && mode[i - 1] == "FAULT") {
      ++s.faults.back().ticks;
      continue;
    }
    FaultEpisode f;
    f.unix_t = ut[i];
    f.plant_t = plant_time_at(truth, ut[i]);
    f.ticks = 1;
    // Frames of plant_sim before it on the bus: the last one, and the first one after.
    const auto after = std::upper_bound(status_times.begin(), status_times.end(), ut[i]);
    if (after == status_times.begin()) {
      f.reason = "start-up: no plant frame yet";
      f.explained = i == 0;
      if (!f.explained) f.reason += " (but not on the first tick)";
      s.faults.push_back(f);
      continue;
    }
    // The longest silence of plant_sim on the bus that overlaps the 100 ms (5 ticks) before the
    // tick: the telemetry's due times and candump's kernel times can disagree by a tick or two
    // around a stall of the VM (the CLOCK_REALTIME offset is sampled once at start; skipped
    // ticks leave no row). Measured in the 12-20 hour: 3 of 155 FAULTs had their silence
    // (45-58 ms) end 3.5-20 ms around the FAULT tick, 2 ms of tolerance called them unexplained.
    double longest = 0;
    auto k = std::lower_bound(status_times.begin(), status_times.end(), ut[i] - kSilenceWindow);
    if (k != status_times.begin()) --k;
    for (; k + 1 != status_times.end() && *k < ut[i] + 2e-3; ++k) longest = std::max(longest, *(k + 1) - *k);
    if (after == status_times.end()) longest = INFINITY;  // plant_sim never sent again
    f.silent_ms = 1e3 * longest;
    for (const char* c : kCounters) {
      const auto& v = t.col(c);
      if (i > 0 && v[i] > v[i - 1])
        f.reason += std::string(f.reason.empty() ? "" : ", ") + c + " +" + std::to_string(static_cast<long>(v[i] - v[i - 1]));
    }
    const bool timeout = f.reason.find("timeouts") != std::string::npos;
    const bool bad_frames = !f.reason.empty() && !(timeout && f.reason.find(',') == std::string::npos);
    const bool plant_silent = longest > timeout_s;
    if (timeout) {
      char b[96];
      std::snprintf(b, sizeof b, " (plant_sim silent %.0f ms on the bus)", f.silent_ms);
      f.reason += b;
    }
    f.explained = (timeout && plant_silent) || bad_frames;
    if (f.reason.empty()) f.reason = "no bus counter rose";
    else if (timeout && !plant_silent) f.reason += " but its frames were on the bus in the 100 ms before";
    s.faults.push_back(f);
  }
}

// Per episode: ticks in FAULT and on the solver (telemetry rows mapped to plant time).
void episode_ticks(const Csv& t, const Csv& truth, double budget_ms, SoakStats& s) {
  const auto& mode = t.txt("mode");
  const auto& source = t.txt("source");
  const auto& ut = t.col("unix_time");
  std::size_t e = 0;
  for (std::size_t i = 0; i < t.rows() && !s.episodes.empty(); ++i) {
    const double pt = plant_time_at(truth, ut[i]);
    if (!std::isfinite(pt)) continue;
    while (e + 1 < s.episodes.size() && pt >= s.episodes[e].e.end - 1e-9) ++e;
    soak::EpisodeResult& r = s.episodes[e];
    if (pt < r.e.t - 1e-9 || pt >= r.e.end - 1e-9) continue;
    if (mode[i] == "FAULT") ++r.fault_ticks;
    if (engaged_mode(mode[i])) {
      ++r.ticks;
      r.on_solver += source[i] == "solver";
      r.timing_ticks += timing_miss(t, i, budget_ms);
    }
  }
}

// stickslipd's state changes by kind, from its log ("stickslipd: t=6.503 s ACTIVE -> FALLBACK
// (estimator diverged)").
std::map<std::string, long> transitions(const fs::path& daemon_log) {
  std::map<std::string, long> m;
  std::ifstream in(daemon_log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("stickslipd: t=", 0) != 0 || line.find(" -> ") == std::string::npos) continue;
    const auto at = line.find(" s ");
    if (at != std::string::npos) ++m[line.substr(at + 3)];
  }
  return m;
}

// The arrival times of plant_sim's TopDriveStatus frames in candump's log (unix time).
std::vector<double> status_frame_times(const fs::path& bus_log) {
  std::vector<double> v;
  proto::CandumpLogReader in(bus_log.string());
  proto::LogRecord r;
  while (in.next(r))
    if (!(r.frame.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG | CAN_RTR_FLAG)) &&
        (r.frame.can_id & CAN_SFF_MASK) == proto::TopDriveStatus::kId)
      v.push_back(1e-9 * static_cast<double>(r.timestamp_ns));
  std::sort(v.begin(), v.end());
  return v;
}

// The depths drilled and the bank members used, from the telemetry.
void read_depths(const Csv& t, SoakStats& s) {
  const auto& tt = t.col("t");
  const auto& bd = t.col("bit_depth");
  const auto& md = t.col("model_depth");
  if (tt.empty()) return;
  for (double d : bd)  // the first the panel reported (0 before its first frame)
    if (d > 0) {
      s.depth_first = d;
      break;
    }
  s.depth_last = bd.back();
  for (std::size_t i = 0; i < tt.size(); ++i)
    if (s.models.empty() || md[i] != s.models.back().second) s.models.emplace_back(tt[i], md[i]);
}

SoakStats read_stats(const SoakOptions& o, const soak::Schedule& sc, const fs::path& out) {
  SoakStats s;
  s.budget_ms = budget_ms(o.daemon_config);
  s.cycle = sc.cycle;
  const Csv t = read_csv(out / "telemetry.csv", {"mode", "source"});
  const Csv tr = read_csv(out / "truth.csv", {});
  count_ticks(t, s);
  fault_episodes(t, tr, status_frame_times(out / "bus.log"), s);
  s.episodes = soak::episode_kpis(sc, tr);
  episode_ticks(t, tr, s.budget_ms, s);
  s.late = dist(s.lateness_us);
  s.solve = dist(s.solve_us);
  s.latency = dist(s.latency_us);
  s.plant_late = dist(tr.col("lateness_us"));
  const BusLogSummary bl = summarize_bus_log(out / "bus.log");
  s.frames = bl.total_frames();
  s.lost = bl.total_gaps();
  s.heap = read_solver_heap(out / "stickslipd.log");
  s.transitions = transitions(out / "stickslipd.log");
  read_depths(t, s);
  return s;
}

// The episodes of one kind (all kinds: nullptr): how many ran, were judged and cured, their
// settle times, the worst.
struct KindFigures {
  std::size_t run = 0, judged = 0, interrupted = 0, cured = 0;
  std::vector<double> settle;
  double overshoot_max = -1;
  const soak::EpisodeResult* worst = nullptr;
};
KindFigures kind_figures(const SoakStats& s, const soak::Kind* k, double bound) {
  KindFigures f;
  for (const auto& r : s.episodes) {
    if ((k && r.e.kind != *k) || !r.complete) continue;
    ++f.run;
    if (!r.judged()) {
      ++f.interrupted;
      continue;
    }
    ++f.judged;
    f.cured += r.cured(bound);
    f.settle.push_back(r.kpi.settle >= 0 ? r.kpi.settle : INFINITY);
    f.overshoot_max = std::max(f.overshoot_max, r.kpi.overshoot_percent);
    // The worst: the longest settle time, never settling worst of all.
    auto badness = [](const soak::EpisodeResult& e) { return e.kpi.settle >= 0 ? e.kpi.settle : INFINITY; };
    if (!f.worst || badness(r) > badness(*f.worst)) f.worst = &r;
  }
  return f;
}

std::string settle_text(double v) { return std::isfinite(v) && v >= 0 ? eval::format_settle(v) + " s" : "never"; }

void print_episodes(const SoakOptions& o, const SoakStats& s) {
  std::printf("  episodes (plant time; cured = settled within +-5 %% for the rest of the episode, within %.1f s):\n", o.max_cure_s);
  const soak::Kind kinds[] = {soak::Kind::Cure, soak::Kind::Step, soak::Kind::Wob};
  const char* names[] = {"cure (disabled, stick-slip, enabled)", "target steps", "WOB +30 %"};
  for (int i = 0; i < 3; ++i) {
    const KindFigures f = kind_figures(s, &kinds[i], o.max_cure_s);
    std::vector<double> st = f.settle;
    std::sort(st.begin(), st.end());
    std::printf("    %-38s %3zu run, %3zu judged (%zu with FAULT ticks not), %3zu cured; settle p50 %s, max %s",
                names[i], f.run, f.judged, f.interrupted, f.cured,
                settle_text(st.empty() ? -1 : st[st.size() / 2]).c_str(), settle_text(st.empty() ? -1 : st.back()).c_str());
    if (f.overshoot_max >= 0) std::printf(", overshoot max %.1f %%", f.overshoot_max);
    std::printf("\n");
  }
  const KindFigures all = kind_figures(s, nullptr, o.max_cure_s);
  if (all.worst)
    std::printf("    worst episode: %s (cycle %d, plant t %.1f s): settle %s, %ld of %ld engaged ticks on the solver\n",
                all.worst->e.label.c_str(), all.worst->e.cycle + 1, all.worst->e.t, settle_text(all.worst->kpi.settle).c_str(),
                all.worst->on_solver, all.worst->ticks);
  for (const auto& r : s.episodes)
    if (r.judged() && !r.cured(o.max_cure_s))
      std::printf("    NOT CURED: %s (cycle %d, plant t %.1f s): settle %s; %ld of %ld engaged ticks on the solver, %ld with a deadline miss or late wake-up\n",
                  r.e.label.c_str(), r.e.cycle + 1, r.e.t, settle_text(r.kpi.settle).c_str(), r.on_solver, r.ticks, r.timing_ticks);
}

void print_report(const SoakOptions& o, const SoakStats& s) {
  const soak::Cycle& c = s.cycle;
  std::printf("soak: %.0f s real time, controller %s, the cycle (%.0f s: disable/cure at %g, %g->%g->%g->%g->%g, WOB +30 %%), %zu ticks (%zu ACTIVE, %zu fallback)\n",
              o.duration, o.controller.c_str(), c.seconds(), c.cure, c.cure, c.steps[0], c.steps[1],
              c.steps[2], c.steps[3], s.ticks, s.active, s.fallback);
  std::printf("  host                       %s%s\n", o.host.c_str(), o.loaded ? " (loaded: timing figures not judged)" : "");
  if (!o.inject_solver.empty()) std::printf("  injected solver fault      --inject-solver %s\n", o.inject_solver.c_str());
  print_episodes(o, s);
  if (o.rop > 0) {
    std::printf("  drilling                   %g m/h x %g: bit from %.1f to %.1f m; models used:", o.rop,
                o.time_compression, s.depth_first, s.depth_last);
    for (const auto& [t, d] : s.models) std::printf(" %.0f m from %.1f s;", d, t);
    std::printf("\n");
  }
  std::printf("  engaged ticks w/o setpoint %zu; setpoints while not engaged %zu; ticks woken after their deadline %zu\n",
              s.gaps, s.sent_disengaged, s.woke_late);
  std::printf("  engaged ticks              %zu, %zu on the solver's plan (%.1f %%)\n", s.engaged, s.on_solver,
              s.engaged ? 100.0 * static_cast<double>(s.on_solver) / static_cast<double>(s.engaged) : 0.0);
  std::printf("  deadline misses            %ld (solver answers not in by due + %.0f ms; the tick counter)\n", s.misses, s.budget_ms);
  std::printf("  solver failures            %ld (answers with a failed status, refused)%s\n", s.solver_failures,
              o.max_solver_failures >= 0 ? (", allowed " + std::to_string(o.max_solver_failures)).c_str() : "");
  std::printf("  ACTIVE ticks w/o the plan  %ld: late wake-up %ld, solve over budget %ld, solver failure %ld, other %ld (%ld of them on SoftSpeed: plan exhausted)\n",
              s.causes.total(), s.causes.late_wakeup, s.causes.over_budget, s.causes.failure, s.causes.other, s.causes.exhausted);
  std::printf("  fallback ticks (FALLBACK)  %ld\n", s.causes.fallback_mode);
  std::printf("  speed-guard trips          %ld (top drive past its bounds for longer than [guard] hold_s: the baseline took over)\n",
              s.guard_trips);
  std::printf("  FAULT                      %zu ticks in %zu episodes, %zu unexplained\n", s.fault_ticks, s.faults.size(), s.unexplained());
  std::map<std::string, std::size_t> by_reason;
  for (const auto& f : s.faults) {
    std::string key = f.reason;
    const auto p = key.find(" (plant_sim silent");
    if (p != std::string::npos && f.explained) key = key.substr(0, p) + " (plant_sim silent on the bus)";
    ++by_reason[(f.explained ? "" : "UNEXPLAINED: ") + key];
  }
  for (const auto& [k, n] : by_reason) std::printf("    %4zu x %s\n", n, k.c_str());
  std::printf("  state changes (stickslipd.log):\n");
  for (const auto& [k, n] : s.transitions) std::printf("    %4ld x %s\n", n, k.c_str());
  std::printf("  frames on the bus          %llu, lost (alive-counter gaps) %llu\n",
              static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.lost));
  if (s.heap.reported)
    std::printf("  solver heap                %llu requests served by the arenas, %llu fell back to the system heap\n",
                static_cast<unsigned long long>(s.heap.served),
                static_cast<unsigned long long>(s.heap.fallbacks));
  print_dist("stickslipd loop lateness", s.late);
  std::printf("%s", histogram(s.lateness_us).c_str());
  print_dist("solve time (in time)", s.solve);
  std::printf("%s", histogram(s.solve_us).c_str());
  print_dist("status -> setpoint latency", s.latency);
  std::printf("%s", histogram(s.latency_us).c_str());
  print_dist("plant_sim loop lateness", s.plant_late);
  std::printf("  worst stickslipd lateness  %.0f us\n", s.late.max);
}

void put_kind(JsonWriter& js, const char* k, const KindFigures& f) {
  std::vector<double> st = f.settle;
  js.key(k).begin_object().field("run", static_cast<long>(f.run)).field("judged", static_cast<long>(f.judged))
      .field("with_fault_ticks", static_cast<long>(f.interrupted)).field("cured", static_cast<long>(f.cured))
      .field("settle_p50_s", eval::percentile(st, 0.5)).field("settle_max_s", st.empty() ? 0.0 : *std::max_element(st.begin(), st.end()))
      .field("overshoot_max_percent", f.overshoot_max).end_object();
}

void write_json(const SoakOptions& o, const SoakStats& s, const fs::path& out) {
  JsonWriter js;
  js.begin_object().field("duration_s", o.duration).field("controller", o.controller)
      .field("rop_m_per_h", o.rop).field("time_compression", o.time_compression)
      .field("depth_first_m", s.depth_first).field("depth_last_m", s.depth_last)
      .field("models_used", static_cast<long>(s.models.size()))
      .field("host", o.host).field("loaded", o.loaded).field("inject_solver", o.inject_solver)
      .field("cycle_s", s.cycle.seconds()).field("max_cure_s", o.max_cure_s)
      .field("ticks", static_cast<long>(s.ticks)).field("active_ticks", static_cast<long>(s.active))
      .field("fallback_ticks", static_cast<long>(s.fallback)).field("deadline_misses", s.misses)
      .field("solver_failures", s.solver_failures).field("solver_busy", s.solver_busy)
      .field("guard_trips", s.guard_trips)
      .field("engaged_ticks", static_cast<long>(s.engaged)).field("solver_ticks", static_cast<long>(s.on_solver))
      .field("engaged_ticks_without_setpoint", static_cast<long>(s.gaps))
      .field("setpoints_while_not_engaged", static_cast<long>(s.sent_disengaged))
      .field("ticks_woken_after_deadline", static_cast<long>(s.woke_late))
      .field("frames", static_cast<long>(s.frames)).field("lost_frames", static_cast<long>(s.lost))
      .field("solver_heap_served", static_cast<long>(s.heap.served))
      .field("solver_heap_fallbacks", static_cast<long>(s.heap.fallbacks));
  js.key("misses_by_cause").begin_object().field("late_wakeup", s.causes.late_wakeup)
      .field("solve_over_budget", s.causes.over_budget).field("solver_failure", s.causes.failure)
      .field("other", s.causes.other).field("plan_exhausted_softspeed", s.causes.exhausted)
      .field("fallback_mode_ticks", s.causes.fallback_mode).end_object();
  js.field("fault_ticks", static_cast<long>(s.fault_ticks)).key("faults").begin_array();
  for (const auto& f : s.faults)
    js.begin_object().field("unix_time", f.unix_t).field("plant_t", f.plant_t).field("ticks", f.ticks)
        .field("reason", f.reason).field("explained", f.explained).end_object();
  js.end_array().key("state_changes").begin_object();
  for (const auto& [k, n] : s.transitions) js.field(k.c_str(), n);
  js.end_object();
  const soak::Kind kinds[] = {soak::Kind::Cure, soak::Kind::Step, soak::Kind::Wob};
  js.key("episode_kinds").begin_object();
  for (const soak::Kind k : kinds) put_kind(js, soak::to_string(k), kind_figures(s, &k, o.max_cure_s));
  js.end_object().key("episodes").begin_array();
  for (const auto& r : s.episodes) {
    if (!r.complete) continue;
    js.begin_object().field("label", r.e.label).field("kind", soak::to_string(r.e.kind)).field("cycle", static_cast<long>(r.e.cycle + 1))
        .field("t", r.e.t).field("end", r.e.end).field("judged", r.judged()).field("cured", r.cured(o.max_cure_s))
        .field("fault_ticks", r.fault_ticks).field("engaged_ticks", r.ticks).field("solver_ticks", r.on_solver)
        .field("timing_miss_ticks", r.timing_ticks);
    eval::write_kpi_fields(js, r.kpi);
    js.field("max_torque", r.kpi.max_torque).end_object();
  }
  js.end_array();
  put(js, "lateness", s.late);
  put(js, "solve_time", s.solve);
  put(js, "status_to_setpoint", s.latency);
  put(js, "plant_lateness", s.plant_late);
  js.end_object();
  write_file_atomic(out / "soak.json", js.str() + "\n");
  if (!o.json.empty()) write_file_atomic(o.json, js.str() + "\n");
  std::printf("wrote %s/soak.json, soak_scenario.toml, telemetry.csv, truth.csv, bus.log\n", out.string().c_str());
}

// Why the machine, not stickslipd, may have made a timing figure fail ("" if nothing).
std::string timing_excuse(const SoakOptions& o, const SoakStats& s) {
  char b[160];
  // plant_sim does no solving: when its own loop runs hundreds of ms late the VM stalled.
  if (o.skip_if_stalled_ms > 0 && s.plant_late.p999 > o.skip_if_stalled_ms * 1e3) {
    std::snprintf(b, sizeof b, "the VM stalled (plant_sim p99.9 lateness %.0f ms > %.0f ms)",
                  s.plant_late.p999 / 1e3, o.skip_if_stalled_ms);
    return b;
  }
  if (o.loaded) return "the machine was loaded when the soak began (--skip-if-loaded)";
  return {};
}

SoakOutcome judge(const SoakOptions& o, const SoakStats& s) {
  // The safety guarantees and the solver's failures are checked whatever the machine did.
  std::vector<std::string> bad;
  if (s.active == 0) bad.push_back("the controller never became ACTIVE");
  if (s.gaps > 0) bad.push_back(std::to_string(s.gaps) + " engaged ticks sent no setpoint");
  if (s.sent_disengaged > 0) bad.push_back(std::to_string(s.sent_disengaged) + " setpoints sent in STANDBY or FAULT");
  if (s.unexplained() > 0) bad.push_back(std::to_string(s.unexplained()) + " unexplained FAULT episodes");
  if (s.guard_trips > 0)
    bad.push_back(std::to_string(s.guard_trips) + " speed-guard trips (the controller stalled the string or ran it away)");
  if (o.max_solver_failures >= 0 && s.solver_failures > o.max_solver_failures)
    bad.push_back(std::to_string(s.solver_failures) + " solver failures (allowed " + std::to_string(o.max_solver_failures) + ")");
  const KindFigures all = kind_figures(s, nullptr, o.max_cure_s);
  if (all.judged == 0) bad.push_back("no episode ran to its end without FAULT ticks");
  // An injected solver fault answers without solving: only the fallbacks are checked then.
  const std::string hp = solver_heap_problem(s.heap, is_mpc(o.controller), !o.inject_solver.empty());
  if (!hp.empty()) bad.push_back(hp);
  // Episodes not cured in time: a failure, unless the machine's timing was in it (deadline
  // misses or late wake-ups during the episode) and the machine was loaded or the VM stalled.
  // An episode the solver drove without a timing miss and did not cure fails whatever the load.
  const std::string excuse = timing_excuse(o, s);
  std::vector<std::string> timing;
  std::size_t slow = 0, excused = 0;
  for (const auto& r : s.episodes) {
    if (!r.judged() || r.cured(o.max_cure_s)) continue;
    ++slow;
    excused += !excuse.empty() && r.timing_ticks > 0;
  }
  if (slow > 0) {
    char b[200];
    std::snprintf(b, sizeof b, "%zu of %zu episodes not cured within %.1f s (worst: %s, settle %s)", slow,
                  all.judged, o.max_cure_s, all.worst->e.label.c_str(), settle_text(all.worst->kpi.settle).c_str());
    (excused == slow ? timing : bad).push_back(b);
  }
  if (!bad.empty()) {
    std::string why = "soak: ";
    for (std::size_t i = 0; i < bad.size(); ++i) why += (i ? "; " : "") + bad[i];
    throw std::runtime_error(why);
  }
  if (o.max_misses >= 0 && s.misses > o.max_misses)
    timing.push_back(std::to_string(s.misses) + " deadline misses (allowed " + std::to_string(o.max_misses) + ")");
  if (timing.empty()) return SoakOutcome::Passed;
  std::string what;
  for (std::size_t i = 0; i < timing.size(); ++i) what += (i ? "; " : "") + timing[i];
  if (excuse.empty()) throw std::runtime_error("soak: " + what);
  // Timing only: the machine's, not stickslipd's. Skip, saying so.
  std::printf("soak: skipped: %s; %s say nothing about stickslipd (the guarantees held)\n", excuse.c_str(), what.c_str());
  std::fflush(stdout);
  return SoakOutcome::Skipped;
}

}  // namespace

bool wait_until_idle(double wait_s) {
  // The 1-minute load average lags: right after other tests it is high although nothing runs
  // any more, so wait for it to fall before giving up.
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  const double limit = 0.75 * static_cast<double>(cpus);
  double load = load_average();
  for (double waited = 0; load > limit && waited < wait_s; waited += 2) {
    if (waited == 0)
      std::fprintf(stderr, "soak: load average %.2f on %ld CPUs; waiting up to %.0f s for it to fall below %.2f\n",
                   load, cpus, wait_s, limit);
    sleep(2);
    load = load_average();
  }
  if (load <= limit) return true;
  std::printf("soak: skipped: load average %.2f on %ld CPUs after waiting %.0f s (another job is using the machine)\n",
              load, cpus, wait_s);
  std::fflush(stdout);
  return false;
}

SoakOutcome run_soak(const SoakOptions& given) {
  SoakOptions o = given;
  if (!(o.max_cure_s > 0)) {  // the well's goal (well_goal.hpp)
    const ConfigDoc wdoc = ConfigDoc::load(o.well.well);
    const double t1 = plant::load_checked_well(wdoc.root()).figures.t1;
    const WellGoal g = well_goal(daemon::artifact_dir(o.well.inputs()), t1);
    o.max_cure_s = g.seconds;
    std::printf("soak: episodes judged against the well's goal, %.2f s: %s\n", g.seconds, g.why.c_str());
  }
  const fs::path out = o.out;
  fs::create_directories(out);
  const soak::Schedule sc = o.report_only ? schedule_of_run(o, out) : run_processes(o, out);
  const SoakStats s = read_stats(o, sc, out);
  print_report(o, s);
  write_json(o, s, out);
  return judge(o, s);
}

}  // namespace stickslip::hil
