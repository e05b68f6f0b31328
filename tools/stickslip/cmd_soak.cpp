// `stickslip soak --duration D`: plant_sim and stickslipd in real time on vcan for D, then the
// timing figures: deadline misses, loop lateness, solve time and status-to-setpoint latency
// percentiles with histograms, frames lost (alive-counter gaps in the candump log), worst
// lateness; plant_sim's own lateness too. `--max-misses N` makes it a pass/fail check.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "harness.hpp"
#include "machine.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"

namespace fs = std::filesystem;


namespace stickslip::cli {
namespace {

using namespace harness;

struct Args {
  double duration = 60;
  std::string controller = "nmpc", out = "out/soak", json, bin_dir;
  std::string daemon_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/stickslipd.toml";
  std::string plant_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/plant_sim.toml";
  double speed = 7.0;
  long max_misses = -1;
  int fifo = 0;
  bool skip_if_loaded = false;
  double wait_for_idle = 0;  // s, with --skip-if-loaded
  double skip_if_stalled_ms = 0;  // 0: off
};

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

void run(const Args& a) {
  if (!(a.duration > 0)) throw InputError("--duration", "must be > 0");
  if (a.skip_if_loaded && !inside_vcan()) {
    // A deadline check means nothing on a machine that is already saturated. The 1-minute load
    // average lags: right after other tests it is high although nothing runs any more, so wait
    // up to --wait-for-idle seconds for it to fall; if it does not, say so and skip (exit 77,
    // ctest's SKIP_RETURN_CODE) instead of failing.
    auto load_now = [] {
      double load = 0;
      if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
        if (std::fscanf(f, "%lf", &load) != 1) load = 0;
        std::fclose(f);
      }
      return load;
    };
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    const double limit = 0.75 * static_cast<double>(cpus);
    double load = load_now();
    for (double waited = 0; load > limit && waited < a.wait_for_idle; waited += 2) {
      if (waited == 0)
        std::fprintf(stderr, "soak: load average %.2f on %ld CPUs; waiting up to %.0f s for it to fall below %.2f\n",
                     load, cpus, a.wait_for_idle, limit);
      sleep(2);
      load = load_now();
    }
    if (load > limit) {
      std::printf("soak: skipped: load average %.2f on %ld CPUs after waiting %.0f s (another job is using the machine)\n",
                  load, cpus, a.wait_for_idle);
      std::fflush(stdout);
      std::exit(77);
    }
  }
  if (!inside_vcan()) {
    const int rc = reexec_in_vcan(a.duration + 180);
    if (rc != 0) throw std::runtime_error("soak failed (status " + std::to_string(rc) + ")");
    return;
  }
  const fs::path out = a.out;
  fs::create_directories(out);
  // A scenario that runs the controller from the start at a constant target for the duration.
  const fs::path scen = out / "soak_scenario.toml";
  {
    std::ostringstream s;
    s << "name = \"soak\"\nduration = " << a.duration + 3.0 << "\nstart = \"steady\"\n"
      << "start_speed = " << a.speed << "\n\n[[event]]\nt = 0.0\nenable = true\ncontroller = \""
      << a.controller << "\"\ntarget = " << a.speed << "\ntop_drive = " << a.speed << "\n";
    write_file_atomic(scen, s.str());
  }
  const fs::path tele = out / "telemetry.csv", truth = out / "truth.csv", bus = out / "bus.log";
  std::error_code ec;
  fs::remove(tele, ec);
  const pid_t dump = spawn({"candump", "-L", "-r", "8388608", "vcan0"}, bus.string());
  std::vector<std::string> dargv{find_program("stickslipd", a.bin_dir), "--config",
                                 a.daemon_config, "--telemetry", tele.string(), "--duration",
                                 std::to_string(a.duration)};
  if (a.fifo > 0) dargv.insert(dargv.end(), {"--fifo", std::to_string(a.fifo), "--lock-memory"});
  const pid_t d = spawn(dargv, (out / "stickslipd.log").string());
  for (int i = 0; i < 600 && !fs::exists(tele); ++i)
    if (wait_for(d, 0.05) != -1) break;
  const pid_t p = spawn({find_program("plant_sim", a.bin_dir), "--config", a.plant_config,
                         "--scenario", scen.string(), "--csv", truth.string()},
                        (out / "plant_sim.log").string());
  // Progress while it runs (an hour-long soak is otherwise silent): elapsed time, ticks and the
  // misses so far, from the telemetry file's last complete row.
  const double every = std::clamp(a.duration / 10.0, 10.0, 60.0);
  const auto started = std::chrono::steady_clock::now();
  int drc = -1;
  for (double waited = 0; drc == -1 && waited < a.duration + 60; waited += every) {
    drc = wait_for(d, std::min(every, a.duration + 60 - waited));
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (drc == -1 && el < a.duration) {
      const TelemetryTail tt = telemetry_tail(tele);
      std::fprintf(stderr, "soak: %.0f of %.0f s, %ld ticks, %ld deadline misses so far\n", el,
                   a.duration, tt.tick + 1, tt.misses);
    }
  }
  if (drc == -1) drc = terminate(d, 3.0);
  const int prc = terminate(p, 3.0);
  terminate(dump, 2.0);
  if (drc != 0) throw std::runtime_error("stickslipd exited with " + std::to_string(drc) +
                                         " (see " + (out / "stickslipd.log").string() + ")");
  (void)prc;

