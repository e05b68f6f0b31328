#pragma once
// Solver faults injected for tests (`stickslipd --inject-solver KIND@T`, `stickslip faults`):
// a solver that wraps stickslipd's OptimizerSolver and, from controller time T on, makes every
// solve misbehave. Not part of the production solver; linked only by stickslipd and the tests.
#include <memory>
#include <string>

#include "stickslip/daemon/controllers.hpp"
#include "stickslip/daemon/solve_job.hpp"
#include "stickslip/daemon/supervisor/deadline_worker.hpp"

namespace stickslip::daemon {

// Hang/Slow: past the deadline; Fail: an error status; Nan: a NaN move; Infeasible: NLopt's x
// violates a constraint; Roundoff: NLopt stopped early (ROUNDOFF_LIMITED-like) with a feasible x;
// Diverge: the estimator's bit-speed variance blows up.
enum class SolverFault : int { None = 0, Hang, Nan, Slow, Fail, Infeasible, Roundoff, Diverge };

struct FaultSpec {
  SolverFault fault = SolverFault::None;
  double at = 0;  // controller time [s] from which every solve does `fault`
};

// "KIND[@T]" (KIND: hang|nan|slow|fail|infeasible|roundoff|diverge; T seconds >= 0, default 0);
// "" is no fault. Throws InputError naming --inject-solver.
FaultSpec parse_solver_fault(const std::string& spec);

class FaultInjectingSolver final {
 public:
  using Job = SolveJob;
  using Answer = SolveAnswer;
  FaultInjectingSolver(std::shared_ptr<OptimizerSolver> inner, FaultSpec fault)
      : inner_(std::move(inner)), f_(fault) {}
  void solve(const SolveJob& job, SolveAnswer& out, const supervisor::SolveContext& ctx) noexcept;

 private:
  std::shared_ptr<OptimizerSolver> inner_;
  FaultSpec f_;
};

}  // namespace stickslip::daemon
