#pragma once
// The control tick of stickslipd, bus-agnostic so tests can drive it with frames in memory.
// Three phases, as ros2_control splits a controller manager's cycle:
//   read    every pending frame -> receivers (E2E) -> observations -> state machine -> the
//           measurement
//   update  the controller for the mode: a law in place (SoftSpeed, impedance, stiff PI), or the
//           optimizer's job (NMPC, linear MPC) on the worker behind the deadline: its answer if
//           ready, else the shifted plan; SoftSpeed when that fails or in FALLBACK
//   write   SetpointGuard -> SpeedSetpoint (when engaged); ControllerStatus (every tick, every
//           mode), the ControllerHeartbeat and SupervisorStatus (10 Hz, and the latter on every
//           transition); telemetry and events are queued for the logging thread.
// The speed guard (supervisor/speed_guard.hpp) runs in read: on a trip the state machine goes to
// FALLBACK and the baseline law ([controller] baseline) replaces the driller's controller until
// the driller changes the target or disengages.
// Nothing here allocates, logs or blocks, apart from the bus calls and the solver hand-off
// (tests/daemon/test_stickslipd_core.cpp proves it with an operator-new counter and a seccomp
// syscall probe).
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

#include "stickslip/control/controller.hpp"
#include "stickslip/daemon/bus_io.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/controller_manager.hpp"
#include "stickslip/daemon/model_bank.hpp"
#include "stickslip/daemon/solve_job.hpp"
#include "stickslip/daemon/supervision.hpp"
#include "stickslip/daemon/supervisor/deadline_worker.hpp"
#include "stickslip/daemon/telemetry_row.hpp"
#include "stickslip/runtime/clock.hpp"
#include "stickslip/runtime/spsc_queue.hpp"

namespace stickslip::daemon {

struct EventRecord {
  double t;
  uint8_t from, to, reason;
};

struct CoreStats {
  uint64_t ticks = 0, misses = 0, busy = 0, solver_failures = 0, fallback_ticks = 0,
           setpoints_sent = 0, transitions = 0, model_switches = 0, mismatch_ticks = 0,
           guard_trips = 0;
};

// One tick's reading of the bus (the read phase's result).
struct TickInput {
  double t = 0;               // controller time [s] since the first tick
  control::Measurement m;     // torque compensated for the drive's acceleration if configured
  double motor_torque = 0;    // as received
  uint16_t status_word = 0;
  int64_t status_age_ns = 0;  // the newest TopDriveStatus's age (Bus::status_age_ns)
  supervisor::Mode mode = supervisor::Mode::Standby;
  bool plant_fresh = false;
};

// What the controller for the mode decided (the update phase's result).
struct TickCommand {
  double setpoint = 0;  // before the guard
  supervisor::Source source = supervisor::Source::Solver;
  bool engaged = false;  // ACTIVE or FALLBACK: a setpoint is sent
};

// The tick without the optimizer's type: it passes between the hardware interface (BusIo), the
// supervision (Supervision) and the controller manager (ControllerManager), in the order read,
// update, write, and owns what belongs to the tick itself: the setpoint in force, the clock, the
// counts and the queues to the logging thread.
class CoreBase {
 public:
  CoreBase(const CoreBase&) = delete;
  CoreBase& operator=(const CoreBase&) = delete;

  supervisor::Mode mode() const { return sup_.mode(); }
  const CoreStats& stats() const { return stats_; }
  proto::BusStats& bus_stats() { return io_.stats(); }
  const supervisor::SetpointGuard& guard() const { return sup_.setpoint_guard(); }
  int active_controller() const { return ctl_.kind(); }
  double last_setpoint() const { return sup_.setpoint_guard().last(); }
  bool setpoint_sent_last_tick() const { return sent_; }
  bool healthy() const { return healthy_; }
  // The model-bank member in use for the reported bit depth, and the model-mismatch monitor.
  int model_index() const { return ctl_.model_index(); }
  // The member the optimizer last answered with: model_index() once a switch has been made (it
  // may wait for the estimates to agree, OptimizerSolver); its depth is telemetry's model_depth.
  int model_in_use() const { return ctl_.model_in_use(); }
  double model_depth() const { return ctl_.model_depth(); }
  const control::MismatchMonitor& mismatch() const { return sup_.mismatch(); }
  const supervisor::SpeedGuard& speed_guard() const { return sup_.speed_guard(); }
  supervisor::Transition last_transition() const { return sup_.last_transition(); }

  runtime::SpscQueue<TelemetryRow, 4096>& telemetry() { return *telemetry_; }
  runtime::SpscQueue<EventRecord, 256>& events() { return *events_; }

 protected:
  // How a job handed to the optimizer ended by the deadline.
  enum class Exchange : uint8_t { Answered, Missed, Busy };

  CoreBase(const DaemonConfig& cfg, double drive_inertia, Bus& bus,
           std::array<control::Controller*, 5> laws, control::Controller& fallback,
           BankModels models);
  ~CoreBase();

  // read: frames -> receivers -> observations -> state machine -> the measurement.
  TickInput read(int64_t now_ns);
  // update, the parts without the optimizer. engage(): false when not engaged (STANDBY, FAULT).
  bool engage(const TickInput& in);
  bool runs_law() const noexcept { return ctl_.has_law(); }
  void track_law(const TickInput& in);
  double step_law(const TickInput& in);
  SolveJob job(const TickInput& in, bool track) const;
  void note_estimate(const SolveAnswer& ans) noexcept { ctl_.note_estimate(ans); }
  void on_tracking_answer(Exchange e, const SolveAnswer& ans);
  supervisor::Source on_optimizer_answer(Exchange e, const SolveAnswer& ans, int64_t wait_ns,
                                         double& u);
  TickCommand with_fallback(const TickInput& in, supervisor::Source src, double u);
  // write: guard -> SpeedSetpoint, ControllerStatus, heartbeat, telemetry row.
  void write(const TickInput& in, const TickCommand& cmd, int64_t now_ns, int64_t lateness_ns);