  const double budget_ms = [&] {
    const ConfigDoc doc = ConfigDoc::load(a.daemon_config);
    const auto dt = doc.root().table("daemon");
    return dt ? dt->number_or("budget_ms", 10.0) : 10.0;
  }();
  const Csv t = read_csv(tele);
  const Csv tr = read_csv(truth);
  const auto& mode = t.txt("mode");
  const auto& source = t.txt("source");
  const auto& solve = t.col("solve_us");
  const auto& lat = t.col("latency_us");
  const auto& sent = t.col("sent");
  std::vector<double> solve_active, latency;
  std::size_t active = 0, fallback = 0, gaps = 0, woke_late = 0;
  const auto& lateness = t.col("lateness_us");
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (mode[i] == "ACTIVE") ++active;
    // The guarantee: an engaged tick always sends a setpoint (solver, shifted plan or fallback).
    if ((mode[i] == "ACTIVE" || mode[i] == "FALLBACK") && sent[i] != 1) ++gaps;
    // A tick that woke after its own deadline cannot have put its setpoint out in time.
    if (lateness[i] > 1e3 * budget_ms) ++woke_late;
    if (mode[i] == "FALLBACK" || source[i] == "fallback") ++fallback;
    if (source[i] == "solver" && solve[i] > 0) solve_active.push_back(solve[i]);
    if (sent[i] == 1 && lat[i] > 0) latency.push_back(lat[i]);
  }
  const auto& misses = t.col("misses");
  const long n_miss = misses.empty() ? 0 : static_cast<long>(misses.back());
  const Dist late = dist(t.col("lateness_us"));
  const Dist sol = dist(solve_active);
  const Dist lt = dist(latency);
  const Dist plate = dist(tr.col("lateness_us"));
  const BusLogSummary bl = summarize_bus_log(bus);
  uint64_t frames = 0, lost = 0;
  for (auto& [id, n] : bl.frames) frames += n;
  for (auto& [id, n] : bl.gaps) lost += n;

  std::printf("soak: %.0f s real time, controller %s at %.1f rad/s, %zu ticks (%zu ACTIVE, %zu fallback)\n",
              a.duration, a.controller.c_str(), a.speed, t.rows(), active, fallback);
  std::printf("  host                       %s\n", describe_host().c_str());
  std::printf("  deadline misses            %ld (solver answers not in by due + %.0f ms: shifted plan sent)\n",
              n_miss, budget_ms);
  std::printf("  engaged ticks w/o setpoint %zu; ticks woken after their deadline %zu\n", gaps, woke_late);
  std::printf("  frames on the bus          %llu, lost (alive-counter gaps) %llu\n",
              static_cast<unsigned long long>(frames), static_cast<unsigned long long>(lost));
  const SolverHeap heap = read_solver_heap(out / "stickslipd.log");
  if (heap.reported)
    std::printf("  solver heap                %llu requests served by the arenas, %llu fell back to the system heap\n",
                static_cast<unsigned long long>(heap.served),
                static_cast<unsigned long long>(heap.fallbacks));
  print_dist("stickslipd loop lateness", late);
  std::printf("%s", histogram(t.col("lateness_us")).c_str());
  print_dist("solve time (in time)", sol);
  std::printf("%s", histogram(solve_active).c_str());
  print_dist("status -> setpoint latency", lt);
  std::printf("%s", histogram(latency).c_str());
  print_dist("plant_sim loop lateness", plate);
  std::printf("  worst stickslipd lateness  %.0f us\n", late.max);

