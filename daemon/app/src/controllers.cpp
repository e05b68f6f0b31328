#include "stickslip/daemon/controllers.hpp"

#include <algorithm>

#include "stickslip/control/factory.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::daemon {

namespace {

// The NMPC's step with the setpoints in force: the one place that calls it. (The NMPC that
// takes the applied setpoints as an input of its step makes this a single call.)
// The tick owns the setpoints the drive got (it sent them): they are the step's input. A reset
// starts the NMPC from the setpoint in force, so that first step runs on its own commands.
control::Command step_nmpc(control::Nmpc& mpc, const SolveJob& job) {
  mpc.set_target(job.target);
  if (job.reset) {
    mpc.reset(job.m, job.setpoint_in_force, job.target);
    return mpc.step(job.m, job.t);
  }
  return mpc.step(job.m, job.t, {job.prev_setpoint_in_force, job.setpoint_in_force});
}

}  // namespace

OptimizerSolver::OptimizerSolver(std::unique_ptr<control::Nmpc> nmpc,
                                 std::unique_ptr<control::Nmpc> linear_mpc, int plan_length)
    : nmpc_(std::move(nmpc)), linear_mpc_(std::move(linear_mpc)),
      plan_len_(std::max(1, std::min(supervisor::kMaxPlan, plan_length))) {}

control::Nmpc* OptimizerSolver::optimizer(Optimizer o) const noexcept {
  switch (o) {
    case Optimizer::Nmpc: return nmpc_.get();
    case Optimizer::LinearMpc: return linear_mpc_.get();
    case Optimizer::None: break;
  }
  return nullptr;
}

void OptimizerSolver::solve(const SolveJob& job, SolveAnswer& out,
                            const supervisor::SolveContext&) noexcept {
  const int64_t t0 = runtime::now_ns();
  control::Nmpc* mpc = optimizer(job.optimizer);
  out = SolveAnswer{};
  if (mpc == nullptr) {
    out.plan.status = supervisor::PlanStatus::NoOptimizer;
    return;
  }
  if (job.track) {  // another law drives: keep the estimator converging
    mpc->track(job.m, job.setpoint_in_force, job.t);
    out.plan.status = supervisor::PlanStatus::Ok;
    out.plan.length = 1;
    out.plan.u[0] = job.setpoint_in_force;
    const control::BitEstimate be = mpc->bit_estimate();
    out.bit_speed = be.speed;
    out.bit_variance = be.variance;
  } else {
    try {
      solve_with(*mpc, job, out);
    } catch (...) {
      out.plan.status = supervisor::PlanStatus::Exception;
    }
  }
  out.plan.solve_ns = runtime::now_ns() - t0;
}

void OptimizerSolver::solve_with(control::Nmpc& mpc, const SolveJob& job, SolveAnswer& out) const {
  const control::Command cmd = step_nmpc(mpc, job);
  // The plan: this period's move, then the optimizer's own input for the periods after it
  // (what the watchdog applies, shifted, if the next solves are late).
  out.plan.length = plan_len_;
  if (mpc.planned(out.plan.u.data(), plan_len_) != plan_len_) {
    const double slope = cmd.setpoint - job.setpoint_in_force;  // the first move continued
    for (int i = 0; i < plan_len_; ++i)
      out.plan.u[static_cast<std::size_t>(i)] = cmd.setpoint + slope * i;
  }
  out.flags = cmd.flags;
  out.plan.status = plan_status(out.flags);
  const control::BitEstimate be = mpc.bit_estimate();
  out.bit_speed = be.speed;
  out.bit_variance = be.variance;
}

ControllerSet::ControllerSet(const DaemonConfig& cfg, const plant::Model& plant,
                             const model::Artifact& a) {
  control::InternalModels im;
  im.nonlinear = &a.nonlinear;
  im.linear = &a.linear;
  auto make = [&](const char* name) {
    return control::make_controller(name, cfg.settings, plant, im, cfg.limits);
  };
  auto make_optimizer = [&](const char* name) {
    return control::make_nmpc(name, cfg.settings, plant, im, cfg.limits);
  };
  softspeed_ = make("softspeed");
  fallback_ = make("softspeed");
  impedance_ = make("impedance");
  stiff_ = make("stiff-pi");
  solver_ = std::make_shared<OptimizerSolver>(make_optimizer("nmpc"), make_optimizer("linear-mpc"),
                                              cfg.max_shifts + 1);
}

std::array<control::Controller*, 5> ControllerSet::laws() {
  // proto::ControllerKind order: NMPC, SOFTSPEED, IMPEDANCE, LINEAR_MPC, STIFF_PI.
  return {nullptr, softspeed_.get(), impedance_.get(), nullptr, stiff_.get()};
}

}  // namespace stickslip::daemon
