// stickslipd: the stick-slip controller daemon. Reads TopDriveStatus and DrillerCommand frames,
// runs the configured controller at a fixed rate under the deadline watchdog, writes
// SpeedSetpoint and ControllerStatus frames. docs/daemon.md describes running it.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/runtime/solve_arena.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/controllers.hpp"
#include "stickslip/daemon/core.hpp"
#include "stickslip/daemon/fault_injection.hpp"
#include "stickslip/daemon/supervisor/phase_lock.hpp"
#include "stickslip/daemon/telemetry.hpp"
#include "stickslip/daemon/model_bank.hpp"
#include "stickslip/daemon/well_inputs.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/proto/bus_log.hpp"
#include "stickslip/proto/can_socket.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/proto/controller_names.hpp"
#include "stickslip/proto/lockstep.hpp"
#include "stickslip/runtime/clock.hpp"
#include "stickslip/runtime/fixed_rate.hpp"
#include "stickslip/runtime/histogram.hpp"
#include "stickslip/runtime/notify.hpp"
#include "stickslip/runtime/realtime.hpp"

namespace fs = std::filesystem;
using namespace stickslip;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Args {
  std::string config, interface_name, telemetry, state_dir, log_dir, inject, summary;
  std::string well, artifact, controllers;  // the well, its artifact, a controllers override
  std::string controller, baseline;         // override the default law and the guard's baseline
  std::string bus_log;  // --bus-log: candump-format log of this process's frames
  bool lockstep = false;
  double duration = 0, lockstep_timeout = 2.0;
  double loop_delay_ms = -1;     // < 0: the controllers' [controller] delay
  bool no_delay_compensation = false;
  int fifo = -1, cpu = -2;
  bool lock_memory = false;
  bool no_model = false;  // --no-model: a well commissioning refused, the laws only
};

// CanSocket as the tick's Bus. In lockstep, frames are read ahead until a TopDriveStatus (the
// tick trigger) and buffered, so the tick sees exactly what arrived up to it.
class SocketBus final : public daemon::Bus {
 public:
  explicit SocketBus(proto::CanSocket& s) : s_(s) {}
  bool recv(can_frame& f) noexcept override {
    if (head_ < n_) {
      f = buf_[head_++];
      return true;
    }
    return read_one(f);
  }
  void send(const can_frame& f) noexcept override {
    s_.send(f);
    if ((f.can_id & CAN_SFF_MASK) == proto::SpeedSetpoint::kId && last_status_rt_ > 0)
      latency_ = runtime::realtime_ns() - last_status_rt_;
  }
  void flush() noexcept override { s_.flush(); }
  int64_t setpoint_latency_ns() const noexcept override { return latency_; }
  int64_t status_age_ns() const noexcept override {
    return realtime_ && last_status_rt_ > 0 ? runtime::realtime_ns() - last_status_rt_ : 0;
  }
  void set_realtime(bool rt) noexcept { realtime_ = rt; }
  // The newest TopDriveStatus's arrival (SO_TIMESTAMP, CLOCK_REALTIME; 0: none yet) and the
  // plant's measured status interval: what the phase lock needs.
  int64_t last_status_rt() const noexcept { return last_status_rt_; }
  int64_t status_interval_ns() const noexcept { return interval_.interval_ns(); }
  // Lockstep: buffer frames until the PlantHeartbeat that closes a period, or timeout_ms.
  bool read_until_status(int timeout_ms) {
    head_ = n_ = 0;
    const int64_t until = runtime::now_ns() + int64_t{timeout_ms} * runtime::kNsPerMs;
    for (;;) {
      can_frame f;
      while (n_ < buf_.size() && read_one(f)) {
        buf_[n_++] = f;
        if (proto::lockstep::closes_period(f)) return true;  // proto/lockstep.hpp
      }
      if (n_ == buf_.size()) return true;
      const int64_t left = until - runtime::now_ns();
      if (left <= 0 || g_stop) return false;
      s_.wait(static_cast<int>(std::min<int64_t>(left / runtime::kNsPerMs + 1, 20)));
    }
  }

