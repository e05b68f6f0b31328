// `stickslip hil SCENARIO...`: hardware-in-the-loop style runs on a real vcan. Brings up vcan0
// (tools/vcan-run: a private network namespace, or the user-mode-linux kernel where the host
// has no CAN), starts plant_sim and stickslipd as separate processes, runs each scenario for
// each controller, collects the candump log, both processes' own bus logs (checked against it)
// and both telemetry files, and writes the same KPI
// table, trace CSVs, JSON and plots as `stickslip eval`. In lockstep (the default) it also runs
// the in-process `eval` of the same scenario and reports how far the bus run is from it.
//
// The harness pieces (processes, CSV, percentiles) are defined here and declared in harness.hpp
// for cmd_soak.cpp and cmd_faults.cpp.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "stickslip/proto/bus_log_check.hpp"
#include "command.hpp"
#include "harness.hpp"
#include "machine.hpp"
#include "plot.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"

namespace fs = std::filesystem;

namespace stickslip::cli::harness {

// The original command line (to re-run this command inside tools/vcan-run).
std::vector<std::string> self_argv() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> v;
  std::string s;
  while (std::getline(in, s, '\0')) v.push_back(s);
  return v;
}

fs::path self_dir() { return fs::read_symlink("/proc/self/exe").parent_path(); }

// stickslipd / plant_sim: --bin-dir, else the build's bin/ next to tools/, else PATH.
std::string find_program(const std::string& name, const std::string& bin_dir) {
  std::vector<fs::path> c;
  if (!bin_dir.empty()) c.push_back(fs::path(bin_dir) / name);
  c.push_back(self_dir() / ".." / "bin" / name);
  c.push_back(self_dir() / name);
  for (const auto& p : c)
    if (fs::exists(p)) return fs::weakly_canonical(p).string();
  return name;
}

bool inside_vcan() {
  const char* e = std::getenv("STICKSLIP_IN_VCAN");
  return e && std::string(e) == "1";
}

// Runs this command again inside tools/vcan-run with STICKSLIP_IN_VCAN=1; returns its status,
// or exits 77 (skipped) when vcan-run says this build cannot run on the vcan available.
int reexec_in_vcan(double timeout_s) {
  std::vector<std::string> argv = self_argv();
  auto quote = [](const std::string& s) {  // one shell word
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
  };
  // The host's CPU goes in too: inside user-mode linux /proc/cpuinfo describes the VM's.
  std::string cmd = "STICKSLIP_IN_VCAN=1 " + std::string(kHostMachineEnv) + "=" + quote(describe_host()) + " ";
  cmd += std::string(STICKSLIP_SOURCE_DIR) + "/tools/vcan-run --timeout " +
         std::to_string(static_cast<long>(timeout_s)) + " --";
  argv[0] = fs::read_symlink("/proc/self/exe").string();
  for (const auto& a : argv) cmd += " " + quote(a);
  const int r = std::system(cmd.c_str());
  const int rc = WIFEXITED(r) ? WEXITSTATUS(r) : 1;
  if (rc == 77) std::exit(77);  // vcan-run said why: no vcan this build can run on (skipped)
  return rc;
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execvp(a[0], a.data());
    _exit(127);
  }
  return pid;
}

