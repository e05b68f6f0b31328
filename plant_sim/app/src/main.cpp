// plant_sim: the rig simulator on the bus. The full-order plant from the well config behind a
// drive with a setpoint watchdog; publishes TopDriveStatus and SimTruth at [rig] rate_hz,
// PlantHeartbeat at 10 Hz and (as the HIL driller panel) DrillerCommand from the scenario.
//   real time: paced by CLOCK_MONOTONIC with absolute sleeps; lateness measured and reported;
//              causal: a setpoint acts from the first step after it arrived (read after the
//              step; about one 10 ms step of loop delay in plant time);
//   lockstep:  advances one control period per ControllerStatus frame from stickslipd (which
//              it sends at the end of every tick, after the setpoint): deterministic, as fast as
//              both processes can go.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/plant/dynamics.hpp"
#include "stickslip/plant/model_error.hpp"
#include "stickslip/plant/simulator.hpp"
#include "stickslip/proto/bus_log.hpp"
#include "stickslip/proto/can_socket.hpp"
#include "stickslip/proto/controller_names.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/rig/rig.hpp"
#include "stickslip/runtime/clock.hpp"
#include "stickslip/runtime/fixed_rate.hpp"
#include "stickslip/runtime/histogram.hpp"
#include "stickslip/runtime/periodic_thread.hpp"
#include "stickslip/runtime/realtime.hpp"
#include "stickslip/runtime/spsc_queue.hpp"

namespace fs = std::filesystem;
using namespace stickslip;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Args {
  std::string config, well, scenario, interface_name, csv, log_dir, controller;
  std::string bus_log;  // --bus-log: candump-format log of this process's frames
  std::string model_error;  // --model-error: the plant unlike the well (plant/model_error.hpp)
  bool lockstep = false;
  double duration = 0;  // 0: the scenario's (or forever without a scenario)
  double lockstep_timeout = 5.0;
  double sensor_delay_ms = -1, actuation_delay_ms = -1;  // < 0: the config's / scenario's
  int fifo = 0, cpu = -1;
  bool quiet = false;
};

struct Row {
  rig::RigSample s;
  int64_t lateness_ns;
  int64_t due_ns = 0;  // the step's CLOCK_MONOTONIC due time (real time); 0 in lockstep
};

class TruthLog {
 public:
  explicit TruthLog(const std::string& path) {
    if (path.empty()) return;
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw InputError(path, "cannot open for writing");
    std::fputs("t,setpoint,command,top_drive_speed,motor_torque,surface_torque,bit_speed,"
               "bit_torque,status_word,lateness_us,unix_time\n", f_);
    // unix_time: the step's due time on CLOCK_REALTIME, to line up with candump and stickslipd.
    unix_offset_s_ = runtime::realtime_offset_s();
    q_ = std::make_unique<runtime::SpscQueue<Row, 8192>>();
    th_.start([this] { drain(); }, std::chrono::milliseconds(50));
  }
  ~TruthLog() {
    th_.stop();
    if (f_) std::fclose(f_);
  }
  void push(const Row& r) noexcept {
    if (q_) q_->try_push(r);
  }
  uint64_t dropped() const { return q_ ? q_->dropped() : 0; }

 private:
  void drain() {
    Row r;
    while (q_->try_pop(r))
      std::fprintf(f_, "%.4f,%.6g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%u,%.1f,%.6f\n", r.s.t, r.s.setpoint,
                   r.s.command, r.s.top_drive_speed, r.s.motor_torque, r.s.surface_torque,
                   r.s.bit_speed, r.s.bit_torque, unsigned{r.s.status_word},
                   static_cast<double>(r.lateness_ns) / 1e3,
                   r.due_ns ? 1e-9 * static_cast<double>(r.due_ns) + unix_offset_s_ : std::nan(""));
    std::fflush(f_);
  }
  std::FILE* f_ = nullptr;
  double unix_offset_s_ = 0;
  std::unique_ptr<runtime::SpscQueue<Row, 8192>> q_;
  runtime::PeriodicThread th_;
};

// The sensor's bias is a fraction of the steady torque at the scenario's last target (its
// start speed without one), on the changed plant.
void set_torque_sensor(const plant::Model& m, const plant::ModelError& e, const rig::Scenario& sc,
                       rig::RigConfig& rc) {
  double target = sc.start_speed;
  for (const rig::Event& ev : sc.events)
    if (ev.target) target = *ev.target;
  rc.torque_sensor_gain = e.sensor_scale;
  rc.torque_sensor_bias = e.sensor_bias * std::abs(plant::steady_torque(m, m.nominal, target));
}