 private:
  bool read_one(can_frame& f) noexcept {
    proto::RxFrame rx;
    // An errno-level failure (counted by the socket) is reported once, ahead of frames still
    // queued: ENETDOWN when the link goes down. Read on once, so those frames are not left for
    // the next tick (measured by `stickslip faults`: 20 ms later fault detection otherwise).
    bool retried = false;
    for (;;) {
      const proto::IoResult r = s_.recv(rx);
      if (r == proto::IoResult::Ok) break;
      if (r == proto::IoResult::ErrorFrame) continue;
      if (r == proto::IoResult::Error && !retried) {
        retried = true;
        continue;
      }
      return false;
    }
    f = rx.frame;
    if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG | CAN_SFF_MASK)) == proto::TopDriveStatus::kId) {
      last_status_rt_ = static_cast<int64_t>(rx.timestamp_ns);
      interval_.on_arrival(last_status_rt_);
    }
    return true;
  }
  proto::CanSocket& s_;
  std::array<can_frame, 256> buf_{};
  std::size_t head_ = 0, n_ = 0;
  int64_t last_status_rt_ = 0, latency_ = 0;
  bool realtime_ = false;
  daemon::supervisor::IntervalEstimate interval_;
};

// A lockstep tick's deadline and, in lockstep, the MPCs' solve budget [s]: generous, so that no
// solve is cut short and the run is deterministic.
constexpr double kLockstepSolveSeconds = 5.0;

// What stickslipd runs on: its config (with the command line's overrides), the well's plant
// model and the artifact commissioned for it.
struct Setup {
  daemon::DaemonConfig cfg;
  plant::Model model;
  daemon::LoadedModels models;  // the artifact, or the members of a model bank over depth
};

daemon::WellInputs well_inputs(const Args& a) { return {a.well, a.artifact, a.controllers, a.no_model}; }

daemon::DaemonConfig load_config(const Args& a) {
  daemon::DaemonConfig cfg = daemon::load_daemon_config(a.config, well_inputs(a));
  if (!a.controller.empty()) {
    cfg.controller = proto::controller_kind(a.controller);
    cfg.controller_from = "--controller";
    if (a.no_model && daemon::needs_model(cfg.controller))
      throw InputError("--controller", a.controller + " needs the well's reduced model, and --no-model runs without one");
  }
  if (!a.baseline.empty()) {
    cfg.baseline = proto::controller_kind(a.baseline);
    cfg.baseline_from = "--baseline";
  }
  daemon::apply_no_model(cfg);
  if (!a.interface_name.empty()) cfg.interface_name = a.interface_name;
  if (a.fifo >= 0) cfg.rt.fifo_priority = a.fifo;
  if (a.cpu >= -1) cfg.rt.cpu = a.cpu;
  if (a.lock_memory) cfg.rt.lock_memory = true;
  if (!a.telemetry.empty()) cfg.telemetry = a.telemetry;
  else if (!a.log_dir.empty() && cfg.telemetry.empty()) cfg.telemetry = fs::path(a.log_dir) / "telemetry.csv";
  // Lockstep is there to compare the bus path with `stickslip eval` sample by sample, and its
  // ticks have no deadline (5 s below). The MPCs' own wall-clock budget (max_time) would still
  // cut a solve short whenever the VM runs slowly (a 12-16 run inside user-mode linux: the 7->10
  // step's first solve took 7 ms against 4, the HIL trace lagged eval's by a tick, up to
  // 0.19 rad/s), so in lockstep it is lifted to that deadline too; max_eval bounds every solve.
  if (a.lockstep) cfg.settings.nmpc.max_time = cfg.settings.linear_mpc.max_time = kLockstepSolveSeconds;
  if (a.loop_delay_ms >= 0) {
    if (a.loop_delay_ms > 1000) throw InputError("--loop-delay", "is " + std::to_string(a.loop_delay_ms) + " ms; at most 1000");
    cfg.settings.delay = 1e-3 * a.loop_delay_ms;
  }
  if (a.no_delay_compensation) {
    cfg.settings.delay = 0;
    cfg.delay_compensation = false;
  }
  if (a.lockstep) cfg.drive_latency = 0;  // the plant waits for the tick: nothing in flight
  return cfg;
}

