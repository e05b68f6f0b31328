#pragma once
// stickslipd's configuration: the rig and daemon settings of config/stickslipd.toml (the bus,
// the loop's budget and fallback, real-time options, the setpoint limits, the speed guard), and
// what is derived for the well given on the command line (well_inputs.hpp): the controllers'
// settings, the default law and the guard's baseline, each with where it came from. Every key
// is validated and unknown keys are refused, naming the key.
#include <filesystem>
#include <string>

#include "stickslip/control/controller.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/mismatch.hpp"
#include "stickslip/daemon/supervisor/phase_lock.hpp"
#include "stickslip/daemon/supervisor/speed_guard.hpp"
#include "stickslip/daemon/supervisor/state_machine.hpp"
#include "stickslip/daemon/well_inputs.hpp"
#include "stickslip/runtime/realtime.hpp"

namespace stickslip::daemon {

// The law the speed guard hands over to when it leaves the optimizer, where neither the command
// line nor [controller] baseline names one and the artifact has no tuned baseline.
inline constexpr const char* kDefaultBaseline = "impedance";

struct DaemonConfig {
  std::filesystem::path well;         // the well file (--well)
  std::filesystem::path artifact;     // its reduced model (reduced_model.toml of --artifact)
  std::filesystem::path bank;         // the artifact directory when it holds a model bank (bank.toml)
  double bank_hysteresis = 0.1;       // of a neighbour spacing: the depth must pass the midpoint by it
  bool bank_track_neighbours = true;  // the members next to the one in use track every tick
  double bank_switch_agreement = 0.5; // rad/s: a switch to a tracking member waits for its estimate
  double bank_switch_wait = 5.0;      // s: ... to come this close to the one in use, at most this long
  std::filesystem::path controllers;  // controller settings (controllers_source, well_inputs.hpp)
  std::string controllers_why;        // why that file
  control::ControllerSettings settings;
  std::string interface_name = "vcan0";
  double budget = 0.010;           // s after the tick's due time by which the setpoint is out
  int max_shifts = 3;              // misses in a row bridged by the shifted plan
  supervisor::StateMachineConfig sm;  // miss_limit = max_shifts + 1
  double bad_frame_window = 0.2;   // s; a burst is more than half the frames in it rejected
  int controller = 0;              // default ControllerKind (proto numbering)
  std::string controller_from;     // where it came from (logged at start)
  double target = 0;               // default target until the driller sends one [rad/s]
  // The estimator counts as diverged when its bit-speed variance exceeds this many times its
  // converged variance at the operating point (docs/daemon.md "Estimator divergence").
  double max_bit_variance_growth = 25.0;
  bool torque_compensation = false;// drive reports motor torque: subtract J * d(setpoint)/dt
  runtime::RealtimeOptions rt;
  bool phase_lock = true;          // real time: wake phase_lock.margin after the plant's status
  supervisor::PhaseLockConfig phase;
  // Real time: the loop delay the MPCs predict over is the controllers' configured [controller]
  // delay (the rig's own) plus, measured at each tick, the status frame's age, plus
  // drive_latency: from sending a setpoint to the drive acting on it. Off: neither is added.
  bool delay_compensation = true;
  double drive_latency = 0.0;      // [s]
  std::filesystem::path telemetry; // CSV per tick ("" = none)
  control::Limits limits;          // omega_max, torque_max from the settings; slew here
  double omega_min = 0.0;
  // Model mismatch (control/mismatch.hpp): reported in ControllerStatus and telemetry; with
  // mismatch_fallback an optimizer in use hands over to the impedance law while it is raised.
  control::MismatchConfig mismatch;
  bool mismatch_fallback = false;
  // The speed guard ([guard], speed_guard.hpp) and the law it hands over to ([controller]
  // baseline: a law run in the tick, ControllerKind numbering).
  supervisor::SpeedGuardConfig guard;
  int baseline = 0;
  std::string baseline_from;
  // No reduced model (stickslipd --no-model): the laws only; a law the driller asks for that
  // needs the model is replaced by `baseline`.
  bool no_model = false;
  double period() const { return settings.period; }
};

// `file` is stickslipd.toml; paths in it are relative to its directory. The controllers'
// settings: w.controllers, else the artifact's controllers.toml, else the controllers.toml
// beside `file`, derived for the well. The default law: [controller] default, else the
// settings' default_law. The guard's baseline: [controller] baseline, else the artifact's best
// tuned baseline (closed_loop.json), else kDefaultBaseline. The artifact itself is not read
// here (load_well_artifact).
// With w.no_model (a well commissioning refused) no artifact is read and the controllers come
// from the file beside `file`; apply_no_model() then settles the default law.
DaemonConfig load_daemon_config(const std::filesystem::path& file, const WellInputs& w);

// The NMPC and the linear MPC run on the well's reduced model; the laws need none.
bool needs_model(int kind);

// Without a model (c.no_model), after every override of the default law and the baseline: a
// default law that needs the model becomes the guard's baseline, said so in controller_from.
void apply_no_model(DaemonConfig& c);

}  // namespace stickslip::daemon