 private:
  void follow_driller();
  void choose_controller();
  void step_mode(double t, const supervisor::Observations& o);
  void send_setpoint(double u);
  void send_status(double t);
  void send_supervisor_status();
  void push_telemetry(const TickInput& in, supervisor::Source src, int64_t now_ns,
                      int64_t lateness_ns);
  double measured_delay(int64_t status_age_ns) noexcept;
  static constexpr double kAgeSmoothing = 1.0;  // [s] time constant of the status age's mean
  double age_mean_ = -1;                       // < 0: none yet

  const DaemonConfig& cfg_;
  double period_, drive_inertia_;
  BusIo io_;
  Supervision sup_;
  ControllerManager ctl_;
  std::unique_ptr<runtime::SpscQueue<TelemetryRow, 4096>> telemetry_;
  std::unique_ptr<runtime::SpscQueue<EventRecord, 256>> events_;
  CoreStats stats_;
  // the setpoint in force (what the drive decoded) now and a period before
  double sp_in_force_ = 0, prev_sp_in_force_ = 0;
  bool engaged_ = false, sent_ = false, healthy_ = false;
  uint64_t tick_no_ = 0;
  int64_t t0_ns_ = -1;
  int64_t last_tick_ns_ = -1;  // the last tick's time (a period none ran: see read())
};

// The tick with its optimizer: `Solver` is the concrete type the deadline worker runs
// (OptimizerSolver in stickslipd, FaultInjectingSolver with --inject-solver, fakes in tests).
template <class Solver>
class Core final : public CoreBase {
 public:
  // `laws[kind]` for SoftSpeed, impedance, stiff PI (null for the kinds the optimizer runs: NMPC,
  // LINEAR_MPC); `fallback` is the SoftSpeed instance used when the optimizer does not deliver.
  // Everything but the solver is owned by the caller.
  // `models`: the NMPC's model-bank members (empty: one model, no mismatch check).
  Core(const DaemonConfig& cfg, double drive_inertia, Bus& bus,
       std::array<control::Controller*, 5> laws, control::Controller& fallback,
       std::shared_ptr<Solver> solver, BankModels models = {})
      : CoreBase(cfg, drive_inertia, bus, laws, fallback, std::move(models)),
        worker_(std::move(solver)) {}
  ~Core() { worker_.stop(std::chrono::milliseconds(200)); }

  // One tick. now_ns: the tick's time on the daemon's clock (CLOCK_MONOTONIC in real time,
  // simulated time in lockstep), used for frame freshness and the controllers' t;
  // deadline_ns: CLOCK_MONOTONIC time by which the optimizer must have answered (in real time
  // the tick's due time + budget; in lockstep generous, so runs are deterministic).
  void tick(int64_t now_ns, int64_t deadline_ns, int64_t lateness_ns) {
    const int64_t wall_start = runtime::now_ns();
    const TickInput in = read(now_ns);
    write(in, update(in, deadline_ns, wall_start), now_ns, lateness_ns);
  }

 private:
  // update: the controller for the mode (the law in place, or the optimizer's job behind the
  // deadline), then the fallback.
  TickCommand update(const TickInput& in, int64_t deadline_ns, int64_t wall_start) {
    using supervisor::Mode;
    using supervisor::Source;
    SolveAnswer ans;
    if (!engage(in)) {  // no setpoint; keep the selected controller's estimator converging
      if (in.mode == Mode::Standby && in.plant_fresh) {
        if (runs_law()) track_law(in);
        else if (solve_by_deadline(job(in, true), deadline_ns, ans) == Exchange::Answered)
          note_estimate(ans);
      }
      return {};
    }
    double u = last_setpoint();
    if (runs_law()) return with_fallback(in, Source::Solver, step_law(in));
    if (in.mode == Mode::Fallback) {
      // FALLBACK: SoftSpeed drives; the optimizer only tracks (its estimator follows what is
      // applied). Tracking answered in time, tick after tick, is the sign that the worker is
      // healthy again; the optimizer then restarts bumplessly (reset) on the way back to ACTIVE.
      on_tracking_answer(solve_by_deadline(job(in, true), deadline_ns, ans), ans);
      return with_fallback(in, Source::Fallback, u);
    }
    const Exchange e = solve_by_deadline(job(in, false), deadline_ns, ans);
    const Source src = on_optimizer_answer(e, ans, deadline_ns - wall_start, u);
    return with_fallback(in, src, u);
  }

  // The hand-off to the worker: post the job, take the answer if it is there by the deadline.
  Exchange solve_by_deadline(const SolveJob& j, int64_t deadline_ns, SolveAnswer& ans) noexcept {
    if (worker_.post(j, deadline_ns) == supervisor::DeadlineWorker<Solver>::Post::Busy)
      return Exchange::Busy;
    return worker_.wait_answer(deadline_ns, ans) ? Exchange::Answered : Exchange::Missed;
  }

  supervisor::DeadlineWorker<Solver> worker_;
};

}  // namespace stickslip::daemon