// The artifact first: a missing or stale one is refused naming the command that makes it,
// before anything derived from it.
Setup load(const Args& a) {
  const daemon::WellInputs w = well_inputs(a);
  const ConfigDoc wdoc = ConfigDoc::load(w.well);
  const plant::WellConfig wc = plant::load_well_config(wdoc.root());
  Setup s;
  s.model = plant::build_model(wc);
  if (a.no_model) {
    s.cfg = load_config(a);
    return s;
  }
  model::Artifact own = daemon::load_well_artifact(w, s.model);
  s.cfg = load_config(a);
  try {
    s.models = daemon::load_models(s.cfg, s.model, std::move(own), plant::well_at_depth(wc).get());
  } catch (const InputError& e) {
    if (s.cfg.bank.empty()) throw;
    throw InputError(s.cfg.bank.string(), std::string(e.what()) + " (the model bank over depth of " +
                                              w.well.string() + "; run `stickslip commission " +
                                              w.well.string() + " --depths ... --out " +
                                              s.cfg.bank.string() + "`)");
  }
  return s;
}

// Real-time settings in two steps. First, before any thread exists: memory locked and
// SCHED_FIFO one level *below* the control thread, unpinned; the solver worker (created with
// the core) inherits that, so at its deadline the control thread preempts a solve that runs
// on (same-priority FIFO threads would not preempt each other on one CPU). Second, after
// the core: the control thread's own priority and CPU. Helper threads drop back to normal
// scheduling and all CPUs.
runtime::RealtimeReport apply_worker_realtime(const daemon::DaemonConfig& cfg) {
  runtime::RealtimeOptions worker_rt = cfg.rt;
  worker_rt.cpu = -1;
  worker_rt.fifo_priority = cfg.rt.fifo_priority > 1 ? cfg.rt.fifo_priority - 1 : 0;
  return runtime::apply_realtime(worker_rt);
}

void apply_control_realtime(const daemon::DaemonConfig& cfg, runtime::RealtimeReport& rr) {
  runtime::RealtimeOptions control_rt = cfg.rt;
  control_rt.lock_memory = false;  // done by apply_worker_realtime
  const runtime::RealtimeReport r2 = runtime::apply_realtime(control_rt);
  rr.fifo = r2.fifo;
  rr.pinned = r2.pinned;
  rr.warnings.insert(rr.warnings.end(), r2.warnings.begin(), r2.warnings.end());
  for (const auto& w : rr.warnings) std::fprintf(stderr, "stickslipd: warning: %s\n", w.c_str());
}

