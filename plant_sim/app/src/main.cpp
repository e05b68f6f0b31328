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
#include "stickslip/proto/lockstep.hpp"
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

// What a run is made of, from the configs and the command line: the rig, the plant, the scenario.
struct RunSetup {
  std::string ifname;
  rig::RigConfig rc;
  bool lockstep = false;
  plant::SimOptions sopt;
  plant::Model model;
  std::shared_ptr<const plant::WellAtDepth> well;  // the string at other bit depths
  rig::Scenario sc;
};

// The scenario's controller replaced by --controller (the first event gets one if it has none).
void set_controller(rig::Scenario& sc, const std::string& name) {
  const int k = proto::controller_kind(name);
  if (k < 0) throw InputError("--controller", "unknown controller '" + name + "'");
  for (auto& e : sc.events)
    if (e.controller) e.controller = k;
  if (sc.events.empty() || !sc.events.front().controller) {
    rig::Event e;
    e.controller = k;
    sc.events.insert(sc.events.begin(), e);
  }
}

RunSetup load_run(const Args& a) {
  // plant_sim.toml holds the rig only; the well comes from --well (one file per well).
  rig::PlantSimConfig pc;
  if (!a.config.empty()) pc = rig::load_plant_sim_config(ConfigDoc::load(a.config).root());
  RunSetup r;
  r.ifname = a.interface_name.empty() ? pc.interface_name : a.interface_name;
  r.rc = pc.rig;
  r.lockstep = a.lockstep || pc.mode == "lockstep";
  const ConfigDoc wdoc = ConfigDoc::load(a.well);
  const plant::WellConfig wcfg = plant::load_well_config(wdoc.root());
  r.sopt = plant::load_sim_options(wdoc.root());
  if (!a.scenario.empty()) {
    r.sc = rig::load_scenario(a.scenario);
  } else {
    r.sc.name = "service";
    r.sc.duration = 1e12;
  }
  const plant::ModelError err = plant::parse_model_error(a.model_error, "--model-error");
  rig::check_model_error(err, r.sc, "--model-error");
  r.model = plant::apply_model_error(plant::build_model(wcfg), err);
  r.well = plant::well_at_depth(wcfg);
  set_torque_sensor(r.model, err, r.sc, r.rc);
  if (a.duration > 0) r.sc.duration = a.duration;
  if (!a.controller.empty()) set_controller(r.sc, a.controller);
  if (a.sensor_delay_ms >= 0) r.sc.sensor_delay = 1e-3 * a.sensor_delay_ms;
  if (a.actuation_delay_ms >= 0) r.sc.actuation_delay = 1e-3 * a.actuation_delay_ms;
  if (r.sc.sensor_delay) plant::check_delay("--sensor-delay", *r.sc.sensor_delay);
  if (r.sc.actuation_delay) plant::check_delay("--actuation-delay", *r.sc.actuation_delay);
  return r;
}

// The rig's side of the bus: what it sends each step, and when.
class RigBus {
 public:
  RigBus(rig::Rig& rig, proto::CanSocket& sock, const rig::RigConfig& rc, bool lockstep)
      : rig_(rig), sock_(sock), driller_period_(rc.driller_period), lockstep_(lockstep) {}
  // The heartbeat (real time: every 0.1 s) and the driller panel (every period, or on a change).
  void periodic() {
    const double t = rig_.time();
    if (!lockstep_ && t >= next_hb_ - 1e-6) {
      sock_.send(rig_.heartbeat_frame());
      next_hb_ = t + 0.1;
    }
    can_frame d;
    if (t >= next_drill_ - 1e-6 || rig_.driller_changed()) {
      if (rig_.driller_frame(d)) sock_.send(d);
      next_drill_ = t + driller_period_;
    }
  }
  void publish() {
    const int n = rig_.status_frames(out_);
    for (int i = 0; i < n; ++i) sock_.send(out_[i]);
  }
  // Lockstep: the PlantHeartbeat closes every period (after the status frames): it is the
  // controller's tick trigger, so a muted TopDriveStatus (fault injection) is noticed there.
  void close_period() { sock_.send(rig_.heartbeat_frame()); }
  void restart_schedule() { next_drill_ = next_hb_ = 0; }

 private:
  rig::Rig& rig_;
  proto::CanSocket& sock_;
  double driller_period_;
  bool lockstep_;
  double next_hb_ = 0, next_drill_ = 0;
  can_frame out_[rig::Rig::kMaxStatusFrames];
};