// Exit status, or -1 if still running after timeout_s.
int wait_for(pid_t pid, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (r < 0) return -2;
    if (std::chrono::steady_clock::now() >= until) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int terminate(pid_t pid, double grace_s) {
  kill(pid, SIGTERM);
  int r = wait_for(pid, grace_s);
  if (r == -1) {
    kill(pid, SIGKILL);
    r = wait_for(pid, 2.0);
  }
  return r;
}

// Csv (harness.hpp): a CSV with a header row, as columns of doubles (non-numbers -> NaN; text
// columns kept).
const std::vector<double>& Csv::col(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return cols[i];
  throw InputError(name, "column missing");
}
const std::vector<std::string>& Csv::txt(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return text[i];
  throw InputError(name, "column missing");
}
std::size_t Csv::rows() const { return cols.empty() ? 0 : cols[0].size(); }

Csv read_csv(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError(p.string(), "cannot open");
  Csv c;
  std::string line;
  if (!std::getline(in, line)) return c;
  std::stringstream hs(line);
  std::string cell;
  while (std::getline(hs, cell, ',')) c.header.push_back(cell);
  c.cols.resize(c.header.size());
  c.text.resize(c.header.size());
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ls(line);
    std::size_t i = 0;
    while (std::getline(ls, cell, ',') && i < c.header.size()) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      c.cols[i].push_back(end != cell.c_str() ? v : std::nan(""));
      c.text[i].push_back(cell);
      ++i;
    }
    for (; i < c.header.size(); ++i) {
      c.cols[i].push_back(std::nan(""));
      c.text[i].emplace_back();
    }
  }
  return c;
}

double percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double r = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(r);
  const double f = r - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// Frames per id in a candump -L log, and alive-counter gaps (lost frames) per id.
BusLogSummary summarize_bus_log(const fs::path& p) {
  BusLogSummary s;
  std::ifstream in(p);
  std::string line;
  std::map<unsigned, int> last;
  while (std::getline(in, line)) {
    const auto sp = line.rfind(' ');
    const auto hash = line.find('#', sp == std::string::npos ? 0 : sp);
    if (sp == std::string::npos || hash == std::string::npos) continue;
    const unsigned id = static_cast<unsigned>(std::strtoul(line.substr(sp + 1, hash - sp - 1).c_str(), nullptr, 16));
    ++s.frames[id];
    const std::string data = line.substr(hash + 1);
    if (data.size() >= 4) {
      const int ctr = static_cast<int>(std::strtoul(data.substr(2, 2).c_str(), nullptr, 16)) & 0x0F;
      auto it = last.find(id);
      if (it != last.end()) {
        const int d = (ctr - it->second + 16) % 16;
        if (d > 1) s.gaps[id] += static_cast<uint64_t>(d - 1);
      }
      last[id] = ctr;
    }
  }
  return s;
}

SolverHeap read_solver_heap(const fs::path& daemon_log) {
  SolverHeap h;
  std::ifstream in(daemon_log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("solver heap hooked") != std::string::npos) h.hooked = true;
    if (line.find("solver heap: system (no hook)") != std::string::npos) h.unhooked = true;
    unsigned long long served = 0, fallbacks = 0;
    int arenas = 0;
    const auto at = line.find("solver heap: ");
    if (at != std::string::npos &&
        std::sscanf(line.c_str() + at, "solver heap: %llu requests served by %d arenas, %llu fell back",
                    &served, &arenas, &fallbacks) == 3) {
      h.reported = true;
      h.served = served;
      h.arenas = arenas;
      h.fallbacks = fallbacks;
    }
  }
  return h;
}

std::string solver_heap_problem(const SolverHeap& h, bool mpc, bool wrapped) {
  if (h.fallbacks > 0)
    return "solver heap: " + std::to_string(h.fallbacks) + " of " +
           std::to_string(h.served + h.fallbacks) +
           " solver allocations fell back to the system heap (an MPC's arena is too small)";
  if (mpc && h.hooked && !wrapped && (!h.reported || h.served == 0))
    return h.reported ? "solver heap: hooked, but the arenas served no request (a solve ran "
                        "outside its ArenaScope?)"
                      : "solver heap: hooked, but stickslipd reported no arena at exit";
  return {};
}

}  // namespace stickslip::cli::harness