void print_banner(const Setup& s, const runtime::RealtimeReport& rr, bool lockstep) {
  const daemon::DaemonConfig& cfg = s.cfg;
  std::fprintf(stderr,
               "stickslipd: %s on %s, %.0f Hz, budget %.1f ms, controller %s, %s%s%s%s%s\n",
               s.model.name.c_str(), cfg.interface_name.c_str(), 1.0 / cfg.period(), 1e3 * cfg.budget,
               proto::controller_name(cfg.controller), lockstep ? "lockstep (solves not cut short)" : "real time",
               rr.fifo ? ", SCHED_FIFO" : "", rr.locked ? ", memory locked" : "",
               rr.pinned ? ", pinned" : "",
               heap::hooked() ? ", solver heap hooked" : ", solver heap: system (no hook)");
  // What was derived for the well, and from which file (docs/daemon.md "Bring up a well").
  if (s.models.artifacts.empty())
    std::fprintf(stderr, "stickslipd: well %s, no model (--no-model): the laws only, no NMPC or linear MPC\n",
                 cfg.well.c_str());
  else
    std::fprintf(stderr, "stickslipd: well %s, artifact %s (config hash %s)\n", cfg.well.c_str(),
                 cfg.artifact.c_str(),
                 s.models.artifacts[static_cast<size_t>(s.models.models.own)].config_hash.c_str());
  std::fprintf(stderr, "stickslipd: controllers %s: %s\n", cfg.controllers.c_str(), cfg.controllers_why.c_str());
  std::fprintf(stderr, "stickslipd: default controller %s (%s); speed guard's baseline %s (%s)\n",
               proto::controller_name(cfg.controller), cfg.controller_from.c_str(),
               proto::controller_name(cfg.baseline), cfg.baseline_from.c_str());
  const daemon::BankModels& b = s.models.models;
  if (b.size() > 1)
    std::fprintf(stderr, "stickslipd: model bank: %d members, %.0f..%.0f m, starting at %.0f m%s\n",
                 b.size(), b.depths.front(), b.depths.back(), b.depths[static_cast<size_t>(b.own)],
                 cfg.mismatch_fallback ? "; impedance law on model mismatch" : "");
  const daemon::supervisor::SpeedGuardConfig& g = cfg.guard;
  std::fprintf(stderr,
               "stickslipd: speed guard: at targets >= %g rad/s, top drive below %g x target or above "
               "target + max(%g rad/s, %g x target) for more than %g s -> %s\n",
               g.min_target, g.low_fraction, g.high_margin, g.high_fraction, g.hold,
               proto::controller_name(cfg.baseline));
  if (!cfg.delay_compensation)
    std::fprintf(stderr, "stickslipd: loop delay: not compensated\n");
  else
    std::fprintf(stderr, "stickslipd: loop delay: %g ms configured%s\n", 1e3 * cfg.settings.delay,
                 lockstep ? "" : (" + the status frame's age + drive latency " +
                                  std::to_string(1e3 * cfg.drive_latency).substr(0, 5) + " ms, measured each tick").c_str());
}

// Ticks on the clock until stopped (or --duration), phase-locked to the plant's status frames.
template <class Core>
void realtime_loop(Core& core, SocketBus& bus, const Args& a, const daemon::DaemonConfig& cfg,
                   runtime::HealthNotifier& notifier, runtime::LatencyHistogram& late,
                   daemon::supervisor::PhaseLock& phase) {
  const int64_t period = static_cast<int64_t>(1e9 * cfg.period());
  const int64_t budget = static_cast<int64_t>(1e9 * cfg.budget);
  runtime::FixedRateLoop loop(period);
  const int64_t end = a.duration > 0 ? runtime::now_ns() + static_cast<int64_t>(a.duration * 1e9) : 0;
  while (!g_stop && (end == 0 || runtime::now_ns() < end)) {
    const runtime::Tick t = loop.wait_next();
    const int64_t woke_rt = runtime::realtime_ns();  // the status timestamps' clock
    late.record(t.lateness_ns);
    // The solve's budget runs from the wake-up: a tick that woke 19 ms late with a deadline of
    // its due time + budget had its solve stopped at the first clock check (4 evaluations), a
    // poor move counted as no miss (docs/daemon.md "Real-time HIL").
    core.tick(t.due_ns, t.due_ns + std::max<int64_t>(0, t.lateness_ns) + budget, t.lateness_ns);
    if (core.healthy() && t.skipped == 0) notifier.healthy_tick(runtime::now_ns());
    if (cfg.phase_lock && bus.last_status_rt() > 0) {
      // The phase is measured at the due time (in the status frames' clock): a late wake-up
      // is not a phase error. Ticks that woke later than the margin cannot tell, and move
      // nothing.
      if (t.skipped > 0 || t.lateness_ns > cfg.phase.margin_ns) phase.skip();
      else loop.shift(phase.update(woke_rt - t.lateness_ns - bus.last_status_rt(), bus.status_interval_ns()));
    }
  }
}

