#pragma once
// What the tick hands the optimizer on the worker thread, and what comes back. Plain values
// (copied through the deadline worker's slots).
#include <cstdint>

#include "stickslip/control/controller.hpp"
#include "stickslip/daemon/supervisor/fallback.hpp"

namespace stickslip::daemon {

// The optimizers that run on the worker, behind the deadline (the other controllers run in the
// tick). Which one a controller kind uses is decided once, when the tick selects the controller.
enum class Optimizer : uint8_t { None = 0, Nmpc, LinearMpc };

struct SolveJob {
  control::Measurement m;
  double t = 0, target = 0, setpoint_in_force = 0;
  Optimizer optimizer = Optimizer::None;
  bool reset = false;
  bool track = false;  // not engaged: update the estimator only (Controller::track)
  double prev_setpoint_in_force = 0;  // the one a period before setpoint_in_force
  int model = 0;  // the NMPC's model-bank member for the bit depth (daemon/model_bank.hpp)
};

struct SolveAnswer {
  supervisor::Plan plan;
  uint32_t flags = 0;
  double bit_speed = 0, bit_variance = 0;
  double bit_variance_converged = 0;  // the estimator's in steady running (BitEstimate)
  // The estimator's last torque innovation and its predicted variance (model mismatch).
  double innovation = 0, innovation_variance = 0;
  int model = 0;  // the model-bank member that answered (a switch may wait, OptimizerSolver)
};

// A solve's status from its command flags: failed or infeasible results are not applied.
inline supervisor::PlanStatus plan_status(uint32_t flags) noexcept {
  return (flags & (control::kSolverFailed | control::kInfeasibleResult)) != 0
             ? supervisor::PlanStatus::Failed
             : supervisor::PlanStatus::Ok;
}

}  // namespace stickslip::daemon
