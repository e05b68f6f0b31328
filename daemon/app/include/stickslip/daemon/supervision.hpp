#pragma once
// The supervision of the tick: the mode state machine, the speed guard, the fallback policy over
// the optimizer's answers, the setpoint guard before the bus and the model-mismatch monitor, with
// the streaks the state machine judges recovery by. It sees observations, never frames (BusIo)
// or controllers (ControllerManager); the tick (CoreBase) passes between them.
#include <cstdint>

#include "stickslip/control/mismatch.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/supervisor/fallback.hpp"
#include "stickslip/daemon/supervisor/speed_guard.hpp"
#include "stickslip/daemon/supervisor/state_machine.hpp"

namespace stickslip::daemon {

class Supervision {
 public:
  Supervision(const DaemonConfig& cfg, double torque_hysteresis);

  // This tick's observations: what the bus read, and the streaks of the optimizer's answers.
  supervisor::Observations observe(bool plant_fresh, bool driller_fresh, bool driller_enable,
                                   bool bad_frame_burst) const noexcept;
  // The speed guard on the measured top-drive speed, armed while engaged (the mode the last
  // setpoint was sent in) under a fresh driller enable with fresh plant frames. True on a new
  // trip; o.speed_guard is the guard's state after it.
  bool step_guard(supervisor::Observations& o, double speed, double target) noexcept;
  // The state machine's step; a transition is kept as the last one (SupervisorStatus).
  supervisor::Transition step_mode(const supervisor::Observations& o) noexcept;

  // The optimizer's answers. A good plan: its first move. A miss or a failed solve (answered
  // says which): true with the shifted plan's move in u, false when SoftSpeed must take over.
  double on_plan(const supervisor::Plan& p, bool estimator_ok) noexcept;
  bool on_failure(bool answered, double& u) noexcept;
  // FALLBACK's tracking solves: a good one counts towards recovery.
  void on_tracking(bool good, bool estimator_ok) noexcept;
  // Forget the plan and the streaks (a controller switch, disengaging); disengaging also
  // forgets an estimator's failure.
  void restart() noexcept;
  void disengage() noexcept;

  supervisor::Mode mode() const noexcept { return sm_.mode(); }
  bool guard_fallback() const noexcept { return sm_.guard_fallback(); }
  bool transitioned() const noexcept { return transitioned_; }
  supervisor::Transition last_transition() const noexcept { return last_tr_; }
  supervisor::SetpointGuard& setpoint_guard() noexcept { return guard_; }
  const supervisor::SetpointGuard& setpoint_guard() const noexcept { return guard_; }
  const supervisor::SpeedGuard& speed_guard() const noexcept { return speed_guard_; }
  control::MismatchMonitor& mismatch() noexcept { return monitor_; }
  const control::MismatchMonitor& mismatch() const noexcept { return monitor_; }

 private:
  double period_;
  supervisor::StateMachine sm_;
  supervisor::FallbackPolicy policy_;
  supervisor::SetpointGuard guard_;
  supervisor::SpeedGuard speed_guard_;
  control::MismatchMonitor monitor_;
  supervisor::Transition last_tr_;
  bool transitioned_ = false;  // this tick
  bool estimator_ok_ = true;
  int good_streak_ = 0, fail_streak_ = 0;
};

}  // namespace stickslip::daemon