// Ticks on each period plant_sim --lockstep closes, on simulated time, until the plant stops.
template <class Core>
void lockstep_loop(Core& core, SocketBus& bus, const Args& a, int64_t period,
                   runtime::HealthNotifier& notifier) {
  int64_t k = 0;
  while (!g_stop) {
    if (!bus.read_until_status(static_cast<int>(a.lockstep_timeout * 1e3))) {
      if (k > 0) break;  // the plant finished (or died): end of the run
      continue;
    }
    const int64_t now = k * period;
    core.tick(now, runtime::now_ns() + static_cast<int64_t>(kLockstepSolveSeconds * 1e9), 0);
    notifier.healthy_tick(runtime::now_ns());
    ++k;
    if (a.duration > 0 && static_cast<double>(now) / 1e9 >= a.duration) break;
  }
}

void report(daemon::CoreBase& core, proto::CanSocket& sock, const proto::BusLog* bus_log,
            const runtime::LatencyHistogram& late, const daemon::supervisor::PhaseLock& phase,
            const daemon::DaemonConfig& cfg, bool lockstep) {
  const daemon::CoreStats& st = core.stats();
  std::fprintf(stderr,
               "stickslipd: %llu ticks, %llu setpoints, %llu deadline misses, %llu busy, "
               "%llu solver failures, %llu fallback ticks, %llu transitions, %llu speed-guard trips; bus %s\n",
               static_cast<unsigned long long>(st.ticks),
               static_cast<unsigned long long>(st.setpoints_sent),
               static_cast<unsigned long long>(st.misses), static_cast<unsigned long long>(st.busy),
               static_cast<unsigned long long>(st.solver_failures),
               static_cast<unsigned long long>(st.fallback_ticks),
               static_cast<unsigned long long>(st.transitions),
               static_cast<unsigned long long>(st.guard_trips),
               proto::describe(core.bus_stats()).c_str());
  // The socket's own counters: frames written, ENOBUFS retries, drops, errno-level failures
  // (e.g. ENETDOWN while the interface is down).
  std::fprintf(stderr, "stickslipd: socket %s\n", proto::describe(sock.stats()).c_str());
  if (bus_log) std::fprintf(stderr, "stickslipd: %s\n", bus_log->summary().c_str());
  // NLopt's per-solve work arrays: served from the MPCs' arenas, or (arena too small, or malloc
  // replaced by a tool such as valgrind) from the system heap.
  const heap::Totals ht = heap::totals();
  if (ht.arenas > 0)
    std::fprintf(stderr,
                 "stickslipd: solver heap: %llu requests served by %d arenas, %llu fell back to "
                 "the system heap\n",
                 static_cast<unsigned long long>(ht.served), ht.arenas,
                 static_cast<unsigned long long>(ht.fallbacks));
  if (late.count() > 0)
    std::fprintf(stderr, "stickslipd: lateness p50 %.0f us, p99 %.0f us, max %.0f us\n",
                 static_cast<double>(late.percentile(50)) / 1e3,
                 static_cast<double>(late.percentile(99)) / 1e3,
                 static_cast<double>(late.max()) / 1e3);
  if (!lockstep && cfg.phase_lock)
    std::fprintf(stderr,
                 "stickslipd: phase lock (margin %.1f ms): %llu ticks within %.1f ms of it, %llu "
                 "without a usable status, last error %.0f us\n",
                 static_cast<double>(cfg.phase.margin_ns) / 1e6,
                 static_cast<unsigned long long>(phase.locked_ticks()),
                 static_cast<double>(cfg.phase.max_step_ns) / 1e6,
                 static_cast<unsigned long long>(phase.unlocked_ticks()),
                 static_cast<double>(phase.last_error_ns()) / 1e3);
}

