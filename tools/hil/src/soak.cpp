#include "stickslip/hil/soak.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/hil/logs.hpp"
#include "stickslip/hil/rig_processes.hpp"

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

// A scenario that runs the controller from the start at a constant target for the duration.
fs::path write_soak_scenario(const SoakOptions& o, const fs::path& out) {
  const fs::path scen = out / "soak_scenario.toml";
  std::ostringstream s;
  s << "name = \"soak\"\nduration = " << o.duration + 3.0 << "\nstart = \"steady\"\n"
    << "start_speed = " << o.speed << "\n\n[[event]]\nt = 0.0\nenable = true\ncontroller = \""
    << o.controller << "\"\ntarget = " << o.speed << "\ntop_drive = " << o.speed << "\n";
  write_file_atomic(scen, s.str());
  return scen;
}

RigSetup soak_setup(const SoakOptions& o, const fs::path& out) {
  RigSetup s = rig_setup(out, o.daemon_config, o.plant_config, o.bin_dir);
  s.daemon_extra = {"--duration", std::to_string(o.duration)};
  if (o.fifo > 0) s.daemon_extra.insert(s.daemon_extra.end(), {"--fifo", std::to_string(o.fifo), "--lock-memory"});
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

void run_processes(const SoakOptions& o, const fs::path& out) {
  const fs::path scen = write_soak_scenario(o, out);
  RigProcesses rig(soak_setup(o, out));
  rig.start_candump();
  rig.start_daemon();
  rig.start_plant(scen);
  int drc = wait_with_progress(o, rig);
  if (drc == -1) drc = rig.stop_daemon(3.0);
  rig.stop_plant(3.0);
  rig.stop_candump();
  if (drc != 0) throw std::runtime_error("stickslipd exited with " + std::to_string(drc) +
                                         " (see " + rig.daemon_log().string() + ")");
}

double budget_ms(const std::string& daemon_config) {
  const ConfigDoc doc = ConfigDoc::load(daemon_config);
  const auto dt = doc.root().table("daemon");
  return dt ? dt->number_or("budget_ms", 10.0) : 10.0;
}

struct SoakStats {
  std::size_t ticks = 0, active = 0, fallback = 0, gaps = 0, woke_late = 0;
  long misses = 0;
  double budget_ms = 10;
  Dist late, solve, latency, plant_late;
  std::vector<double> lateness_us, solve_us, latency_us;  // for the histograms
  uint64_t frames = 0, lost = 0;
  SolverHeap heap;
};

// Per tick of the telemetry: mode counts, the setpoint guarantee, the timings.
void count_ticks(const Csv& t, SoakStats& s) {
  const auto& mode = t.txt("mode");
  const auto& source = t.txt("source");
  const auto& solve = t.col("solve_us");
  const auto& lat = t.col("latency_us");
  const auto& sent = t.col("sent");
  const auto& lateness = t.col("lateness_us");
  s.ticks = t.rows();
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (mode[i] == "ACTIVE") ++s.active;
    // The guarantee: an engaged tick always sends a setpoint (solver, shifted plan or fallback).
    if ((mode[i] == "ACTIVE" || mode[i] == "FALLBACK") && sent[i] != 1) ++s.gaps;
    // A tick that woke after its own deadline cannot have put its setpoint out in time.
    if (lateness[i] > 1e3 * s.budget_ms) ++s.woke_late;
    if (mode[i] == "FALLBACK" || source[i] == "fallback") ++s.fallback;
    if (source[i] == "solver" && solve[i] > 0) s.solve_us.push_back(solve[i]);
    if (sent[i] == 1 && lat[i] > 0) s.latency_us.push_back(lat[i]);
  }
  s.lateness_us = lateness;
}

SoakStats read_stats(const SoakOptions& o, const fs::path& out) {
  SoakStats s;
  s.budget_ms = budget_ms(o.daemon_config);
  const Csv t = read_csv(out / "telemetry.csv");
  const Csv tr = read_csv(out / "truth.csv");
  count_ticks(t, s);
  const auto& misses = t.col("misses");
  s.misses = misses.empty() ? 0 : static_cast<long>(misses.back());
  s.late = dist(s.lateness_us);
  s.solve = dist(s.solve_us);
  s.latency = dist(s.latency_us);
  s.plant_late = dist(tr.col("lateness_us"));
  const BusLogSummary bl = summarize_bus_log(out / "bus.log");
  s.frames = bl.total_frames();
  s.lost = bl.total_gaps();
  s.heap = read_solver_heap(out / "stickslipd.log");
  return s;
}

