#pragma once
// The controllers stickslipd can run, built once at start-up by the control library's factory
// (the same construction as `stickslip eval`): NMPC and linear MPC run on the solver worker
// thread (behind the deadline); SoftSpeed, impedance and stiff PI run in the tick itself; a
// separate SoftSpeed instance is the fallback.
#include <array>
#include <memory>

#include "stickslip/control/controller.hpp"
#include "stickslip/control/nmpc.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/solve_job.hpp"
#include "stickslip/daemon/supervisor/deadline_worker.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::daemon {

// The deadline worker's solver in stickslipd: the two optimizers, both control::Nmpc (the linear
// MPC is the NMPC on the linear model), stepped directly.
class OptimizerSolver final {
 public:
  using Job = SolveJob;
  using Answer = SolveAnswer;
  // Either optimizer may be null (that kind then reports PlanStatus::NoOptimizer).
  OptimizerSolver(std::unique_ptr<control::Nmpc> nmpc, std::unique_ptr<control::Nmpc> linear_mpc,
                  int plan_length);
  void solve(const SolveJob& job, SolveAnswer& out, const supervisor::SolveContext& ctx) noexcept;
  bool has(Optimizer o) const noexcept { return optimizer(o) != nullptr; }

 private:
  control::Nmpc* optimizer(Optimizer o) const noexcept;
  void solve_with(control::Nmpc& mpc, const SolveJob& job, SolveAnswer& out) const;
  std::unique_ptr<control::Nmpc> nmpc_, linear_mpc_;
  int plan_len_;
};

class ControllerSet {
 public:
  ControllerSet(const DaemonConfig& cfg, const plant::Model& plant, const model::Artifact& artifact);
  std::array<control::Controller*, 5> laws();
  control::Controller& fallback() { return *fallback_; }
  std::shared_ptr<OptimizerSolver> solver() { return solver_; }

 private:
  std::unique_ptr<control::Controller> softspeed_, fallback_, impedance_, stiff_;
  std::shared_ptr<OptimizerSolver> solver_;
};

}  // namespace stickslip::daemon