// Opens the bus, builds the tick around `solver` (the deadline worker runs that concrete type),
// runs the loop, reports.
template <class Solver>
int serve(const Args& a, const Setup& s, daemon::ControllerSet& ctl,
          std::shared_ptr<Solver> solver, runtime::RealtimeReport rr) {
  const daemon::DaemonConfig& cfg = s.cfg;
  proto::CanSocket sock;
  if (std::string e = sock.open(cfg.interface_name, proto::rx::kStickslipd); !e.empty())
    throw InputError(cfg.interface_name, e);
  std::unique_ptr<proto::BusLog> bus_log;
  if (!a.bus_log.empty()) bus_log = std::make_unique<proto::BusLog>(sock, a.bus_log);
  SocketBus bus(sock);
  bus.set_realtime(!a.lockstep);
  daemon::Core<Solver> core(cfg, s.model.drive.inertia, bus, ctl.laws(), ctl.fallback(),
                            std::move(solver), s.models.models);
  apply_control_realtime(cfg, rr);

  daemon::TelemetryWriter tw(core, cfg.telemetry.string(), !a.lockstep);
  const int64_t period = static_cast<int64_t>(1e9 * cfg.period());
  runtime::HealthNotifier notifier(3 * period + 50 * runtime::kNsPerMs);
  print_banner(s, rr, a.lockstep);
  tw.start();
  notifier.start();

  runtime::LatencyHistogram late;
  daemon::supervisor::PhaseLockConfig plc = cfg.phase;
  plc.period_ns = period;
  daemon::supervisor::PhaseLock phase(plc);
  if (!a.lockstep) realtime_loop(core, bus, a, cfg, notifier, late, phase);
  else lockstep_loop(core, bus, a, period, notifier);
  notifier.stop();
  tw.stop();
  report(core, sock, bus_log.get(), late, phase, cfg, a.lockstep);
  return 0;
}