  JsonWriter js;
  js.begin_object().field("duration_s", a.duration).field("controller", a.controller)
      .field("host", describe_host())
      .field("ticks", static_cast<long>(t.rows())).field("active_ticks", static_cast<long>(active))
      .field("fallback_ticks", static_cast<long>(fallback)).field("deadline_misses", n_miss)
      .field("engaged_ticks_without_setpoint", static_cast<long>(gaps))
      .field("ticks_woken_after_deadline", static_cast<long>(woke_late))
      .field("frames", static_cast<long>(frames)).field("lost_frames", static_cast<long>(lost))
      .field("solver_heap_served", static_cast<long>(heap.served))
      .field("solver_heap_fallbacks", static_cast<long>(heap.fallbacks));
  put(js, "lateness", late);
  put(js, "solve_time", sol);
  put(js, "status_to_setpoint", lt);
  put(js, "plant_lateness", plate);
  js.end_object();
  write_file_atomic(out / "soak.json", js.str() + "\n");
  if (!a.json.empty()) write_file_atomic(a.json, js.str() + "\n");
  std::printf("wrote %s/soak.json, telemetry.csv, truth.csv, bus.log\n", out.string().c_str());
  // The setpoint guarantee is checked whatever the machine did.
  if (active == 0) throw std::runtime_error("soak: the controller never became ACTIVE");
  if (gaps > 0)
    throw std::runtime_error("soak: " + std::to_string(gaps) + " engaged ticks sent no setpoint");
  const std::string hp =
      solver_heap_problem(heap, a.controller == "nmpc" || a.controller == "linear-mpc", false);
  if (!hp.empty()) throw std::runtime_error("soak: " + hp);
  if (a.max_misses >= 0 && n_miss > a.max_misses) {
    // plant_sim does no solving: when its own loop runs hundreds of ms late the VM stalled, and
    // the daemon's misses measure the VM, not the daemon. Skip then, saying so.
    if (a.skip_if_stalled_ms > 0 && plate.p999 > a.skip_if_stalled_ms * 1e3) {
      std::printf("soak: skipped: the VM stalled (plant_sim p99.9 lateness %.0f ms > %.0f ms); %ld "
                  "deadline misses (allowed %ld) say nothing about stickslipd\n",
                  plate.p999 / 1e3, a.skip_if_stalled_ms, n_miss, a.max_misses);
      std::fflush(stdout);
      std::exit(77);
    }
    throw std::runtime_error("soak: " + std::to_string(n_miss) + " deadline misses (allowed " +
                             std::to_string(a.max_misses) + ")");
  }
}

void setup(CLI::App& app) {
  auto* sub = app.add_subcommand("soak", "real-time soak on vcan: deadline misses, latency percentiles");
  auto a = std::make_shared<Args>();
  sub->add_option("--duration", a->duration, "seconds of real time")->required();
  sub->add_option("--controller", a->controller, "controller (default nmpc)");
  sub->add_option("--speed", a->speed, "target and start speed [rad/s] (default 7)");
  sub->add_option("--max-misses", a->max_misses, "fail if more deadline misses than this");
  sub->add_flag("--skip-if-loaded", a->skip_if_loaded,
                "exit 77 (skipped) if the 1-minute load average is above 0.75 per CPU");
  sub->add_option("--wait-for-idle", a->wait_for_idle,
                  "with --skip-if-loaded: wait up to this many seconds for the load to fall first");
  sub->add_option("--skip-if-stalled", a->skip_if_stalled_ms,
                  "with --max-misses: exit 77 (skipped) instead of failing on misses if plant_sim's "
                  "p99.9 loop lateness was over this many ms (the VM stalled)");
  sub->add_option("--fifo", a->fifo, "run stickslipd with SCHED_FIFO at this priority (+ mlockall)");
  sub->add_option("--daemon-config", a->daemon_config, "stickslipd config")->check(CLI::ExistingFile);
  sub->add_option("--plant-config", a->plant_config, "plant_sim config")->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "output directory (default out/soak)");
  sub->add_option("--json", a->json, "also write the JSON here");
  sub->add_option("--bin-dir", a->bin_dir, "where stickslipd and plant_sim are");
  sub->callback([a] { run(*a); });
}

}  // namespace
STICKSLIP_COMMAND(setup);
}  // namespace stickslip::cli
