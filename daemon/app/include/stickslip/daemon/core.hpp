#pragma once
// The control tick of stickslipd, bus-agnostic so tests can drive it with frames in memory:
//   phase 1 (tick start): read every pending frame -> receivers (E2E) -> observations ->
//            state machine -> the measurement -> hand the optimizer its job (NMPC, linear
//            MPC) or run the law in place (SoftSpeed, impedance, stiff PI)
//   phase 2 (by the deadline): the optimizer's answer if ready, else the shifted plan, else
//            SoftSpeed -> SetpointGuard -> SpeedSetpoint; then ControllerStatus (every tick,
//            every mode) and the ControllerHeartbeat (10 Hz); telemetry and events are queued
//            for the logging thread.
// Nothing here allocates, logs or blocks, apart from the bus calls and the solver hand-off
// (tests/daemon/test_stickslipd_core.cpp proves it with an operator-new counter and a seccomp
// syscall probe).
#include <linux/can.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "stickslip/control/baselines.hpp"
#include "stickslip/control/controller.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/proto/bus_stats.hpp"
#include "stickslip/runtime/deadline_worker.hpp"
#include "stickslip/runtime/fallback.hpp"
#include "stickslip/runtime/spsc_queue.hpp"
#include "stickslip/runtime/state_machine.hpp"

namespace stickslip::daemon {

// The bus as the tick sees it. recv: non-blocking, false when nothing is pending.
class Bus {
 public:
  virtual ~Bus() = default;
  virtual bool recv(can_frame& f) noexcept = 0;
  virtual void send(const can_frame& f) noexcept = 0;
  virtual void flush() noexcept {}
  // From the arrival of the last TopDriveStatus to the last SpeedSetpoint sent (0 if unknown).
  virtual int64_t setpoint_latency_ns() const noexcept { return 0; }
};

struct SolveJob {
  control::Measurement m;
  double t = 0, target = 0, setpoint_in_force = 0;
  int kind = 0;
  bool reset = false;
  bool track = false;  // not engaged: update the estimator only (Controller::track)
  double prev_setpoint_in_force = 0;  // the one a period before setpoint_in_force
};
struct SolveAnswer {
  runtime::Plan plan;
  uint32_t flags = 0;
  double bit_speed = 0, bit_variance = 0;
};

// Injected solver faults (tests; `--inject-solver KIND@T`).
// Hang/Slow: past the deadline; Fail: an error status; Nan: a NaN move; Infeasible: NLopt's x
// violates a constraint; Roundoff: NLopt stopped early (ROUNDOFF_LIMITED-like) with a feasible x;
// Diverge: the estimator's bit-speed variance blows up.
enum class SolverFault : int { None = 0, Hang, Nan, Slow, Fail, Infeasible, Roundoff, Diverge };

struct TelemetryRow {
  double t;
  uint64_t tick;
  int64_t lateness_ns, solve_ns, latency_ns;
  double top_drive_speed, motor_torque, torque, bit_estimate, target, setpoint;
  uint64_t misses;
  uint16_t status_word;
  uint8_t mode, controller, source, sent;
  int64_t clock_ns;  // the tick's `now` as given (CLOCK_MONOTONIC in real time)
  // Run totals of the bus rejections (so a test can attribute them to a time window), in the
  // order of the telemetry columns: timeouts, crc, repeats, dlc, out_of_range, lost, jumps.
  std::array<uint64_t, 7> bus{};
};
struct EventRecord {
  double t;
  uint8_t from, to, reason;
};

struct CoreStats {
  uint64_t ticks = 0, misses = 0, busy = 0, solver_failures = 0, fallback_ticks = 0,
           setpoints_sent = 0, transitions = 0;
};

class Core {
 public:
  // `optimizers[kind]` for kind in {NMPC, LINEAR_MPC} (may be null: that kind falls back to
  // SoftSpeed); `laws[kind]` for SoftSpeed, impedance, stiff PI. `fallback` is the SoftSpeed
  // instance used when the optimizer does not deliver. Everything is owned by the caller.
  Core(const DaemonConfig& cfg, double drive_inertia, Bus& bus,
       std::array<control::Controller*, 5> laws, control::Controller& fallback,
       std::shared_ptr<runtime::Solver<SolveJob, SolveAnswer>> solver);
  ~Core();
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  // One tick. now_ns: the tick's time on the daemon's clock (CLOCK_MONOTONIC in real time,
  // simulated time in lockstep), used for frame freshness and the controllers' t;
  // deadline_ns: CLOCK_MONOTONIC time by which the optimizer must have answered (in real time
  // the tick's due time + budget; in lockstep generous, so runs are deterministic).
  void tick(int64_t now_ns, int64_t deadline_ns, int64_t lateness_ns);

  runtime::Mode mode() const { return sm_.mode(); }
  const CoreStats& stats() const { return stats_; }
  proto::BusStats& bus_stats() { return bus_stats_; }
  const runtime::SetpointGuard& guard() const { return guard_; }
  int active_controller() const { return kind_; }
  double last_setpoint() const { return guard_.last(); }
  bool setpoint_sent_last_tick() const { return sent_; }
  bool healthy() const { return healthy_; }

  runtime::SpscQueue<TelemetryRow, 4096>& telemetry() { return *telemetry_; }
  runtime::SpscQueue<EventRecord, 256>& events() { return *events_; }

 private:
  struct Receivers;
  void read_frames(int64_t now_ns);
  bool bad_burst(int64_t now_ns);
  void send_status(double t);

  const DaemonConfig& cfg_;
  double period_, drive_inertia_;
  Bus& bus_;
  std::array<control::Controller*, 5> laws_;
  control::Controller& fallback_;
  runtime::DeadlineWorker<SolveJob, SolveAnswer> worker_;
  runtime::StateMachine sm_;
  runtime::FallbackPolicy policy_;
  runtime::SetpointGuard guard_;
  proto::BusStats bus_stats_;
  std::unique_ptr<Receivers> rx_;
  std::unique_ptr<runtime::SpscQueue<TelemetryRow, 4096>> telemetry_;
  std::unique_ptr<runtime::SpscQueue<EventRecord, 256>> events_;
  CoreStats stats_;
  // bad-frame window
  int64_t window_start_ = 0;
  uint64_t window_rx_ = 0, window_bad_ = 0, rejected_seen_ = 0;
  bool burst_ = false;
  // controller state
  int kind_ = 0;
  double target_ = 0;
  bool need_reset_ = true, fallback_engaged_ = false, sent_ = false, healthy_ = false;
  double prev_sent_ = 0, sp_in_force_ = 0, prev_sp_in_force_ = 0;
  bool estimator_ok_ = true, engaged_ = false;
  int good_streak_ = 0, fail_streak_ = 0;
  int64_t last_solve_ns_ = 0;
  double bit_estimate_ = 0;
  uint8_t ctr_sp_ = 0, ctr_status_ = 0, ctr_hb_ = 0;
  uint64_t tick_no_ = 0;
  int64_t t0_ns_ = -1;
};

}  // namespace stickslip::daemon
