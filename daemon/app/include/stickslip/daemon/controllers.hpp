#pragma once
// The controllers stickslipd can run, built once at start-up by the control library's factory
// (the same construction as `stickslip eval`): NMPC and linear MPC run on the solver worker
// thread (behind the deadline); SoftSpeed, impedance and stiff PI run in the tick itself; a
// separate SoftSpeed instance is the fallback.
#include <array>
#include <memory>
#include <vector>

#include "stickslip/control/controller.hpp"
#include "stickslip/control/nmpc.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/solve_job.hpp"
#include "stickslip/daemon/supervisor/deadline_worker.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::daemon {

// The deadline worker's solver in stickslipd: the two optimizers, both control::Nmpc (the linear
// MPC is the NMPC on the linear model), stepped directly. The NMPC is one per model-bank member
// (one without a bank), each built and preallocated at start-up: the job names the member for
// the bit depth. A change of member is bumpless: the new one restarts (reset) from the setpoint
// in force, on an estimate that has been converging all along, since the members next to the
// one in use track what is applied every tick (Controller::track: the estimator only). Two
// models of one plant still disagree in a transient (a bank member 8 % of the string off the
// other: 2.4 rad/s mid-cure), so a switch to a tracking member also waits, at most `wait`
// seconds, until its bit-speed estimate is within `agreement` of the one in use's.
struct BankSwitch {
  bool track_neighbours = true;
  double agreement = 0.5;  // rad/s
  double wait = 5.0;       // s
};

class OptimizerSolver final {
 public:
  using Job = SolveJob;
  using Answer = SolveAnswer;
  // Either optimizer may be null (that kind then reports PlanStatus::NoOptimizer).
  OptimizerSolver(std::unique_ptr<control::Nmpc> nmpc, std::unique_ptr<control::Nmpc> linear_mpc,
                  int plan_length);
  // A model bank: nmpc[i] for member i, `active` the one to start with ([daemon] bank_*).
  OptimizerSolver(std::vector<std::unique_ptr<control::Nmpc>> nmpc, int active,
                  std::unique_ptr<control::Nmpc> linear_mpc, int plan_length,
                  BankSwitch bank = {});
  void solve(const SolveJob& job, SolveAnswer& out, const supervisor::SolveContext& ctx) noexcept;
  bool has(Optimizer o) const noexcept { return optimizer(o, active_) != nullptr; }
  int members() const noexcept { return static_cast<int>(nmpc_.size()); }
  // Member i's bit-speed estimate (NaN if it has none): the one in use, or a neighbour tracking.
  // The members are the worker thread's: read from elsewhere only while no job is in flight.
  double member_estimate(int i) const noexcept;

 private:
  control::Nmpc* optimizer(Optimizer o, int model) const noexcept;
  void solve_with(control::Nmpc& mpc, const SolveJob& job, SolveAnswer& out) const;
  void track_neighbours(const SolveJob& job) noexcept;
  int member_for(const SolveJob& job) noexcept;
  std::vector<std::unique_ptr<control::Nmpc>> nmpc_;
  std::unique_ptr<control::Nmpc> linear_mpc_;
  int active_ = 0;
  int plan_len_;
  BankSwitch bank_;
  double pending_since_ = -1;  // when the job first named another member (< 0: none pending)
};

class ControllerSet {
 public:
  ControllerSet(const DaemonConfig& cfg, const plant::Model& plant, const model::Artifact& artifact);
  // With a model bank: one NMPC per member (artifacts[i]), the linear MPC on artifacts[own], the
  // laws on the well config's plant. No artifacts (--no-model): the laws only.
  ControllerSet(const DaemonConfig& cfg, const plant::Model& plant,
                const std::vector<model::Artifact>& artifacts, int own);
  std::array<control::Controller*, 5> laws();
  control::Controller& fallback() { return *fallback_; }
  std::shared_ptr<OptimizerSolver> solver() { return solver_; }

 private:
  std::unique_ptr<control::Controller> softspeed_, fallback_, impedance_, stiff_;
  std::shared_ptr<OptimizerSolver> solver_;
};

}  // namespace stickslip::daemon
