// The HIL run, step by step: load the models the daemon config names, then per scenario and
// controller start the processes, read their CSVs into KPIs and checks, compare with the
// in-process eval (lockstep), and report a table row, a CSV row and a JSON object.
#include "stickslip/hil/hil_run.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/proto/controller_names.hpp"
#include "stickslip/eval/kpis.hpp"
#include "stickslip/eval/trace_io.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/hil/guard_check.hpp"
#include "stickslip/hil/logs.hpp"
#include "stickslip/hil/loop_delay.hpp"
#include "stickslip/hil/process.hpp"
#include "stickslip/hil/rig_processes.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/delay_line.hpp"
#include "stickslip/plant/model_error.hpp"
#include "stickslip/rig/rig.hpp"
#include "stickslip/proto/bus_log_check.hpp"
#include "stickslip/rig/scenario.hpp"

namespace stickslip::hil {
namespace {

// What stickslipd runs for the run's well (daemon::load_daemon_config, the same derivation):
// the plant, the controllers' settings, the reduced models, the guard and its baseline.
struct Models {
  plant::Model pm;
  plant::SimOptions so;
  control::ControllerSettings cs;
  model::Artifact art;
  daemon::supervisor::SpeedGuardConfig guard;  // stickslipd's [guard]
  std::string baseline;                        // and the law it hands over to
  control::InternalModels internal() const { return {&art.nonlinear, &art.linear}; }
};

Models load_models(const HilOptions& o) {
  const daemon::WellInputs w = o.well.inputs();
  const ConfigDoc wdoc = ConfigDoc::load(w.well);
  Models m;
  m.pm = plant::load_checked_well(wdoc.root()).model;
  m.so = plant::load_sim_options(wdoc.root());
  m.art = daemon::load_well_artifact(w, m.pm);
  const daemon::DaemonConfig dc = daemon::load_daemon_config(o.daemon_config, w);
  m.cs = dc.settings;
  // stickslipd --lockstep lifts the MPCs' wall-clock budget (no solve is cut short); the
  // in-process eval it is compared with does the same, so neither side depends on how busy the
  // machine was and the two differ only by what the bus does (quantisation, bumpless start).
  if (!o.realtime) m.cs.nmpc.max_time = m.cs.linear_mpc.max_time = 5.0;
  // The loop delay the daemon's MPCs are given (its --loop-delay, --no-delay-compensation).
  if (o.delay_ms >= 0) m.cs.delay = 1e-3 * o.delay_ms;
  if (!o.compensate) m.cs.delay = 0;
  m.guard = dc.guard;
  m.baseline = proto::controller_name(dc.baseline);
  return m;
}

// The loop delays of a run: --delay, else the scenario's, else plant_sim.toml's [rig] ones.
plant::LoopDelays run_delays(const HilOptions& o, const rig::Scenario& sc) {
  if (o.delay_ms >= 0) return {0.5e-3 * o.delay_ms, 0.5e-3 * o.delay_ms};
  const ConfigDoc pdoc = ConfigDoc::load(o.plant_config);
  return rig::run_delays(rig::load_rig_config(pdoc.root()), sc);
}

// The trace's samples up to t_end (a drilling scenario's KPIs end at its first connection).
eval::Trace until(const eval::Trace& tr, double t_end) {
  std::size_t n = 0;
  while (n < tr.t.size() && tr.t[n] <= t_end + 1e-9) ++n;
  if (n == tr.t.size()) return tr;
  eval::Trace c = tr;
  for (auto* v : {&c.t, &c.bit, &c.bit_est, &c.bit_sd, &c.setpoint, &c.top_speed, &c.torque, &c.target})
    if (v->size() > n) v->resize(n);
  return c;
}

// What the KPI code needs from a scenario file, read with plant_sim's validating parser;
// `controller` gets the scenario's first one. A drilling scenario's KPIs end at its first
// connection (the driller stops the string there); well_depth: where its drilling starts
// unless it says.
eval::ScenarioSpec load_spec(const HilOptions& o, const fs::path& file, double slew,
                             double well_depth, std::string& controller) {
  const ConfigDoc doc = ConfigDoc::load(file);
  const rig::Scenario sc = rig::parse_scenario(doc.root());
  eval::ScenarioSpec s;
  const plant::LoopDelays d = run_delays(o, sc);
  s.sensor_delay = d.sensor;
  s.actuation_delay = d.actuation;
  s.name = doc.root().has("name") ? sc.name : file.stem().string();
  s.t_end = sc.duration;
  s.start_at_rest = sc.start_rest;
  s.r0 = s.r1 = sc.start_speed;
  s.slew = slew;
  s.t_on = -1;
  bool have_target = false;
  for (const rig::Event& e : sc.events) {
    if (e.controller && controller.empty()) controller = proto::controller_name(*e.controller);
    if (e.enable.value_or(false) && s.t_on < 0) s.t_on = e.t;
    if (!e.target) continue;
    if (!have_target) {
      s.r0 = s.r1 = *e.target;
      have_target = true;
    } else if (s.t_step < 0 && *e.target != s.r0) {
      s.r1 = *e.target;
      s.t_step = e.t;
    }
  }
  if (s.t_on < 0) s.t_on = s.t_end;
  const rig::Drilling& dr = sc.drilling;
  const auto conn = rig::connection_times(dr, dr.depth > 0 ? dr.depth : well_depth, sc.duration);
  if (!conn.empty()) s.t_end = std::max(s.t_on, conn.front());
  s.error = plant::parse_model_error(o.model_error, "--model-error");
  rig::check_model_error(s.error, sc, "--model-error");
  return s;
}

// Trace at the control period from the HIL run: truth (plant_sim, per plant step) sampled at
// each controller tick, with the controller's setpoint and estimate (stickslipd telemetry).
// tel_t: each telemetry row's time on the plant's clock (lockstep: its t; real time: the plant
// time of the status frame its tick used, loop_delay.hpp; NaN where none).
// phase: where the ticks sit after the control-period grid (real time: 0 or one plant step) [s].
eval::Trace hil_trace(const Csv& truth, const Csv& tele, std::vector<double> tel_t, double period,
                      double target0, double phase = 0) {
  eval::Trace tr;
  const auto& tt = truth.col("t");
  const auto& bit = truth.col("bit_speed");
  const auto& td = truth.col("top_drive_speed");
  const auto& tq = truth.col("surface_torque");
  const auto& cmd = truth.col("command");
  double last = -1e9;
  for (double& v : tel_t) v = std::isfinite(v) ? (last = v) : last;
  const auto& tel_sp = tele.col("setpoint");
  const auto& tel_est = tele.col("bit_estimate");
  const auto& tel_tg = tele.col("target");
  std::size_t j = 0;
  for (std::size_t i = 0; i < tt.size(); ++i) {
    const double t = tt[i];
    const double k = (t - phase) / period;
    if (std::abs(k - std::round(k)) > 1e-6) continue;  // keep the control-period samples
    while (j + 1 < tel_t.size() && tel_t[j + 1] <= t + 1e-9) ++j;
    // (a real-time tick may sit on the odd plant step: up to half a period plus one step back)
    const bool have = !tel_t.empty() && std::abs(tel_t[j] - t) < 0.75 * period;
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

struct RunOut {
  std::string scenario, controller;
  eval::Kpis kpi;
  bool ok = true;
  std::string why;
  double max_diff = -1, rms_diff = -1;  // vs in-process eval (lockstep)
  bool within = true, kpi_within = true;
  std::optional<eval::Kpis> eval_kpi;
  uint64_t misses = 0, setpoints = 0, lost = 0, frames = 0, own_log_frames = 0;
  uint64_t engaged = 0, unsent = 0;  // engaged ticks, and those that sent no setpoint
  // Real time: the loop delay measured (loop_delay.hpp) in plant time, the status frame's age at
  // the tick (stickslipd's clock), and the delay the daemon's MPCs predicted over [ms].
  std::size_t delay_n = 0, delay_unmatched = 0, status_unfound = 0;
  double delay_p50_ms = -1, delay_p99_ms = -1, delay_min_ms = -1, delay_max_ms = -1;
  double age_p50_ms = -1, age_p99_ms = -1;
  double predicted_p50_ms = -1, delay_mean_ms = -1;
  double first_engaged_t = -1;  // plant time of the status the first engaged tick used
  // The plant steps the engaged ticks sat after the control-period grid (most of them), and the
  // share of engaged ticks there.
  int phase_steps = 0;
  double phase_share = 1;
  // The controller ticks the daemon ran (STANDBY tracking, engaged steps; not FAULT or a busy
  // worker's): the plant step of each one's status frame and the loop delay predicted over [s],
  // for eval to replay; the ticks it did not run while it had a frame.
  std::vector<long> replay_steps;
  std::vector<double> replay_delay, replay_t;
  std::vector<long> replay_apply;
  std::vector<char> replay_engaged;
  long ticks_not_run = 0;
  // Real time with --compare-lockstep: the eval given that delay, and the settle difference.
  double eval_sensor_ms = -1, eval_actuation_ms = -1, eval_predicted_ms = -1, settle_diff = -1;
  double lateness_p99_us = 0, latency_p99_us = 0, solve_p99_us = 0;
  SolverHeap heap;
  GuardRun guard;
  double guard_limit = -1;  // hold + one period [s]
  // A timing verdict (settle, trace against eval) failed; anything else failing is `other`.
  bool timing_failed = false, other_failed = false, excused = false;
  void fail_timing(const std::string& reason) {
    const bool keep = other_failed;
    fail(reason);
    other_failed = keep;
    timing_failed = true;
  }
  void fail(const std::string& reason) {
    other_failed = true;
    ok = false;
    why += (why.empty() ? "" : "; ") + reason;
  }
};

std::vector<std::string> split_words(const std::string& s) {  // a tool and its options, no quoting
  std::istringstream w(s);
  std::vector<std::string> v;
  for (std::string tok; w >> tok;) v.push_back(tok);
  return v;
}

RigSetup hil_setup(const HilOptions& o, const fs::path& dir) {
  RigSetup s = rig_setup(dir, o.well, o.daemon_config, o.plant_config, o.bin_dir);
  s.lockstep = !o.realtime;
  // Each process also logs its own frames (--bus-log), checked against candump's after the run.
  s.daemon_bus_log = s.plant_bus_log = true;
  s.daemon_wrapper = split_words(o.wrap_daemon);
  if (o.delay_ms >= 0 && o.compensate) s.daemon_extra = {"--loop-delay", std::to_string(o.delay_ms)};
  if (!o.compensate) s.daemon_extra = {"--no-delay-compensation"};
  if (!o.inject_solver.empty()) s.daemon_extra.insert(s.daemon_extra.end(), {"--inject-solver", o.inject_solver});
  s.start_polls = o.wrap_daemon.empty() ? 600 : 6000;  // 30 s; 300 s under a wrapper
  return s;
}

// Runs the processes of one scenario and controller; `ok` false if one of them failed.
RunOut run_processes(const HilOptions& o, const fs::path& scenario_file, const std::string& controller,
                     const fs::path& dir) {
  RunOut r;
  RigProcesses rig(hil_setup(o, dir));
  rig.start_candump();
  rig.start_daemon();
  sleep_s(0.2);
  std::vector<std::string> extra;
  if (!controller.empty()) extra = {"--controller", controller};
  if (o.delay_ms >= 0) {
    const std::string half = std::to_string(0.5 * o.delay_ms);
    extra.insert(extra.end(), {"--sensor-delay", half, "--actuation-delay", half});
  }
  if (!o.model_error.empty()) extra.insert(extra.end(), {"--model-error", o.model_error});
  rig.start_plant(scenario_file, extra);
  const int prc = rig.wait_plant(o.timeout);
  int drc = rig.wait_daemon(10.0);
  if (drc == -1) drc = rig.stop_daemon(3.0);
  if (prc == -1) rig.stop_plant(3.0);
  sleep_s(0.2);
  rig.stop_candump();
  if (prc != 0)
    r.fail("plant_sim exited with " + std::to_string(prc) + " (see " + rig.plant_log().string() + ")");
  if (drc != 0 && drc != 128 + SIGTERM)
    r.fail("stickslipd exited with " + std::to_string(drc) + " (see " + rig.daemon_log().string() + ")");
  return r;
}

// The setpoint invariant over the run: a setpoint on every engaged tick (ACTIVE or FALLBACK);
// each sent one inside [0, omega_max] and within the slew limit of the one sent the tick before.
void check_setpoints(const Csv& tele, const control::ControllerSettings& cs, double slew, RunOut& r) {
  const auto& sp = tele.col("setpoint");
  const auto& sent = tele.col("sent");
  const auto& mode = tele.txt("mode");
  double prev = std::nan("");
  for (std::size_t i = 0; i < sp.size(); ++i) {
    // The guarantee: an engaged tick always sends one (solver, shifted plan or fallback).
    if (mode[i] == "ACTIVE" || mode[i] == "FALLBACK") {
      ++r.engaged;
      if (sent[i] != 1) ++r.unsent;
    }
    if (sent[i] != 1) {
      prev = std::nan("");
      continue;
    }
    ++r.setpoints;
    const double tol = 1.5e-3;
    if (!(sp[i] >= -tol && sp[i] <= cs.omega_max + tol) ||
        (std::isfinite(prev) && std::abs(sp[i] - prev) > slew * cs.period + tol))
      ++r.kpi.violations;
    prev = sp[i];
  }
}

void read_timing(const Csv& tele, const fs::path& dir, RunOut& r) {
  const auto& miss = tele.col("misses");
  r.misses = miss.empty() ? 0 : static_cast<uint64_t>(miss.back());
  r.lateness_p99_us = percentile(tele.col("lateness_us"), 99);
  r.solve_p99_us = percentile(tele.col("solve_us"), 99);
  r.latency_p99_us = percentile(tele.col("latency_us"), 99);
  const BusLogSummary bl = summarize_bus_log(dir / "bus.log");
  r.frames += bl.total_frames();
  r.lost += bl.total_gaps();
}

// Both processes' own bus logs against candump's.
void check_own_bus_logs(const fs::path& dir, RunOut& r) {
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
}

// The control path's allocation: NLopt's work arrays must come from the arenas.
// The MPC's arenas must have served its solves, if it solved at all: with mismatch_fallback the
// well's baseline may drive every engaged tick (telemetry `controller`).
void check_solver_heap(const HilOptions& o, const fs::path& dir, const std::string& controller,
                       const Csv& tele, RunOut& r) {
  r.heap = read_solver_heap(dir / "stickslipd.log");
  const auto& ctl = tele.txt("controller");
  const auto& mode = tele.txt("mode");
  bool solved = false;
  for (std::size_t i = 0; i < ctl.size() && !solved; ++i) solved = mode[i] == "ACTIVE" && ctl[i] == controller;
  const std::string hp = solver_heap_problem(r.heap, is_mpc(controller) && solved, !o.wrap_daemon.empty());
  if (r.ok && !hp.empty()) {
    r.ok = false;
    r.why = hp + " (see " + (dir / "stickslipd.log").string() + ")";
  }
}

// Real time: the ticks at which the daemon ran its controller, for eval to run it at the same
// ones (ScenarioSpec::replay_steps). A tick runs it in STANDBY (tracking) and engaged, with a
// status frame found and the worker not busy. Before, eval ticked every period from t = 0, and
// the estimator's state at the switch-on carried the run's history: the daemon starting 20-30 ms
// into the plant's run, or a stall of the shared CPU before the switch-on (a 104 ms one left
// its bit-speed estimate 5 rad/s off eval's, 0.05 rad/s still at the switch-on 3 s later), and
// the cure parted by up to 0.35 rad/s (docs/daemon.md "Real-time HIL").
// The plant step from which setpoint v, sent at the tick on plant step `from`, was in force on
// the rig (truth's setpoint column), or -1 when it was the one in force already (or not seen
// within 0.5 s): a tick that woke late put its setpoint in force a step later than the median.
long in_force_from(const Csv& truth, const std::vector<long>& row_of_step, double dt_plant, long from,
                   double v) {
  const auto& sp = truth.col("setpoint");
  const double q = 0.75e-3;  // within the SpeedSetpoint's quantum
  if (from < 0 || from >= static_cast<long>(row_of_step.size()) || row_of_step[static_cast<std::size_t>(from)] < 0) return -1;
  const std::size_t i0 = static_cast<std::size_t>(row_of_step[static_cast<std::size_t>(from)]);
  if (std::abs(sp[i0] - v) <= q) return -1;
  const auto& t = truth.col("t");
  for (std::size_t j = i0 + 1; j < sp.size() && t[j] - t[i0] <= 0.5; ++j)
    if (std::abs(sp[j] - v) <= q) return std::lround(t[j - 1] / dt_plant);  // the step ending at row j
  return -1;
}

// sensor_delay: the frames report the state this long before (the truth's step a tick is placed
// on is the state's); delay: the [controller] delay the daemon adds to the measured part.
void replay_ticks(const LoopDelay& d, const Csv& tele, const Csv& truth, double dt_plant,
                  double sensor_delay, double delay, RunOut& r) {
  const auto& mode = tele.txt("mode");
  const auto& busy = tele.col("solver_busy");
  const auto& ld = tele.col("loop_delay_ms");
  const auto& tt = tele.col("t");
  const auto& sp = tele.col("setpoint");
  const auto& sent = tele.col("sent");
  std::vector<long> row_of_step;
  const auto& truth_t = truth.col("t");
  for (std::size_t j = 0; j < truth_t.size(); ++j) {
    const long s = std::lround(truth_t[j] / dt_plant);
    if (s < 0) continue;
    if (s >= static_cast<long>(row_of_step.size())) row_of_step.resize(static_cast<std::size_t>(s) + 1, -1);
    row_of_step[static_cast<std::size_t>(s)] = static_cast<long>(j);
  }
  double prev_busy = 0;
  long last = -1;
  for (std::size_t i = 0; i < mode.size(); ++i) {
    const bool was_busy = busy[i] > prev_busy;
    prev_busy = busy[i];
    const bool engaged = mode[i] == "ACTIVE";  // FALLBACK: SoftSpeed drives, the optimizer tracks
    const bool runs = engaged || mode[i] == "STANDBY" || mode[i] == "FALLBACK";
    if (!runs) continue;
    if (!std::isfinite(d.status_t[i])) {
      ++r.ticks_not_run;
      continue;
    }
    const long step = std::lround((d.status_t[i] + sensor_delay) / dt_plant);
    if (was_busy || step < last) {
      ++r.ticks_not_run;
      continue;
    }
    r.replay_steps.push_back(step);
    r.replay_delay.push_back(1e-3 * ld[i] - delay);  // the measured part, as Measurement carries it
    r.replay_t.push_back(tt[i]);
    r.replay_apply.push_back(engaged && sent[i] == 1 ? in_force_from(truth, row_of_step, dt_plant, step, sp[i]) : -1);
    r.replay_engaged.push_back(engaged ? 1 : 0);
    last = step;
  }
}

// Real time: the measured loop delay's percentiles, and what the daemon's MPCs predicted over.
void summarize_delay(const LoopDelay& d, const Csv& tele, const Csv& truth, double period, double dt_plant,
                     double sensor_delay, double delay, RunOut& r) {
  r.delay_n = d.plant_ms.size();
  r.delay_unmatched = d.unmatched;
  r.status_unfound = d.unfound;
  if (!d.plant_ms.empty()) {
    r.delay_p50_ms = percentile(d.plant_ms, 50);
    r.delay_p99_ms = percentile(d.plant_ms, 99);
    r.delay_min_ms = *std::min_element(d.plant_ms.begin(), d.plant_ms.end());
    r.delay_max_ms = *std::max_element(d.plant_ms.begin(), d.plant_ms.end());
    double sum = 0;
    for (double v : d.plant_ms) sum += v;
    r.delay_mean_ms = sum / static_cast<double>(d.plant_ms.size());
  }
  if (!d.age_ms.empty()) {
    r.age_p50_ms = percentile(d.age_ms, 50);
    r.age_p99_ms = percentile(d.age_ms, 99);
  }
  const auto& ld = tele.col("loop_delay_ms");
  const auto& sent = tele.col("sent");
  const auto& mode = tele.txt("mode");
  for (std::size_t i = 0; i < mode.size() && r.first_engaged_t < 0; ++i)
    if ((mode[i] == "ACTIVE" || mode[i] == "FALLBACK") && std::isfinite(d.status_t[i])) r.first_engaged_t = d.status_t[i];
  const int per = std::max(1, static_cast<int>(std::lround(period / dt_plant)));
  std::vector<long> on(static_cast<std::size_t>(per), 0);
  long engaged = 0;
  for (std::size_t i = 0; i < mode.size(); ++i)
    if ((mode[i] == "ACTIVE" || mode[i] == "FALLBACK") && std::isfinite(d.status_t[i])) {
      ++on[static_cast<std::size_t>(((std::lround(d.status_t[i] / dt_plant) % per) + per) % per)];
      ++engaged;
    }
  const auto most = std::max_element(on.begin(), on.end());
  r.phase_steps = static_cast<int>(most - on.begin());
  r.phase_share = engaged ? static_cast<double>(*most) / static_cast<double>(engaged) : 1;
  std::vector<double> used;
  for (std::size_t i = 0; i < ld.size(); ++i)
    if (sent[i] == 1) used.push_back(ld[i]);
  if (!used.empty()) r.predicted_p50_ms = percentile(used, 50);
  replay_ticks(d, tele, truth, dt_plant, sensor_delay, delay, r);
}

// The run's CSVs and logs into KPIs and checks; its trace written to trace_file.
eval::Trace read_run(const HilOptions& o, const Models& m, const eval::ScenarioSpec& spec,
                        const std::string& controller, const fs::path& dir, const fs::path& trace_file,
                        RunOut& r) {
  eval::Trace tr;
  try {
    const Csv truth = read_csv(dir / "truth.csv");
    const Csv tele = read_csv(dir / "telemetry.csv");
    if (o.realtime) {
      const bool motor = rig::load_rig_config(ConfigDoc::load(o.plant_config).root()).report_motor_torque;
      const LoopDelay d = measure_loop_delay(truth, tele, motor ? "motor_torque" : "surface_torque");
      summarize_delay(d, tele, truth, m.cs.period, spec.dt_plant, spec.sensor_delay, m.cs.delay, r);
      tr = hil_trace(truth, tele, d.status_t, m.cs.period, spec.r0, r.phase_steps * spec.dt_plant);
      r.guard = read_guard(truth, tele, d.status_t, daemon::supervisor::SpeedGuard(m.guard));
    } else {
      tr = hil_trace(truth, tele, tele.col("t"), m.cs.period, spec.r0);
      r.guard = read_guard(truth, tele, tele.col("t"), daemon::supervisor::SpeedGuard(m.guard));
    }
    r.kpi = eval::compute_kpis(spec, until(tr, spec.t_end));
    check_setpoints(tele, m.cs, spec.slew, r);
    read_timing(tele, dir, r);
    check_own_bus_logs(dir, r);
    eval::write_trace_csv(trace_file, tr);
    check_solver_heap(o, dir, controller, tele, r);
  } catch (const std::exception& e) {
    r.ok = false;
    r.why = e.what();
  }
  return tr;
}

// The stated tolerance: the trace within --tolerance; or, unless --trace-only, for runs where
// the bus's quantisation grows along the run (a stick-slip cycle amplifies any difference), the
// KPIs: settle within 0.25 s (or both never), SSI within 0.05, steady-state error within 1
// percentage point.
// Max and RMS of the bit-speed difference between the HIL trace and eval's, sample by sample on
// the same times from `from_t` on, into r.max_diff / r.rms_diff (-1 with no common sample).
// Returns the samples compared.
std::size_t bit_speed_distance(const eval::Trace& tr, const eval::Trace& ev, double from_t, RunOut& r) {
  double mx = 0, ss = 0;
  std::size_t n = 0;
  for (std::size_t i = 0, j = 0; i < tr.t.size(); ++i) {
    while (j < ev.t.size() && ev.t[j] < tr.t[i] - 1e-6) ++j;
    if (j == ev.t.size()) break;
    if (std::abs(tr.t[i] - ev.t[j]) > 1e-6 || tr.t[i] < from_t - 1e-9) continue;
    const double d = tr.bit[i] - ev.bit[j];
    mx = std::max(mx, std::abs(d));
    ss += d * d;
    ++n;
  }
  r.max_diff = n ? mx : -1;
  r.rms_diff = n ? std::sqrt(ss / static_cast<double>(n)) : -1;
  return n;
}

void judge_against_eval(const HilOptions& o, const eval::Trace& tr, const eval::RunResult& ev,
                        RunOut& r) {
  const std::size_t n = bit_speed_distance(tr, ev.trace, -INFINITY, r);
  const double mx = r.max_diff;
  const eval::Kpis& e = ev.kpi;
  const bool settle_ok = (e.settle < 0 && r.kpi.settle < 0) ||
                         (e.settle >= 0 && r.kpi.settle >= 0 && std::abs(e.settle - r.kpi.settle) <= 0.25);
  r.kpi_within = settle_ok && std::abs(e.ssi - r.kpi.ssi) <= 0.05 &&
                 std::abs(e.sse_percent - r.kpi.sse_percent) <= 1.0;
  r.within = (n > 0 && mx <= o.tolerance) || (r.kpi_within && !o.trace_only);
}

// Lockstep: the same scenario and controller in process (`eval`); its trace to trace_file.
void compare_with_eval(const HilOptions& o, const Models& m, const eval::ScenarioSpec& spec,
                       const std::string& controller, const eval::Trace& tr,
                       const fs::path& trace_file, RunOut& r) {
  const control::InternalModels im = m.internal();
  auto factory = [&](const control::Limits& lim) {
    return control::make_controller(controller, m.cs, m.pm, im, lim);
  };
  const eval::RunResult ev = eval::run_scenario(m.pm, m.so, spec, factory, m.cs.omega_max);
  r.eval_kpi = ev.kpi;
  eval::write_trace_csv(trace_file, ev.trace);
  judge_against_eval(o, tr, ev, r);
}

// The ticks eval replayed: plant time of each one's status frame, the delay predicted over, the
// daemon's clock, when its setpoint was in force (blank: the median delay after) and a reset.
void write_replay_csv(const fs::path& file, const eval::ScenarioSpec& s) {
  std::string out = "t,measured_delay_ms,daemon_t,in_force_t,engaged\n";
  char b[128];
  for (std::size_t i = 0; i < s.replay_steps.size(); ++i) {
    const long a = s.replay_apply[i];
    char in_force[32] = "";  // blank: the median delay after the tick
    if (a >= 0) std::snprintf(in_force, sizeof in_force, "%.3f", static_cast<double>(a) * s.dt_plant);
    std::snprintf(b, sizeof b, "%.3f,%.4f,%.4f,%s,%d\n", static_cast<double>(s.replay_steps[i]) * s.dt_plant,
                  1e3 * s.replay_delay[i], s.replay_t[i], in_force, static_cast<int>(s.replay_engaged[i]));
    out += b;
  }
  write_file_atomic(file, out);
}

// Real time: the same scenario and controller in process (eval, as lockstep: no solve cut short)
// replaying the run: the rig's sensor delay as configured, the rest of the measured median as
// actuation delay, and the controller run at the daemon's ticks (replay_ticks: each on the plant
// step whose frame it read, predicting over the delay it predicted over), on the bus's rounding.
// Judged on the bit-speed trace from the switch-on (or step): within --tolerance; with
// --settle-tolerance also the settle times (or both never). What is left to differ is what the
// daemon did that eval does not: a deadline miss (the shifted plan), the drive's 1 mrad/s
// setpoint in the controller's own input history. The cure's settle time is no good verdict
// (the last exit from the band flips on a few mrad/s): docs/daemon.md, "Real-time HIL".
void compare_realtime_with_eval(const HilOptions& o, const Models& m, const eval::ScenarioSpec& spec,
                                const std::string& controller, const eval::Trace& tr,
                                const fs::path& trace_file, RunOut& r) {
  if (r.delay_n == 0) {
    r.fail("--compare-lockstep: no setpoint change found in the truth to measure the loop delay by");
    return;
  }
  if (r.replay_steps.empty()) {
    r.fail("--compare-lockstep: no tick of stickslipd's telemetry placed on a plant step to replay");
    return;
  }
  eval::ScenarioSpec s = spec;
  s.control_offset = r.phase_steps;  // the ticks on the plant steps the daemon locked to
  s.replay_steps = r.replay_steps;   // ... at the very ticks it ran, on its frames' values
  s.replay_delay = r.replay_delay;   // each predicting over the daemon's delay of that tick
  s.replay_t = r.replay_t;           // ... on the daemon's clock
  s.replay_apply = r.replay_apply;   // each setpoint in force from the step it was on the rig
  s.replay_engaged = r.replay_engaged;  // ... and where it did not drive, tracking only
  s.bus_quantized = true;
  if (r.first_engaged_t > s.t_on) s.t_on = r.first_engaged_t;
  s.actuation_delay = std::max(0.0, 1e-3 * r.delay_p50_ms - spec.sensor_delay);
  control::ControllerSettings cs = m.cs;
  cs.nmpc.max_time = cs.linear_mpc.max_time = 5.0;
  // cs.delay as the daemon's: each tick's replay_delay is the measured part it added.
  r.eval_sensor_ms = 1e3 * s.sensor_delay;
  r.eval_actuation_ms = 1e3 * s.actuation_delay;
  r.eval_predicted_ms = r.predicted_p50_ms;  // the median of the replayed ticks' delays
  const control::InternalModels im = m.internal();
  auto factory = [&](const control::Limits& lim) {
    return control::make_controller(controller, cs, m.pm, im, lim);
  };
  const eval::RunResult ev = eval::run_scenario(m.pm, m.so, s, factory, cs.omega_max);
  r.eval_kpi = ev.kpi;
  eval::write_trace_csv(trace_file, ev.trace);
  write_replay_csv(fs::path(trace_file).replace_extension("").string() + "_ticks.csv", s);
  // From the switch-on or step (a real-time truth has no t = 0).
  const std::size_t n = bit_speed_distance(tr, ev.trace, spec.t_ref(), r);
  const double mx = r.max_diff;
  const double es = ev.kpi.settle, hs = r.kpi.settle;
  r.settle_diff = (es >= 0 && hs >= 0) ? hs - es : -1;
  r.kpi_within = o.settle_tolerance < 0 || (es < 0 && hs < 0) ||
                 (es >= 0 && hs >= 0 && std::abs(hs - es) <= o.settle_tolerance);
  const bool trace_ok = n > 0 && mx <= o.tolerance;
  r.within = r.kpi_within && trace_ok;
  if (!trace_ok)
    r.fail_timing("bit speed up to " + std::to_string(mx).substr(0, 6) + " rad/s from eval replaying the run, over --tolerance " +
           std::to_string(o.tolerance).substr(0, 6) + " rad/s");
  if (!r.kpi_within)
    r.fail_timing("settled " + (hs < 0 ? std::string("never") : eval::format_settle(hs) + " s") + ", eval replaying the run " +
           (es < 0 ? std::string("never") : eval::format_settle(es) + " s") + ": more than --settle-tolerance " +
           eval::format_settle(o.settle_tolerance) + " s apart");
}

// "lockstep, rig delay 40 ms, MPCs compensate": what every table of a run names.
std::string timing_mode(const HilOptions& o) {
  std::string s = o.realtime ? "real time" : "lockstep";
  if (o.delay_ms >= 0) s += ", rig delay " + std::to_string(o.delay_ms).substr(0, 6) + " ms (half sensor, half actuation)";
  else s += ", rig delays of the scenario / plant config";
  s += o.compensate ? ", MPCs compensate" : ", no delay compensation";
  return s;
}

void print_header(const HilOptions& o) {
  std::printf("timing: %s\n", timing_mode(o).c_str());
  if (!o.model_error.empty())
    std::printf("plant: the well with %s (--model-error; the controllers' model is the well's)\n",
                plant::format_model_error(plant::parse_model_error(o.model_error, "--model-error")).c_str());
  std::printf("%-14s %-11s %8s %7s %6s %7s %5s %7s %9s %9s %6s %s\n", "scenario", "controller",
              "settle_s", "sse_%", "SSI", "over_%", "viol", "misses", "late99_us", "solve99_us",
              "gaps", !o.realtime ? "max|dw| vs eval"
                      : o.compare_lockstep ? "delay p50/p99 ms  settle vs eval (max|dw|)"
                                           : "delay p50/p99 ms");
}

// The table row; false if the run fails.
bool print_row(const HilOptions& o, const RunOut& r) {
  if (r.excused) {
    std::printf("%-14s %-11s EXCUSED (%llu solver misses > --excuse-misses %ld: the host was too busy "
                "for a timing verdict; the guarantees held): %s\n",
                r.scenario.c_str(), r.controller.c_str(), static_cast<unsigned long long>(r.misses),
                o.excuse_misses, r.why.c_str());
    std::fflush(stdout);
    return true;
  }
  if (!r.ok) {
    std::printf("%-14s %-11s FAILED: %s\n", r.scenario.c_str(), r.controller.c_str(), r.why.c_str());
    std::fflush(stdout);
    return false;
  }
  const auto& k = r.kpi;
  char over[16], diff[48];
  std::snprintf(over, sizeof over, k.overshoot_percent < 0 ? "-" : "%.1f", k.overshoot_percent);
  char diff2[96];
  if (o.realtime) {
    std::snprintf(diff, sizeof diff, "%.1f/%.1f", r.delay_p50_ms, r.delay_p99_ms);
    if (o.compare_lockstep && r.eval_kpi)
      std::snprintf(diff2, sizeof diff2, "%-17s %s / %s (%.3f) %s", diff, eval::format_settle(k.settle).c_str(),
                    eval::format_settle(r.eval_kpi->settle).c_str(), r.max_diff, r.within ? "ok" : "OUT (!)");
    else
      std::snprintf(diff2, sizeof diff2, "%s", diff);
  } else if (r.max_diff >= 0) {
    std::snprintf(diff2, sizeof diff2, "%.4f %s", r.max_diff,
                  r.max_diff <= o.tolerance ? "trace ok" : (r.within ? "KPIs ok" : "OUT (!)"));
  } else {
    diff2[0] = 0;
  }
  std::printf("%-14s %-11s %8s %7.2f %6.3f %7s %5ld %7llu %9.0f %9.0f %6llu %s\n",
              r.scenario.c_str(), r.controller.c_str(), eval::format_settle(k.settle).c_str(),
              k.sse_percent, k.ssi, over, k.violations, static_cast<unsigned long long>(r.misses),
              r.lateness_p99_us, r.solve_p99_us, static_cast<unsigned long long>(r.lost), diff2);
  if (r.guard.trip_t >= 0)
    std::printf("%-14s %-11s speed guard: %s at t = %.2f s, %.3f-%.3f s after it began on the rig (limit %.3f s); "
                "%s on %s, speed back inside the bounds %.2f s later\n",
                "", "", r.guard.kind.c_str(), r.guard.trip_t, r.guard.trip_t - r.guard.condition_start_late,
                r.guard.reaction, r.guard_limit, r.guard.mode.c_str(), r.guard.controller.c_str(),
                r.guard.recovered);
  std::fflush(stdout);
  return !(k.violations > 0 || r.unsent > 0 || (!o.realtime && o.compare && !r.within));
}

const char* kCsvHeader =
    "scenario,controller,settle_s,sse_percent,ssi,overshoot_percent,violations,misses,"
    "lateness_p99_us,solve_p99_us,latency_p99_us,frames_logged,log_gaps,max_diff_vs_eval,"
    "rms_diff_vs_eval,eval_settle_s,eval_ssi,engaged_ticks_without_setpoint,loop_delay_p50_ms,"
    "loop_delay_p99_ms,guard_trips,guard_reaction_s\n";

std::string csv_row(const RunOut& r) {
  const auto& k = r.kpi;
  char line[640];
  std::snprintf(line, sizeof line,
                "%s,%s,%.4f,%.4f,%.4f,%.3f,%ld,%llu,%.1f,%.1f,%.1f,%llu,%llu,%.5f,%.5f,%.4f,%.4f,%llu,%.2f,%.2f,%ld,%.3f\n",
                r.scenario.c_str(), r.controller.c_str(), k.settle, k.sse_percent, k.ssi,
                k.overshoot_percent, k.violations, static_cast<unsigned long long>(r.misses),
                r.lateness_p99_us, r.solve_p99_us, r.latency_p99_us,
                static_cast<unsigned long long>(r.frames), static_cast<unsigned long long>(r.lost),
                r.max_diff, r.rms_diff, r.eval_kpi ? r.eval_kpi->settle : std::nan(""),
                r.eval_kpi ? r.eval_kpi->ssi : std::nan(""), static_cast<unsigned long long>(r.unsent),
                r.delay_p50_ms, r.delay_p99_ms, r.guard.trips, r.guard.reaction);
  return line;
}

void json_row(JsonWriter& js, const RunOut& r) {
  const auto& k = r.kpi;
  js.begin_object()
      .field("scenario", r.scenario)
      .field("controller", r.controller)
      .field("ok", r.ok)
      .field("error", r.why);
  eval::write_kpi_fields(js, k);
  js.field("max_torque", k.max_torque)
      .field("deadline_misses", static_cast<long>(r.misses))
      .field("setpoints", static_cast<long>(r.setpoints))
      .field("engaged_ticks", static_cast<long>(r.engaged))
      .field("engaged_ticks_without_setpoint", static_cast<long>(r.unsent))
      .field("excused", r.excused)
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
      .field("solver_heap_fallbacks", static_cast<long>(r.heap.fallbacks))
      .field("daemon_guard_trips", r.guard.trips);
  if (r.guard.trip_t >= 0)
    js.key("speed_guard").begin_object()
        .field("kind", r.guard.kind).field("trip_t", r.guard.trip_t)
        .field("mode", r.guard.mode).field("controller", r.guard.controller)
        .field("condition_start_t", r.guard.condition_start)
        .field("condition_start_latest_t", r.guard.condition_start_late)
        .field("reaction_s", r.guard.reaction).field("limit_s", r.guard_limit)
        .field("recovered_s", r.guard.recovered)
        .end_object();
  if (r.delay_n > 0 || r.delay_p50_ms >= 0 || r.age_p50_ms >= 0) {
    js.key("loop_delay_ms").begin_object()
        .field("measured_setpoints", static_cast<long>(r.delay_n))
        .field("unmatched_setpoints", static_cast<long>(r.delay_unmatched))
        .field("plant_time_p50", r.delay_p50_ms).field("plant_time_p99", r.delay_p99_ms)
        .field("plant_time_min", r.delay_min_ms).field("plant_time_max", r.delay_max_ms)
        .field("plant_time_mean", r.delay_mean_ms).field("first_engaged_status_t", r.first_engaged_t)
        .field("tick_phase_steps", static_cast<long>(r.phase_steps)).field("tick_phase_share", r.phase_share)
        .field("ticks_status_not_found", static_cast<long>(r.status_unfound))
        .field("status_age_p50", r.age_p50_ms).field("status_age_p99", r.age_p99_ms)
        .field("predicted_p50", r.predicted_p50_ms)
        .end_object();
  }
  if (r.eval_sensor_ms >= 0)
    js.field("eval_sensor_delay_ms", r.eval_sensor_ms).field("eval_actuation_delay_ms", r.eval_actuation_ms)
        .field("eval_predicted_delay_ms", r.eval_predicted_ms).field("settle_diff_vs_eval_s", r.settle_diff);
  if (r.eval_kpi)
    js.field("eval_settle_s", r.eval_kpi->settle).field("eval_ssi", r.eval_kpi->ssi)
        .field("eval_sse_percent", r.eval_kpi->sse_percent);
  js.end_object();
}

// One scenario with one controller, from the processes to the verdicts.
// Which run of how many: a line each off a terminal; on one, a status line the run's table row
// then replaces (run_hil clears it).
void announce(const eval::ScenarioSpec& spec, const std::string& controller, int run, int runs) {
  if (::isatty(2))
    std::fprintf(stderr, "\r\033[Khil: [%d/%d] %s with %s ...", run, runs, spec.name.c_str(), controller.c_str());
  else
    std::fprintf(stderr, "hil: [%d/%d] %s with %s ...\n", run, runs, spec.name.c_str(), controller.c_str());
  std::fflush(stderr);
}

RunOut hil_one(const HilOptions& o, const Models& m, const std::string& scenario_file,
               const eval::ScenarioSpec& spec, const std::string& controller, int rep) {
  const fs::path out = o.out;
  const std::string stem = fs::path(scenario_file).stem().string() + "_" + controller +
                           (o.repeat > 1 ? "_r" + std::to_string(rep + 1) : "");
  const fs::path dir = out / "runs" / stem;
  RunOut r = run_processes(o, scenario_file, controller, dir);
  r.scenario = spec.name;
  r.controller = controller;
  eval::Trace tr;
  if (r.ok) tr = read_run(o, m, spec, controller, dir, out / "traces" / (stem + ".csv"), r);
  if (r.ok && r.unsent > 0)
    r.fail(std::to_string(r.unsent) + " of " + std::to_string(r.engaged) + " engaged ticks sent no setpoint");
  r.guard_limit = m.guard.hold + m.cs.period;
  if (r.ok) {
    const std::string why = judge_guard(r.guard, o.expect_guard, m.baseline, m.guard.hold, m.cs.period);
    if (!why.empty()) r.fail(why);
  }
  if (r.ok && o.max_settle >= 0 && !(r.kpi.settle >= 0 && r.kpi.settle <= o.max_settle))
    r.fail_timing("settled " + (r.kpi.settle < 0 ? std::string("never") : eval::format_settle(r.kpi.settle) + " s") +
           ", over --max-settle " + eval::format_settle(o.max_settle) + " s");
  if (r.ok && !o.realtime && o.compare)
    compare_with_eval(o, m, spec, controller, tr, out / "traces" / (stem + "_eval.csv"), r);
  if (r.ok && o.realtime && o.compare_lockstep)
    compare_realtime_with_eval(o, m, spec, controller, tr, out / "traces" / (stem + "_eval.csv"), r);
  // A busy host may excuse a real-time run's timing verdicts, never its guarantees.
  r.excused = o.realtime && o.excuse_misses >= 0 && r.timing_failed && !r.other_failed &&
              r.misses > static_cast<uint64_t>(o.excuse_misses);
  return r;
}

void begin_json(const HilOptions& o, JsonWriter& js) {
  js.begin_object().field("mode", o.realtime ? "realtime" : "lockstep");
  js.field("timing", timing_mode(o));
  js.field("delay_ms", o.delay_ms).field("delay_compensation", o.compensate);
  js.field("host", o.host);
  js.field("well", o.well.well).field("artifact", o.well.artifact);
  js.field("daemon_config", o.daemon_config).field("plant_config", o.plant_config);
  js.field("tolerance_rad_s", o.tolerance);
  js.field("model_error", o.model_error);
  if (o.realtime && o.compare_lockstep) js.field("settle_tolerance_s", o.settle_tolerance);  // -1: not judged
  js.key("runs").begin_array();
}

}  // namespace

void check_hil_options(const HilOptions& o) {
  if (!o.wrap_daemon.empty() && o.realtime)
    throw InputError("--wrap-daemon", "only in lockstep: under a tool like valgrind no deadline can be kept");
  if (o.trace_only && (o.realtime || !o.compare))
    throw InputError("--trace-only", "needs the lockstep comparison with eval (not --realtime or --no-compare)");
  if (o.compare_lockstep && !o.realtime)
    throw InputError("--compare-lockstep", "only with --realtime (a lockstep run is compared with eval anyway)");
  if (o.repeat < 1 || o.repeat > 1000)
    throw InputError("--repeat", std::to_string(o.repeat) + " runs; give 1 to 1000");
  if (!o.inject_solver.empty() && o.compare)
    throw InputError("--inject-solver", "needs --no-compare: the in-process eval has no injected fault to compare with");
  if (!o.expect_guard.empty() && o.expect_guard != "stall" && o.expect_guard != "runaway")
    throw InputError("--expect-guard", "'" + o.expect_guard + "'; give stall or runaway");
  if (o.settle_tolerance != -1 && !(o.settle_tolerance > 0 && o.settle_tolerance < 60))
    throw InputError("--settle-tolerance", std::to_string(o.settle_tolerance) + " s; give a value in (0, 60)");
  plant::parse_model_error(o.model_error, "--model-error");  // refused before any run
}

HilVerdict run_hil(const HilOptions& o) {
  const Models m = load_models(o);
  // Every scenario read (and checked against --model-error) before the first run.
  std::vector<eval::ScenarioSpec> specs;
  std::vector<std::string> scenario_controllers;
  for (const auto& sf : o.scenarios) {
    scenario_controllers.emplace_back();
    specs.push_back(load_spec(o, sf, m.pm.drive.slew_limit, m.pm.string_length, scenario_controllers.back()));
  }
  fs::create_directories(fs::path(o.out) / "traces");
  JsonWriter js;
  begin_json(o, js);
  std::printf("hil: host %s\n", o.host.c_str());
  print_header(o);
  std::ostringstream csv;
  csv << kCsvHeader;
  bool all_ok = true, any_excused = false;
  const auto controllers_of = [&](std::size_t k) {
    std::vector<std::string> ctls = o.controllers;
    if (ctls.empty()) ctls.push_back(scenario_controllers[k].empty() ? "nmpc" : scenario_controllers[k]);
    return ctls;
  };
  int runs = 0, run = 0;
  for (std::size_t k = 0; k < o.scenarios.size(); ++k)
    runs += static_cast<int>(controllers_of(k).size()) * o.repeat;
  const bool tty = ::isatty(2);
  for (std::size_t k = 0; k < o.scenarios.size(); ++k) {
    const std::string& sf = o.scenarios[k];
    const eval::ScenarioSpec& spec = specs[k];
    for (const auto& c : controllers_of(k))
      for (int rep = 0; rep < o.repeat; ++rep) {
        announce(spec, c, ++run, runs);
        const auto clear = [tty] { if (tty) std::fprintf(stderr, "\r\033[K"); };  // gives way to the row
        RunOut r;
        try {
          r = hil_one(o, m, sf, spec, c, rep);
        } catch (...) {
          clear();
          throw;
        }
        clear();
        all_ok = print_row(o, r) && all_ok;
        any_excused = any_excused || r.excused;
        csv << csv_row(r);
        json_row(js, r);
      }
  }
  js.end_array().end_object();
  const fs::path out = o.out;
  write_file_atomic(out / "summary.csv", csv.str());
  write_file_atomic(out / "summary.json", js.str() + "\n");
  if (!o.json.empty()) write_file_atomic(o.json, js.str() + "\n");
  return !all_ok ? HilVerdict::Failed : any_excused ? HilVerdict::Excused : HilVerdict::Passed;
}

}  // namespace stickslip::hil