void print_report(const SoakOptions& o, const SoakStats& s) {
  std::printf("soak: %.0f s real time, controller %s at %.1f rad/s, %zu ticks (%zu ACTIVE, %zu fallback)\n",
              o.duration, o.controller.c_str(), o.speed, s.ticks, s.active, s.fallback);
  std::printf("  host                       %s\n", o.host.c_str());
  std::printf("  deadline misses            %ld (solver answers not in by due + %.0f ms: shifted plan sent)\n",
              s.misses, s.budget_ms);
  std::printf("  engaged ticks w/o setpoint %zu; ticks woken after their deadline %zu\n", s.gaps, s.woke_late);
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

void write_json(const SoakOptions& o, const SoakStats& s, const fs::path& out) {
  JsonWriter js;
  js.begin_object().field("duration_s", o.duration).field("controller", o.controller)
      .field("host", o.host)
      .field("ticks", static_cast<long>(s.ticks)).field("active_ticks", static_cast<long>(s.active))
      .field("fallback_ticks", static_cast<long>(s.fallback)).field("deadline_misses", s.misses)
      .field("engaged_ticks_without_setpoint", static_cast<long>(s.gaps))
      .field("ticks_woken_after_deadline", static_cast<long>(s.woke_late))
      .field("frames", static_cast<long>(s.frames)).field("lost_frames", static_cast<long>(s.lost))
      .field("solver_heap_served", static_cast<long>(s.heap.served))
      .field("solver_heap_fallbacks", static_cast<long>(s.heap.fallbacks));
  put(js, "lateness", s.late);
  put(js, "solve_time", s.solve);
  put(js, "status_to_setpoint", s.latency);
  put(js, "plant_lateness", s.plant_late);
  js.end_object();
  write_file_atomic(out / "soak.json", js.str() + "\n");
  if (!o.json.empty()) write_file_atomic(o.json, js.str() + "\n");
  std::printf("wrote %s/soak.json, telemetry.csv, truth.csv, bus.log\n", out.string().c_str());
}

SoakOutcome judge(const SoakOptions& o, const SoakStats& s) {
  // The setpoint guarantee is checked whatever the machine did.
  if (s.active == 0) throw std::runtime_error("soak: the controller never became ACTIVE");
  if (s.gaps > 0)
    throw std::runtime_error("soak: " + std::to_string(s.gaps) + " engaged ticks sent no setpoint");
  const std::string hp = solver_heap_problem(s.heap, is_mpc(o.controller), false);
  if (!hp.empty()) throw std::runtime_error("soak: " + hp);
  if (o.max_misses < 0 || s.misses <= o.max_misses) return SoakOutcome::Passed;
  // plant_sim does no solving: when its own loop runs hundreds of ms late the VM stalled, and
  // the daemon's misses measure the VM, not the daemon. Skip then, saying so.
  if (o.skip_if_stalled_ms > 0 && s.plant_late.p999 > o.skip_if_stalled_ms * 1e3) {
    std::printf("soak: skipped: the VM stalled (plant_sim p99.9 lateness %.0f ms > %.0f ms); %ld "
                "deadline misses (allowed %ld) say nothing about stickslipd\n",
                s.plant_late.p999 / 1e3, o.skip_if_stalled_ms, s.misses, o.max_misses);
    std::fflush(stdout);
    return SoakOutcome::Skipped;
  }
  throw std::runtime_error("soak: " + std::to_string(s.misses) + " deadline misses (allowed " +
                           std::to_string(o.max_misses) + ")");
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

SoakOutcome run_soak(const SoakOptions& o) {
  const fs::path out = o.out;
  fs::create_directories(out);
  run_processes(o, out);
  const SoakStats s = read_stats(o, out);
  print_report(o, s);
  write_json(o, s, out);
  return judge(o, s);
}

}  // namespace stickslip::hil