namespace stickslip::cli {
namespace {

using namespace harness;

struct Args {
  std::vector<std::string> scenarios, controllers;
  std::string daemon_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/stickslipd.toml";
  std::string plant_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/plant_sim.toml";
  std::string out = "out/hil", json, bin_dir;
  bool realtime = false, plots = true, compare = true, trace_only = false;
  double tolerance = 0.05;  // rad/s: max |bit speed (HIL) - bit speed (eval)|, lockstep
  double timeout = 1800;
  std::string wrap_daemon;  // e.g. "valgrind --error-exitcode=99": stickslipd runs under it
};

// What the KPI code needs from a scenario file (plant_sim validates the file in full).
eval::ScenarioSpec spec_from_file(const fs::path& file, double slew, std::string& controller) {
  const ConfigDoc doc = ConfigDoc::load(file);
  const ConfigTable root = doc.root();
  eval::ScenarioSpec s;
  s.name = root.string_or("name", file.stem().string());
  s.t_end = root.number("duration");
  s.start_at_rest = root.string_or("start", "steady") == "rest";
  s.r0 = root.number_or("start_speed", 0.0);
  s.r1 = s.r0;
  s.slew = slew;
  s.t_on = -1;
  bool have_target = false;
  for (const ConfigTable& e : root.tables("event")) {
    const double t = e.number("t");
    if (e.has("controller") && controller.empty()) controller = e.string("controller");
    if (e.has("enable") && e.boolean_or("enable", false) && s.t_on < 0) s.t_on = t;
    if (e.has("target")) {
      const double r = e.number("target");
      if (!have_target) {
        s.r0 = s.r1 = r;
        have_target = true;
      } else if (s.t_step < 0 && r != s.r0) {
        s.r1 = r;
        s.t_step = t;
      }
    }
  }
  if (s.t_on < 0) s.t_on = s.t_end;
  return s;
}

// Trace at the control period from the HIL run: truth (plant_sim, per plant step) sampled at
// each controller tick, with the controller's setpoint and estimate (stickslipd telemetry).
eval::Trace hil_trace(const Csv& truth, const Csv& tele, double period, double target0) {
  eval::Trace tr;
  const auto& tt = truth.col("t");
  const auto& bit = truth.col("bit_speed");
  const auto& td = truth.col("top_drive_speed");
  const auto& tq = truth.col("surface_torque");
  const auto& cmd = truth.col("command");
  const auto& tel_t = tele.col("t");
  const auto& tel_sp = tele.col("setpoint");
  const auto& tel_est = tele.col("bit_estimate");
  const auto& tel_tg = tele.col("target");
  std::size_t j = 0;
  for (std::size_t i = 0; i < tt.size(); ++i) {
    const double t = tt[i];
    const double k = t / period;
    if (std::abs(k - std::round(k)) > 1e-6) continue;  // keep the control-period samples
    while (j + 1 < tel_t.size() && tel_t[j + 1] <= t + 1e-9) ++j;
    const bool have = !tel_t.empty() && std::abs(tel_t[j] - t) < 0.5 * period;
    tr.t.push_back(t);
    tr.bit.push_back(bit[i]);
    tr.bit_est.push_back(have ? tel_est[j] : std::nan(""));
    tr.bit_sd.push_back(std::nan(""));
    tr.setpoint.push_back(have && std::isfinite(tel_sp[j]) ? tel_sp[j] : cmd[i]);
    tr.top_speed.push_back(td[i]);
    tr.torque.push_back(tq[i]);
    tr.target.push_back(have && std::isfinite(tel_tg[j]) ? tel_tg[j] : target0);
  }
  return tr;
}

void write_trace(const fs::path& p, const eval::Trace& tr) {
  std::ostringstream o;
  o << "t,bit_speed,bit_speed_est,bit_speed_sd,setpoint,top_drive_speed,surface_torque,target\n";
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    char b[256];
    std::snprintf(b, sizeof b, "%.3f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", tr.t[i], tr.bit[i],
                  tr.bit_est[i], tr.bit_sd[i], tr.setpoint[i], tr.top_speed[i], tr.torque[i],
                  tr.target[i]);
    o << b;
  }
  write_file_atomic(p, o.str());
}

struct RunOut {
  std::string scenario, controller;
  eval::Kpis kpi;
  bool ok = true;
  std::string why;
  double max_diff = -1, rms_diff = -1;  // vs in-process eval (lockstep)
  bool within = true, kpi_within = true;
  std::optional<eval::Kpis> eval_kpi;
  uint64_t misses = 0, setpoints = 0, lost = 0, frames = 0, own_log_frames = 0;
  double lateness_p99_us = 0, latency_p99_us = 0, solve_p99_us = 0;
  SolverHeap heap;
};

RunOut run_one(const Args& a, const fs::path& scenario_file, const std::string& controller_in,
               const fs::path& dir) {
  RunOut r;
  fs::create_directories(dir);
  const std::string& controller = controller_in;
  const std::string daemon = find_program("stickslipd", a.bin_dir);
  const std::string plant = find_program("plant_sim", a.bin_dir);
  const fs::path tele = dir / "telemetry.csv", truth = dir / "truth.csv", bus = dir / "bus.log";
  std::error_code ec;
  fs::remove(tele, ec);
  const pid_t dump = spawn({"candump", "-L", "-r", "8388608", "vcan0"}, bus.string());
  // Each process also logs its own frames (--bus-log), checked against candump's after the run.
  std::vector<std::string> dargv{daemon, "--config", a.daemon_config, "--telemetry", tele.string(),
                                 "--bus-log", (dir / "stickslipd.bus.log").string()};
  std::vector<std::string> pargv{plant, "--config", a.plant_config, "--scenario",
                                 scenario_file.string(), "--csv", truth.string(),
                                 "--bus-log", (dir / "plant_sim.bus.log").string()};
  if (!controller.empty()) pargv.insert(pargv.end(), {"--controller", controller});
  if (!a.wrap_daemon.empty()) {  // split on spaces: a tool and its options, no quoting needed
    std::istringstream w(a.wrap_daemon);
    std::vector<std::string> pre;
    for (std::string tok; w >> tok;) pre.push_back(tok);
    dargv.insert(dargv.begin(), pre.begin(), pre.end());
  }
  if (!a.realtime) {
    dargv.push_back("--lockstep");
    pargv.push_back("--lockstep");
  }
  const pid_t d = spawn(dargv, (dir / "stickslipd.log").string());
  // stickslipd is ready when its telemetry file exists (opened before the loop starts).
  const int start_polls = a.wrap_daemon.empty() ? 600 : 6000;  // 30 s; 300 s under a wrapper
  for (int i = 0; i < start_polls && !fs::exists(tele); ++i) {
    if (wait_for(d, 0.05) != -1) break;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const pid_t p = spawn(pargv, (dir / "plant_sim.log").string());
  const int prc = wait_for(p, a.timeout);
  int drc = wait_for(d, 10.0);
  if (drc == -1) drc = terminate(d, 3.0);
  if (prc == -1) terminate(p, 3.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  terminate(dump, 2.0);
  if (prc != 0) {
    r.ok = false;
    r.why = "plant_sim exited with " + std::to_string(prc) + " (see " + (dir / "plant_sim.log").string() + ")";
  }
  if (drc != 0 && drc != 128 + SIGTERM) {
    r.ok = false;
    r.why += (r.why.empty() ? "" : "; ") + std::string("stickslipd exited with ") +
             std::to_string(drc) + " (see " + (dir / "stickslipd.log").string() + ")";
  }
  return r;
}

void run(const Args& a) {
  if (!a.wrap_daemon.empty() && a.realtime)
    throw InputError("--wrap-daemon", "only in lockstep: under a tool like valgrind no deadline can be kept");
  if (a.trace_only && (a.realtime || !a.compare))
    throw InputError("--trace-only", "needs the lockstep comparison with eval (not --realtime or --no-compare)");
  if (!inside_vcan()) {
    const int rc = reexec_in_vcan(a.timeout + 120);
    if (rc != 0) throw std::runtime_error("hil run failed inside tools/vcan-run (status " + std::to_string(rc) + ")");
    return;
  }
  // Inside: vcan0 is up.
  const ConfigDoc ddoc = ConfigDoc::load(a.daemon_config);
  const fs::path dcfg(a.daemon_config);
  auto rel = [&](const std::string& p) {
    fs::path q(p);
    return q.is_absolute() ? q : dcfg.parent_path() / q;
  };
  const fs::path well = rel(ddoc.root().string("well"));
  fs::path art_path = rel(ddoc.root().string("artifact"));
  if (fs::is_directory(art_path)) art_path /= model::kArtifactFileName;
  const fs::path ctl_path = rel(ddoc.root().string("controllers"));
  const ConfigDoc wdoc = ConfigDoc::load(well);
  const plant::Model pm = plant::load_model(wdoc.root());
  const plant::SimOptions so = plant::load_sim_options(wdoc.root());
  control::ControllerSettings cs = control::load_controller_settings(ctl_path);
  // stickslipd --lockstep lifts the MPCs' wall-clock budget (no solve is cut short); the
  // in-process eval it is compared with does the same, so neither side depends on how busy the
  // machine was and the two differ only by what the bus does (quantisation, bumpless start).
  if (!a.realtime) cs.nmpc.max_time = cs.linear_mpc.max_time = 5.0;
  const model::Artifact art = model::load_artifact(art_path, model::config_hash(pm));
  control::InternalModels im{&art.nonlinear, &art.linear};

  const fs::path out = a.out;
  fs::create_directories(out / "traces");
  JsonWriter js;
  js.begin_object().field("mode", a.realtime ? "realtime" : "lockstep");
  js.field("host", describe_host());
  std::printf("hil: host %s\n", describe_host().c_str());
  js.field("daemon_config", a.daemon_config).field("plant_config", a.plant_config);
  js.field("tolerance_rad_s", a.tolerance);
  js.key("runs").begin_array();
  std::printf("%-14s %-11s %8s %7s %6s %7s %5s %7s %9s %9s %6s %s\n", "scenario", "controller",
              "settle_s", "sse_%", "SSI", "over_%", "viol", "misses", "late99_us", "solve99_us",
              "gaps", a.realtime ? "" : "max|dw| vs eval");
  std::ostringstream csv;
  csv << "scenario,controller,settle_s,sse_percent,ssi,overshoot_percent,violations,misses,"
         "lateness_p99_us,solve_p99_us,latency_p99_us,frames_logged,log_gaps,max_diff_vs_eval,"
         "rms_diff_vs_eval,eval_settle_s,eval_ssi\n";
  bool all_ok = true;
  for (const auto& sf : a.scenarios) {
    std::vector<std::string> ctls = a.controllers;
    std::string scen_ctl;
    eval::ScenarioSpec spec = spec_from_file(sf, pm.drive.slew_limit, scen_ctl);
    if (ctls.empty()) ctls.push_back(scen_ctl.empty() ? "nmpc" : scen_ctl);
    for (const auto& c : ctls) {
      const fs::path dir = out / "runs" / (fs::path(sf).stem().string() + "_" + c);
      std::fprintf(stderr, "hil: %s with %s ...\n", spec.name.c_str(), c.c_str());
      RunOut r = run_one(a, sf, c, dir);
      r.scenario = spec.name;
      r.controller = c;
      eval::Trace tr;
      if (r.ok) {
        try {
          const Csv truth = read_csv(dir / "truth.csv");
          const Csv tele = read_csv(dir / "telemetry.csv");
          tr = hil_trace(truth, tele, cs.period, spec.r0);
          r.kpi = eval::compute_kpis(spec, tr);
          // Setpoint invariant over the run (sent setpoints only).
          const auto& sp = tele.col("setpoint");
          const auto& sent = tele.col("sent");
          double prev = std::nan("");
          for (std::size_t i = 0; i < sp.size(); ++i) {
            if (sent[i] != 1) {
              prev = std::nan("");
              continue;
            }
            ++r.setpoints;
            const double tol = 1.5e-3;
            if (!(sp[i] >= -tol && sp[i] <= cs.omega_max + tol) ||
                (std::isfinite(prev) && std::abs(sp[i] - prev) > spec.slew * cs.period + tol))
              ++r.kpi.violations;
            prev = sp[i];
          }
          const auto& miss = tele.col("misses");
          r.misses = miss.empty() ? 0 : static_cast<uint64_t>(miss.back());
          r.lateness_p99_us = percentile(tele.col("lateness_us"), 99);
          r.solve_p99_us = percentile(tele.col("solve_us"), 99);
          r.latency_p99_us = percentile(tele.col("latency_us"), 99);
          const BusLogSummary bl = summarize_bus_log(dir / "bus.log");
          for (auto& [id, n] : bl.frames) r.frames += n;
          for (auto& [id, n] : bl.gaps) r.lost += n;
          for (const char* who : {"stickslipd", "plant_sim"}) {
            const proto::BusLogCheck bc = proto::check_bus_log(dir / (std::string(who) + ".bus.log"), dir / "bus.log");
            if (!bc.error.empty() || bc.decode_failures > 0 || bc.frames == 0) {
              r.ok = false;
              r.why = std::string(who) + " --bus-log: " +
                      (bc.error.empty() ? std::to_string(bc.decode_failures) + " of " +
                                              std::to_string(bc.frames) + " frames do not decode"
                                        : bc.error);
              break;
            }
            r.own_log_frames += bc.frames;
          }
          write_trace(out / "traces" / (fs::path(sf).stem().string() + "_" + c + ".csv"), tr);
          // The control path's allocation: NLopt's work arrays must come from the arenas.
          r.heap = read_solver_heap(dir / "stickslipd.log");
          const std::string hp = solver_heap_problem(r.heap, c == "nmpc" || c == "linear-mpc",
                                                     !a.wrap_daemon.empty());
          if (r.ok && !hp.empty()) {
            r.ok = false;
            r.why = hp + " (see " + (dir / "stickslipd.log").string() + ")";
          }
        } catch (const std::exception& e) {
          r.ok = false;
          r.why = e.what();
        }
      }
      if (r.ok && !a.realtime && a.compare) {
        auto factory = [&](const control::Limits& lim) {
          return control::make_controller(c, cs, pm, im, lim);
        };
        const eval::RunResult ev = eval::run_scenario(pm, so, spec, factory, cs.omega_max);
        r.eval_kpi = ev.kpi;
        write_trace(out / "traces" / (fs::path(sf).stem().string() + "_" + c + "_eval.csv"), ev.trace);
        double mx = 0, ss = 0;
        std::size_t n = 0;
        for (std::size_t i = 0; i < std::min(tr.t.size(), ev.trace.t.size()); ++i) {
          if (std::abs(tr.t[i] - ev.trace.t[i]) > 1e-6) continue;
          const double d = tr.bit[i] - ev.trace.bit[i];
          mx = std::max(mx, std::abs(d));
          ss += d * d;
          ++n;
        }
        r.max_diff = n ? mx : -1;
        r.rms_diff = n ? std::sqrt(ss / static_cast<double>(n)) : -1;
        // The stated tolerance: the trace within --tolerance; or, unless --trace-only, for runs
        // where the bus's quantisation grows along the run (a stick-slip cycle amplifies any
        // difference), the KPIs: settle within 0.25 s (or both never), SSI within 0.05,
        // steady-state error within 1 percentage point.
        const eval::Kpis& e = ev.kpi;
        const bool settle_ok = (e.settle < 0 && r.kpi.settle < 0) ||
                               (e.settle >= 0 && r.kpi.settle >= 0 && std::abs(e.settle - r.kpi.settle) <= 0.25);
        r.kpi_within = settle_ok && std::abs(e.ssi - r.kpi.ssi) <= 0.05 &&
                       std::abs(e.sse_percent - r.kpi.sse_percent) <= 1.0;
        r.within = (n > 0 && mx <= a.tolerance) || (r.kpi_within && !a.trace_only);
      }
      const auto& k = r.kpi;
      char over[16], diff[48];
      std::snprintf(over, sizeof over, k.overshoot_percent < 0 ? "-" : "%.1f", k.overshoot_percent);
      if (r.max_diff >= 0)
        std::snprintf(diff, sizeof diff, "%.4f %s", r.max_diff,
                      r.max_diff <= a.tolerance ? "trace ok" : (r.within ? "KPIs ok" : "OUT (!)"));
      else
        diff[0] = 0;
      if (!r.ok) {
        std::printf("%-14s %-11s FAILED: %s\n", r.scenario.c_str(), c.c_str(), r.why.c_str());
        all_ok = false;
      } else {
        std::printf("%-14s %-11s %8.2f %7.2f %6.3f %7s %5ld %7llu %9.0f %9.0f %6llu %s\n",
                    r.scenario.c_str(), c.c_str(), k.settle, k.sse_percent, k.ssi, over,
                    k.violations, static_cast<unsigned long long>(r.misses), r.lateness_p99_us,
                    r.solve_p99_us, static_cast<unsigned long long>(r.lost), diff);
        if (k.violations > 0 || (!a.realtime && a.compare && !r.within)) all_ok = false;
      }
      std::fflush(stdout);
      char line[512];
      std::snprintf(line, sizeof line,
                    "%s,%s,%.4f,%.4f,%.4f,%.3f,%ld,%llu,%.1f,%.1f,%.1f,%llu,%llu,%.5f,%.5f,%.4f,%.4f\n",
                    r.scenario.c_str(), c.c_str(), k.settle, k.sse_percent, k.ssi,
                    k.overshoot_percent, k.violations, static_cast<unsigned long long>(r.misses),
                    r.lateness_p99_us, r.solve_p99_us, r.latency_p99_us,
                    static_cast<unsigned long long>(r.frames),
                    static_cast<unsigned long long>(r.lost), r.max_diff, r.rms_diff,
                    r.eval_kpi ? r.eval_kpi->settle : std::nan(""),
                    r.eval_kpi ? r.eval_kpi->ssi : std::nan(""));
      csv << line;
      js.begin_object()
          .field("scenario", r.scenario)
          .field("controller", c)
          .field("ok", r.ok)
          .field("error", r.why)
          .field("settle_s", k.settle)
          .field("sse_percent", k.sse_percent)
          .field("ssi", k.ssi)
          .field("overshoot_percent", k.overshoot_percent)
          .field("violations", k.violations)
          .field("max_torque", k.max_torque)
          .field("deadline_misses", static_cast<long>(r.misses))
          .field("setpoints", static_cast<long>(r.setpoints))
          .field("lateness_p99_us", r.lateness_p99_us)
          .field("solve_p99_us", r.solve_p99_us)
          .field("status_to_setpoint_p99_us", r.latency_p99_us)
          .field("frames_logged", static_cast<long>(r.frames))
          .field("log_counter_gaps", static_cast<long>(r.lost))
          .field("process_log_frames", static_cast<long>(r.own_log_frames))
          .field("max_bit_speed_diff_vs_eval", r.max_diff)
          .field("rms_bit_speed_diff_vs_eval", r.rms_diff)
          .field("within_tolerance", r.within)
          .field("kpis_within_tolerance", r.kpi_within)
          .field("solver_heap_hooked", r.heap.hooked)
          .field("solver_heap_served", static_cast<long>(r.heap.served))
          .field("solver_heap_fallbacks", static_cast<long>(r.heap.fallbacks));
      if (r.eval_kpi)
        js.field("eval_settle_s", r.eval_kpi->settle).field("eval_ssi", r.eval_kpi->ssi)
            .field("eval_sse_percent", r.eval_kpi->sse_percent);
      js.end_object();
    }
  }
  js.end_array().end_object();
  write_file_atomic(out / "summary.csv", csv.str());
  write_file_atomic(out / "summary.json", js.str() + "\n");
  if (!a.json.empty()) write_file_atomic(a.json, js.str() + "\n");
  if (a.plots) {
    // One figure per scenario: bit speed and setpoint of every controller (HIL).
    for (const auto& sf : a.scenarios) {
      const std::string stem = fs::path(sf).stem().string();
      std::string files, labels;
      for (const auto& tf : fs::directory_iterator(out / "traces")) {
        const std::string n = tf.path().filename().string();
        if (n.rfind(stem + "_", 0) != 0 || n.find("_eval") != std::string::npos) continue;
        files += (files.empty() ? "" : ",") + tf.path().string();
        labels += " --label " + shell_quote(n.substr(stem.size() + 1, n.size() - stem.size() - 5));
      }
      if (files.empty()) continue;
      run_plot_script("plot_timeseries.py",
                      shell_quote(files) + " " + shell_quote((out / (stem + ".png")).string()) +
                          " --title " + shell_quote("HIL " + stem) +
                          " --panel 'bit_speed:rad/s' --panel 'setpoint:rad/s'" + labels);
    }
  }
  std::printf("wrote %s/summary.csv, summary.json, traces/, runs/ (bus.log, <process>.bus.log, telemetry.csv, truth.csv)\n",
              out.string().c_str());
  if (!all_ok) throw std::runtime_error("hil: a run failed, broke the setpoint invariant or left the tolerance");
}

void setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "hil", "HIL runs on vcan: plant_sim and stickslipd as processes, KPIs as `eval`");
  auto a = std::make_shared<Args>();
  sub->add_option("SCENARIO", a->scenarios, "scenario files (config/scenarios/*.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--controller", a->controllers,
                  "controller(s) to run (default: the scenario's); repeat or comma-separate")
      ->delimiter(',');
  sub->add_option("--daemon-config", a->daemon_config, "stickslipd config")->check(CLI::ExistingFile);
  sub->add_option("--plant-config", a->plant_config, "plant_sim config")->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "output directory (default out/hil)");
  sub->add_option("--json", a->json, "also write the JSON summary here");
  sub->add_option("--bin-dir", a->bin_dir, "where stickslipd and plant_sim are (default: the build's bin/)");
  sub->add_flag("--realtime", a->realtime, "real time instead of lockstep (no eval comparison)");
  sub->add_option("--tolerance", a->tolerance,
                  "lockstep: max |bit speed HIL - eval| allowed [rad/s] (default 0.05)");
  sub->add_flag("--trace-only", a->trace_only,
                "lockstep: fail unless the bit-speed trace is within --tolerance (no KPI fallback)");
  sub->add_flag("!--no-plots", a->plots, "skip the PNG plots");
  sub->add_flag("!--no-compare", a->compare, "skip the in-process eval comparison");
  sub->add_option("--timeout", a->timeout, "per run [s]");
  sub->add_option("--wrap-daemon", a->wrap_daemon,
                  "run stickslipd under this command, e.g. \"valgrind --error-exitcode=99\" (lockstep only: no deadlines)");
  sub->footer(
      "Examples:\n"
      "  stickslip hil config/scenarios/cure.toml --controller nmpc,softspeed --out out/hil\n"
      "  stickslip hil config/scenarios/step-7-10.toml --controller nmpc --trace-only "
      "--tolerance 0.01\n"
      "  stickslip hil config/scenarios/step-10-15.toml --realtime --controller nmpc");
  sub->callback([a] { run(*a); });
}

}  // namespace
STICKSLIP_COMMAND(setup);
}  // namespace stickslip::cli