// Real time: causal, as a drive acts on a setpoint at its next cycle after it arrives: at the
// wake-up T_k+1 the plant steps [t_k, t_k+1] with the setpoints taken at t_k, publishes the
// status of t_k+1 and only then takes what arrived in (T_k, T_k+1] (the bus read after the
// step), which acts from t_k+1. (Reading before the step let a setpoint that came at T_k + 3 ms
// act from t_k: a loop delay of 0 in plant time.) The watchdog still counts from the arrival.
int run_realtime(rig::Rig& rig, RigBus& bus, proto::CanSocket& sock, double rate_hz, TruthLog& log,
                 runtime::LatencyHistogram& late) {
  int rc = 0;
  proto::RxFrame rx;
  const double dt = 1.0 / rate_hz;
  runtime::FixedRateLoop loop(static_cast<int64_t>(1e9 * dt));
  rig.set_receive_window(dt);
  while (!g_stop && !rig.finished()) {
    const runtime::Tick t = loop.wait_next();
    late.record(t.lateness_ns);
    if (!rig.advance(dt)) rc = 3;
    bus.periodic();
    bus.publish();
    sock.flush();
    while (sock.recv(rx) == proto::IoResult::Ok) rig.on_frame(rx.frame);
    log.push(Row{rig.sample(), t.lateness_ns, t.due_ns});
  }
  return rc;
}

// Lockstep (the handshake: proto/lockstep.hpp): one control period per ControllerStatus, in 1/rate_hz substeps (as `stickslip eval`
// steps it). The initial state is published until the controller's first tick.
int run_lockstep(rig::Rig& rig, RigBus& bus, proto::CanSocket& sock, const rig::RigConfig& rcfg,
                 double timeout_s, TruthLog& log) {
  int rc = 0;
  proto::RxFrame rx;
  const int sub = std::max(1, static_cast<int>(std::lround(rcfg.control_period * rcfg.rate_hz)));
  const double dt = rcfg.control_period / sub;
  bus.periodic();
  bus.publish();
  bus.close_period();
  log.push(Row{rig.sample(), 0});
  double silent = 0;
  bool ever_ticked = false;
  while (!g_stop && !rig.finished()) {
    if (!sock.wait(10)) {
      silent += 0.01;
      if (silent >= timeout_s) {
        std::fprintf(stderr, "plant_sim: no ControllerStatus for %.1f s in lockstep; stopping\n", timeout_s);
        return 4;
      }
      // Nobody ticking yet: offer the start state again every 0.5 s (start stickslipd first, so
      // it takes the first one).
      if (!ever_ticked && std::fmod(silent, 0.5) < 0.0099) {
        bus.restart_schedule();
        bus.periodic();
        bus.publish();
        bus.close_period();
      }
      continue;
    }
    silent = 0;
    bool tick = false;
    while (sock.recv(rx) == proto::IoResult::Ok) {
      if (proto::lockstep::ends_tick(rx.frame))  // proto/lockstep.hpp
        tick = true;
      else
        rig.on_frame(rx.frame);
    }
    if (!tick) continue;
    ever_ticked = true;
    for (int i = 0; i < sub; ++i)
      if (!rig.advance(dt)) rc = 3;
    bus.periodic();
    bus.publish();
    bus.close_period();
    sock.flush();
    log.push(Row{rig.sample(), 0});
  }
  return rc;
}

void report(rig::Rig& rig, proto::CanSocket& sock, const TruthLog& log,
            const proto::BusLog* bus_log, const runtime::LatencyHistogram& late, bool lockstep) {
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
}

int run(const Args& a) {
  RunSetup r = load_run(a);
  rig::Rig rig(r.model, r.sopt, r.rc, r.sc, r.well);
  proto::CanSocket sock;
  // The frames the DBC lists PLANT_SIM as a receiver of: setpoints, the heartbeat, and the
  // controller's status (in lockstep, the end of its tick).
  if (std::string e = sock.open(r.ifname, proto::rx::kPlantSim); !e.empty()) throw InputError(r.ifname, e);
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
               r.model.name.c_str(), a.well.c_str(), r.ifname.c_str(), r.lockstep ? "lockstep" : "real time",
               r.rc.rate_hz, 1e3 * rig.delays().sensor, 1e3 * rig.delays().actuation,
               r.sc.name.c_str(), r.sc.duration);
  RigBus bus(rig, sock, r.rc, r.lockstep);
  const int rc = r.lockstep ? run_lockstep(rig, bus, sock, r.rc, a.lockstep_timeout, log)
                            : run_realtime(rig, bus, sock, r.rc.rate_hz, log, late);
  report(rig, sock, log, bus_log.get(), late, r.lockstep);
  return rc;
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
