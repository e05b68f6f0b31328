#include "stickslip/daemon/controllers.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::daemon {

OptimizerSolver::OptimizerSolver(const DaemonConfig& cfg, const model::Artifact& a)
    : nmpc_(std::make_unique<control::Nmpc>(a.nonlinear, cfg.estimator, cfg.nmpc, cfg.period(),
                                            cfg.limits, "nmpc")),
      linear_(std::make_unique<control::Nmpc>(control::as_reduced(a.linear), cfg.estimator,
                                              cfg.linear_mpc, cfg.period(), cfg.limits,
                                              "linear-mpc")),
      plan_len_(std::min(runtime::kMaxPlan, cfg.max_shifts + 1)) {}

void OptimizerSolver::solve(const SolveJob& job, SolveAnswer& out,
                            const runtime::SolveContext& ctx) noexcept {
  const int64_t t0 = runtime::now_ns();
  control::Nmpc* c = job.kind == static_cast<int>(proto::ControllerKind::Nmpc)        ? nmpc_.get()
                     : job.kind == static_cast<int>(proto::ControllerKind::LinearMpc) ? linear_.get()
                                                                                      : nullptr;
  out = SolveAnswer{};
  if (c == nullptr) {
    out.plan.status = -1;
    return;
  }
  const auto fault = static_cast<SolverFault>(fault_.load());
  if (fault != SolverFault::None && job.t >= fault_at_.load()) {
    switch (fault) {
      case SolverFault::Hang:
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
      case SolverFault::Slow:
        while (runtime::now_ns() < ctx.deadline_ns + 5 * runtime::kNsPerMs)
          std::this_thread::sleep_for(std::chrono::microseconds(200));
        break;
      case SolverFault::Fail: out.plan.status = -3; return;
      default: break;
    }
  }
  try {
    if (job.reset) c->reset(job.m, job.setpoint_in_force, job.target);
    c->set_target(job.target);
    const control::Command cmd = c->step(job.m, job.t);
    // The plan: this period's move, then the first move block's ramp continued (the NMPC's
    // input is linear within a block, so this is its plan shifted).
    const double slope = cmd.setpoint - job.setpoint_in_force;
    out.plan.length = plan_len_;
    for (int i = 0; i < plan_len_; ++i)
      out.plan.u[static_cast<std::size_t>(i)] = cmd.setpoint + slope * i;
    if (fault == SolverFault::Nan && job.t >= fault_at_.load()) out.plan.u[0] = std::nan("");
    out.flags = cmd.flags;
    out.plan.status =
        (cmd.flags & (control::kSolverFailed | control::kInfeasibleResult)) ? -2 : 0;
    const control::BitEstimate be = c->bit_estimate();
    out.bit_speed = be.speed;
    out.bit_variance = be.variance;
  } catch (...) {
    out.plan.status = -4;
  }
  out.plan.solve_ns = runtime::now_ns() - t0;
}

ControllerSet::ControllerSet(const DaemonConfig& cfg, const model::Artifact& a)
    : softspeed_(std::make_unique<control::SoftSpeed>(cfg.period(), cfg.limits, cfg.softspeed)),
      fallback_(std::make_unique<control::SoftSpeed>(cfg.period(), cfg.limits, cfg.softspeed)),
      impedance_(std::make_unique<control::Impedance>(cfg.period(), cfg.limits, cfg.impedance)),
      stiff_(std::make_unique<control::StiffPi>(cfg.period(), cfg.limits)),
      solver_(std::make_shared<OptimizerSolver>(cfg, a)) {}

std::array<control::Controller*, 5> ControllerSet::laws() {
  // proto::ControllerKind order: NMPC, SOFTSPEED, IMPEDANCE, LINEAR_MPC, STIFF_PI.
  return {nullptr, softspeed_.get(), impedance_.get(), nullptr, stiff_.get()};
}

}  // namespace stickslip::daemon