int run(const Args& a) {
  const Setup s = load(a);
  const runtime::RealtimeReport rr = apply_worker_realtime(s.cfg);
  daemon::ControllerSet ctl(s.cfg, s.model, s.models.artifacts, s.models.models.own);
  const daemon::FaultSpec fault = daemon::parse_solver_fault(a.inject);
  if (fault.fault == daemon::SolverFault::None) return serve(a, s, ctl, ctl.solver(), rr);
  // Tests only: the same solver, wrapped so that it misbehaves from fault.at on.
  return serve(a, s, ctl,
               std::make_shared<daemon::FaultInjectingSolver>(ctl.solver(), fault, s.cfg.limits.omega_max), rr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stickslipd: stick-slip prevention controller on the rig CAN bus"};
  Args a;
  app.add_option("--config", a.config, "the rig and daemon settings (TOML), e.g. config/stickslipd.toml")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--well", a.well, "the well file, e.g. config/deviated-3000m.toml")
      ->required()
      ->check(CLI::ExistingFile);
  auto* artifact = app.add_option("--artifact", a.artifact,
                                  "its commissioning directory (`stickslip commission WELL --out DIR`)");
  app.add_flag("--no-model", a.no_model,
               "run without a reduced model, for a well commissioning refused: the laws only "
               "(SoftSpeed, impedance, stiff PI), the controllers derived for the well")
      ->excludes(artifact);
  app.add_option("--controllers", a.controllers,
                 "controller settings (default: the artifact's controllers.toml, else the "
                 "controllers.toml beside --config, derived for the well)")
      ->check(CLI::ExistingFile);
  app.add_option("--controller", a.controller,
                 "the law until the driller panel selects one (default: [controller] default, "
                 "else the controllers' default_law)")
      ->check(CLI::IsMember(proto::controller_names()));
  app.add_option("--baseline", a.baseline,
                 "the law the speed guard hands over to (default: [controller] baseline, else "
                 "the artifact's best tuned baseline, else impedance)")
      ->check(CLI::IsMember(daemon::guard_laws()));
  app.add_option("--interface", a.interface_name, "CAN interface (default: [bus] interface)");
  app.add_flag("--lockstep", a.lockstep,
               "tick on each period plant_sim closes instead of the clock (with plant_sim --lockstep)");
  app.add_option("--duration", a.duration, "stop after this many seconds (default: run until stopped)");
  app.add_option("--lockstep-timeout", a.lockstep_timeout, "lockstep: end after this silence [s]");
  app.add_option("--telemetry", a.telemetry, "telemetry CSV (one row per tick)");
  app.add_option("--state-dir", a.state_dir, "state directory (systemd StateDirectory)");
  app.add_option("--log-dir", a.log_dir, "log directory: telemetry.csv goes there by default");
  app.add_option("--fifo", a.fifo, "SCHED_FIFO priority (overrides [daemon] fifo_priority)");
  app.add_option("--cpu", a.cpu, "pin the control thread to this CPU");
  app.add_flag("--lock-memory", a.lock_memory, "mlockall");
  app.add_option("--bus-log", a.bus_log,
                 "write every frame sent and received to FILE (candump -L format, canplayer reads it)");
  app.add_option("--loop-delay", a.loop_delay_ms,
                 "the loop delay the MPCs predict over [ms] (overrides controllers.toml [controller] delay)");
  app.add_flag("--no-delay-compensation", a.no_delay_compensation,
               "the MPCs predict as if measurements were fresh and setpoints acted at once");
  app.add_option("--inject-solver", a.inject, "test only: hang|nan|slow|fail|infeasible|roundoff|diverge|stall|runaway[@T] from time T (@+T: T after the first engaged solve)");
  app.footer(
      "Examples (after `stickslip commission config/deviated-3000m.toml --out out/commission/deviated-3000m`):\n"
      "  stickslipd --config config/stickslipd.toml --well config/deviated-3000m.toml \\\n"
      "      --artifact out/commission/deviated-3000m --telemetry /tmp/telemetry.csv\n"
      "  stickslipd --config config/stickslipd.toml --well config/thesis-1200m.toml \\\n"
      "      --artifact out/commission/thesis-1200m --lockstep --telemetry /tmp/lockstep.csv\n"
      "    with: plant_sim --config config/plant_sim.toml --well config/thesis-1200m.toml \\\n"
      "      --scenario config/scenarios/step-7-10.toml --lockstep\n"
      "  stickslipd --config config/stickslipd.toml --well W --artifact DIR --fifo 80 --cpu 1 --lock-memory\n"
      "  stickslipd --config config/stickslipd.toml --well W --artifact DIR --lockstep --loop-delay 40\n"
      "  stickslipd --config config/stickslipd.toml --well W --no-model   (a well commissioning refused)\n"
      "    with: plant_sim ... --lockstep --sensor-delay 20 --actuation-delay 20\n"
      "  stickslipd --config config/stickslipd.toml --well W --artifact DIR --duration 20 --inject-solver hang@5   "
      "(test: the solver hangs from t = 5 s)");
  CLI11_PARSE(app, argc, argv);
  if (a.no_model && !a.inject.empty()) {
    std::fprintf(stderr, "stickslipd: error: --inject-solver: with --no-model there is no solver to inject into\n");
    return 2;
  }
  if (a.artifact.empty() && !a.no_model) {
    std::fprintf(stderr, "stickslipd: error: --artifact: required (or --no-model for a well commissioning refused)\n");
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    return run(a);
  } catch (const InputError& e) {
    std::fprintf(stderr, "stickslipd: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stickslipd: error: %s\n", e.what());
    return 1;
  }
}
