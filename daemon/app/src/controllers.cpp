#include "stickslip/daemon/controllers.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "stickslip/control/factory.hpp"
#include "stickslip/control/nmpc.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::daemon {

OptimizerSolver::OptimizerSolver(std::unique_ptr<control::Controller> nmpc,
                                 std::unique_ptr<control::Controller> linear, int plan_length)
    : nmpc_(std::move(nmpc)), linear_(std::move(linear)),
      plan_len_(std::max(1, std::min(runtime::kMaxPlan, plan_length))) {}

void OptimizerSolver::solve(const SolveJob& job, SolveAnswer& out,
                            const runtime::SolveContext& ctx) noexcept {
  const int64_t t0 = runtime::now_ns();
  control::Controller* c =
      job.kind == static_cast<int>(proto::ControllerKind::Nmpc)        ? nmpc_.get()
      : job.kind == static_cast<int>(proto::ControllerKind::LinearMpc) ? linear_.get()
                                                                       : nullptr;
  out = SolveAnswer{};
  if (c == nullptr) {
    out.plan.status = -1;
    return;
  }
  if (job.track) {  // another law drives: keep the estimator converging
    c->track(job.m, job.setpoint_in_force, job.t);
    out.plan.status = 0;
    out.plan.length = 1;
    out.plan.u[0] = job.setpoint_in_force;
    const control::BitEstimate be = c->bit_estimate();
    out.bit_speed = be.speed;
    out.bit_variance = be.variance;
    out.plan.solve_ns = runtime::now_ns() - t0;
    return;
  }
  const auto fault = static_cast<SolverFault>(fault_.load());
  const bool faulty = fault != SolverFault::None && job.t >= fault_at_.load();
  if (faulty) {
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
    auto* mpc = dynamic_cast<control::Nmpc*>(c);
    if (job.reset) c->reset(job.m, job.setpoint_in_force, job.target);
    else if (mpc != nullptr) mpc->sync_applied(job.prev_setpoint_in_force, job.setpoint_in_force);
    c->set_target(job.target);
    const control::Command cmd = c->step(job.m, job.t);
    // The plan: this period's move, then the optimizer's own input for the periods after it
    // (what the watchdog applies, shifted, if the next solves are late).
    out.plan.length = plan_len_;
    if (mpc == nullptr || mpc->planned(out.plan.u.data(), plan_len_) != plan_len_) {
      const double slope = cmd.setpoint - job.setpoint_in_force;  // the first move continued
      for (int i = 0; i < plan_len_; ++i)
        out.plan.u[static_cast<std::size_t>(i)] = cmd.setpoint + slope * i;
    }
    if (faulty && fault == SolverFault::Nan) out.plan.u[0] = std::nan("");
    out.flags = cmd.flags;
    if (faulty && fault == SolverFault::Infeasible) out.flags |= control::kInfeasibleResult;
    if (faulty && fault == SolverFault::Roundoff) out.flags |= control::kSolverNotConverged;
    out.plan.status = (out.flags & (control::kSolverFailed | control::kInfeasibleResult)) ? -2 : 0;
    const control::BitEstimate be = c->bit_estimate();
    out.bit_speed = be.speed;
    out.bit_variance = faulty && fault == SolverFault::Diverge ? 1e12 : be.variance;
  } catch (...) {
    out.plan.status = -4;
  }
  out.plan.solve_ns = runtime::now_ns() - t0;
}

ControllerSet::ControllerSet(const DaemonConfig& cfg, const plant::Model& plant,
                             const model::Artifact& a) {
  control::InternalModels im;
  im.nonlinear = &a.nonlinear;
  im.linear = &a.linear;
  auto make = [&](const char* name) {
    return control::make_controller(name, cfg.settings, plant, im, cfg.limits);
  };
  softspeed_ = make("softspeed");
  fallback_ = make("softspeed");
  impedance_ = make("impedance");
  stiff_ = make("stiff-pi");
  solver_ = std::make_shared<OptimizerSolver>(make("nmpc"), make("linear-mpc"), cfg.max_shifts + 1);
}

std::array<control::Controller*, 5> ControllerSet::laws() {
  // proto::ControllerKind order: NMPC, SOFTSPEED, IMPEDANCE, LINEAR_MPC, STIFF_PI.
  return {nullptr, softspeed_.get(), impedance_.get(), nullptr, stiff_.get()};
}

}  // namespace stickslip::daemon
