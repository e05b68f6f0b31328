#pragma once
// The controllers stickslipd can run, built once at start-up by the control library's factory
// (the same construction as `stickslip eval`): NMPC and linear MPC run on the solver worker
// thread (behind the deadline); SoftSpeed, impedance and stiff PI run in the tick itself; a
// separate SoftSpeed instance is the fallback.
#include <array>
#include <atomic>
#include <memory>

#include "stickslip/control/controller.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/core.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::daemon {

class OptimizerSolver final : public runtime::Solver<SolveJob, SolveAnswer> {
 public:
  // Either optimizer may be null (that kind then reports a failed solve).
  OptimizerSolver(std::unique_ptr<control::Controller> nmpc,
                  std::unique_ptr<control::Controller> linear, int plan_length);
  void solve(const SolveJob& job, SolveAnswer& out, const runtime::SolveContext& ctx) noexcept override;
  // Fault injection for tests: from controller time `at` on, every solve does `f`.
  void inject(SolverFault f, double at) {
    fault_at_.store(at);
    fault_.store(static_cast<int>(f));
  }

 private:
  std::unique_ptr<control::Controller> nmpc_, linear_;
  int plan_len_;
  std::atomic<int> fault_{0};
  std::atomic<double> fault_at_{0};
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