int run(const Args& a) {
  // plant_sim.toml holds the rig only; the well comes from --well (one file per well).
  rig::PlantSimConfig pc;
  if (!a.config.empty()) {
    const ConfigDoc doc = ConfigDoc::load(a.config);
    pc = rig::load_plant_sim_config(doc.root());
  }
  std::string ifname = pc.interface_name;
  rig::RigConfig rc = pc.rig;
  const std::string mode = pc.mode;
  const fs::path well_path = a.well;
  if (!a.interface_name.empty()) ifname = a.interface_name;
  const bool lockstep = a.lockstep || mode == "lockstep";

  const ConfigDoc wdoc = ConfigDoc::load(well_path);
  const plant::WellConfig wcfg = plant::load_well_config(wdoc.root());
  const plant::SimOptions sopt = plant::load_sim_options(wdoc.root());
  rig::Scenario sc;
  if (!a.scenario.empty()) {
    sc = rig::load_scenario(a.scenario);
  } else {
    sc.name = "service";
    sc.duration = 1e12;
  }
  const plant::ModelError err = plant::parse_model_error(a.model_error, "--model-error");
  rig::check_model_error(err, sc, "--model-error");
  const plant::Model model = plant::apply_model_error(plant::build_model(wcfg), err);
  // The string at other bit depths, for a scenario's bit_depth events (the string is drilled).
  const std::shared_ptr<const plant::WellAtDepth> well = plant::well_at_depth(wcfg);
  set_torque_sensor(model, err, sc, rc);
  if (a.duration > 0) sc.duration = a.duration;
  if (!a.controller.empty()) {
    const int k = proto::controller_kind(a.controller);
    if (k < 0) throw InputError("--controller", "unknown controller '" + a.controller + "'");
    for (auto& e : sc.events)
      if (e.controller) e.controller = k;
    if (sc.events.empty() || !sc.events.front().controller) {
      rig::Event e;
      e.controller = k;
      sc.events.insert(sc.events.begin(), e);
    }
  }

  if (a.sensor_delay_ms >= 0) sc.sensor_delay = 1e-3 * a.sensor_delay_ms;
  if (a.actuation_delay_ms >= 0) sc.actuation_delay = 1e-3 * a.actuation_delay_ms;
  if (sc.sensor_delay) plant::check_delay("--sensor-delay", *sc.sensor_delay);
  if (sc.actuation_delay) plant::check_delay("--actuation-delay", *sc.actuation_delay);
  rig::Rig rig(model, sopt, rc, sc, well);
  proto::CanSocket sock;
  // The frames the DBC lists PLANT_SIM as a receiver of: setpoints, the heartbeat, and the
  // controller's status (in lockstep, the end of its tick).
  if (std::string e = sock.open(ifname, proto::rx::kPlantSim); !e.empty()) throw InputError(ifname, e);
  std::unique_ptr<proto::BusLog> bus_log;
  if (!a.bus_log.empty()) bus_log = std::make_unique<proto::BusLog>(sock, a.bus_log);

  runtime::RealtimeOptions ro;
  ro.fifo_priority = a.fifo;
  ro.cpu = a.cpu;
  for (const auto& w : runtime::apply_realtime(ro).warnings)
    std::fprintf(stderr, "plant_sim: warning: %s\n", w.c_str());

  TruthLog log(a.csv);
  runtime::LatencyHistogram late;
  std::fprintf(stderr,
               "plant_sim: %s (%s) on %s, %s, %.0f Hz status, delay sensor %g ms + actuation %g ms, "
               "scenario '%s' (%.1f s)\n",
               model.name.c_str(), well_path.c_str(), ifname.c_str(), lockstep ? "lockstep" : "real time",
               rc.rate_hz, 1e3 * rig.delays().sensor, 1e3 * rig.delays().actuation,
               sc.name.c_str(), sc.duration);

  can_frame out[rig::Rig::kMaxStatusFrames];
  auto publish = [&] {
    const int n = rig.status_frames(out);
    for (int i = 0; i < n; ++i) sock.send(out[i]);
  };
  double next_hb = 0, next_drill = 0;
  auto periodic = [&] {
    const double t = rig.time();
    if (!lockstep && t >= next_hb - 1e-6) {
      sock.send(rig.heartbeat_frame());
      next_hb = t + 0.1;
    }
    can_frame d;
    if (t >= next_drill - 1e-6 || rig.driller_changed()) {
      if (rig.driller_frame(d)) sock.send(d);
      next_drill = t + rc.driller_period;
    }
  };
  int rc_exit = 0;
  proto::RxFrame rx;
  if (!lockstep) {
    const double dt = 1.0 / rc.rate_hz;
    runtime::FixedRateLoop loop(static_cast<int64_t>(1e9 * dt));
    // Causal, as a drive acts on a setpoint at its next cycle after it arrives: at the wake-up
    // T_k+1 the plant steps [t_k, t_k+1] with the setpoints taken at t_k, publishes the status
    // of t_k+1 and only then takes what arrived in (T_k, T_k+1] (the bus read after the step),
    // which acts from t_k+1. (Reading before the step let a setpoint that came at T_k + 3 ms act
    // from t_k: a loop delay of 0 in plant time.) The watchdog still counts from the arrival.
    rig.set_receive_window(dt);
    while (!g_stop && !rig.finished()) {
      const runtime::Tick t = loop.wait_next();
      late.record(t.lateness_ns);
      if (!rig.advance(dt)) rc_exit = 3;
      periodic();
      publish();
      sock.flush();
      while (sock.recv(rx) == proto::IoResult::Ok) rig.on_frame(rx.frame);
      log.push(Row{rig.sample(), t.lateness_ns, t.due_ns});
    }
  } else {
    // Lockstep: one control period per ControllerStatus. The initial state is published until
    // the controller's first tick.
    // The plant advances in 1/rate_hz substeps (as `stickslip eval` steps it) per tick.
    const int sub = std::max(1, static_cast<int>(std::lround(rc.control_period * rc.rate_hz)));
    const double dt = rc.control_period / sub;
    // In lockstep the PlantHeartbeat closes every period (after the status frames): it is the
    // controller's tick trigger, so a muted TopDriveStatus (fault injection) is noticed there.
    auto close_period = [&] { sock.send(rig.heartbeat_frame()); };
    periodic();
    publish();
    close_period();
    log.push(Row{rig.sample(), 0});
    double silent = 0;
    bool ever_ticked = false;
    while (!g_stop && !rig.finished()) {
      if (!sock.wait(10)) {
        silent += 0.01;
        if (silent >= a.lockstep_timeout) {
          std::fprintf(stderr, "plant_sim: no ControllerStatus for %.1f s in lockstep; stopping\n",
                       a.lockstep_timeout);
          rc_exit = 4;
          break;
        }
        // Nobody ticking yet: offer the start state again every 0.5 s (start stickslipd
        // first, so it takes the first one).
        if (!ever_ticked && std::fmod(silent, 0.5) < 0.0099) {
          next_drill = next_hb = 0;
          periodic();
          publish();
          close_period();
        }
        continue;
      }
      silent = 0;
      bool tick = false;
      while (sock.recv(rx) == proto::IoResult::Ok) {
        if ((rx.frame.can_id & CAN_SFF_MASK) == proto::ControllerStatus::kId)
          tick = true;
        else
          rig.on_frame(rx.frame);
      }
      if (!tick) continue;
      ever_ticked = true;
      for (int i = 0; i < sub; ++i)
        if (!rig.advance(dt)) rc_exit = 3;
      periodic();
      publish();
      close_period();
      sock.flush();
      log.push(Row{rig.sample(), 0});
    }
  }
  const auto& st = rig.stats();
  std::fprintf(stderr,
               "plant_sim: stopped at t = %.2f s; setpoints used %llu, rx rejected %llu, "
               "tx %llu (dropped %llu)%s\n",
               rig.time(), static_cast<unsigned long long>(rig.setpoints_used()),
               static_cast<unsigned long long>(st.rx_rejected()),
               static_cast<unsigned long long>(sock.stats().tx_frames),
               static_cast<unsigned long long>(sock.stats().tx_dropped),
               log.dropped() ? " (telemetry rows dropped)" : "");
  if (bus_log) std::fprintf(stderr, "plant_sim: %s\n", bus_log->summary().c_str());
  if (!lockstep && late.count() > 0)
    std::fprintf(stderr, "plant_sim: lateness p50 %.0f us, p99 %.0f us, max %.0f us over %llu ticks\n",
                 static_cast<double>(late.percentile(50)) / 1e3,
                 static_cast<double>(late.percentile(99)) / 1e3,
                 static_cast<double>(late.max()) / 1e3,
                 static_cast<unsigned long long>(late.count()));
  return rc_exit;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"plant_sim: the drill-string rig simulator on the CAN bus"};
  Args a;
  app.add_option("--config", a.config, "the rig settings (TOML), e.g. config/plant_sim.toml")
      ->check(CLI::ExistingFile);
  app.add_option("--well", a.well, "the well file, e.g. config/deviated-3000m.toml")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--scenario", a.scenario, "scenario file (config/scenarios/*.toml)")
      ->check(CLI::ExistingFile);
  app.add_option("--interface", a.interface_name, "CAN interface (default: [bus] interface, vcan0)");
  app.add_option("--controller", a.controller,
                 "driller panel: request this controller instead of the scenario's");
  app.add_flag("--lockstep", a.lockstep, "advance one control period per controller tick");
  app.add_option("--duration", a.duration, "simulated seconds (default: the scenario's)");
  app.add_option("--lockstep-timeout", a.lockstep_timeout, "lockstep: give up after this silence [s]");
  app.add_option("--sensor-delay", a.sensor_delay_ms,
                 "status frames report the state this long before [ms] (overrides [rig] and the scenario)");
  app.add_option("--actuation-delay", a.actuation_delay_ms,
                 "a setpoint takes effect this long after it arrives [ms] (overrides [rig] and the scenario)");
  app.add_option("--model-error", a.model_error,
                 "run a plant unlike the well, KEY=VALUE[,...]: length, stiffness, wall_mu, bit_mu, "
                 "bit_p, wob, sensor_bias (of the steady torque), sensor_gain, drive_gain, drive_inertia "
                 "(docs/eval/model-error.md)");
  app.add_option("--csv", a.csv, "write simulator truth per step to this CSV");
  app.add_option("--log-dir", a.log_dir, "directory for the truth CSV (truth.csv) if --csv is not given");
  app.add_option("--bus-log", a.bus_log,
                 "write every frame sent and received to FILE (candump -L format, canplayer reads it)");
  app.add_option("--fifo", a.fifo, "SCHED_FIFO priority (warns if not permitted)");
  app.add_option("--cpu", a.cpu, "pin to this CPU (warns if not permitted)");
  app.footer(
      "Examples (from the repository root, on vcan0 with stickslipd running, e.g. both inside\n"
      "tools/vcan-run; `stickslip hil` starts the pair itself):\n"
      "  build/bin/plant_sim --config config/plant_sim.toml --well config/thesis-1200m.toml \\\n"
      "      --scenario config/scenarios/step-7-10.toml --csv truth.csv\n"
      "  build/bin/plant_sim --config config/plant_sim.toml --well config/deviated-3000m.toml \\\n"
      "      --scenario config/scenarios/cure.toml --lockstep --bus-log plant_sim.bus.log   # with stickslipd --lockstep\n"
      "  build/bin/plant_sim --config config/plant_sim.toml --well config/thesis-1200m.toml \\\n"
      "      --scenario config/scenarios/faults.toml --controller softspeed --fifo 80 --cpu 1\n"
      "  build/bin/plant_sim --config config/plant_sim.toml --well config/thesis-1200m.toml \\\n"
      "      --scenario config/scenarios/cure.toml --lockstep --sensor-delay 20 --actuation-delay 20   # a 40 ms loop delay\n"
      "  build/bin/plant_sim --config config/plant_sim.toml --well config/thesis-1200m.toml \\\n"
      "      --scenario config/scenarios/cure.toml --lockstep --model-error length=1.3   # the string 30 % longer");
  CLI11_PARSE(app, argc, argv);
  if (a.csv.empty() && !a.log_dir.empty()) a.csv = (fs::path(a.log_dir) / "truth.csv").string();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const int rc = run(a);
    if (const std::string note = plant::integrator_note(); !note.empty())
      std::fprintf(stderr, "plant_sim: note: %s\n", note.c_str());
    return rc;
  } catch (const InputError& e) {
    std::fprintf(stderr, "plant_sim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plant_sim: error: %s\n", e.what());
    return 1;
  }
}
