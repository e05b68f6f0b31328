#include "stickslip/daemon/controllers.hpp"

#include <algorithm>
#include <cmath>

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

namespace {
std::vector<std::unique_ptr<control::Nmpc>> one(std::unique_ptr<control::Nmpc> nmpc) {
  std::vector<std::unique_ptr<control::Nmpc>> v;
  v.push_back(std::move(nmpc));
  return v;
}

void fill_estimate(const control::Nmpc& mpc, SolveAnswer& out) {
  const control::BitEstimate be = mpc.bit_estimate();
  out.bit_speed = be.speed;
  out.bit_variance = be.variance;
  out.bit_variance_converged = be.converged_variance;
  out.innovation = mpc.estimator().innovation();
  out.innovation_variance = mpc.estimator().innovation_variance();
}
}  // namespace

OptimizerSolver::OptimizerSolver(std::unique_ptr<control::Nmpc> nmpc,
                                 std::unique_ptr<control::Nmpc> linear_mpc, int plan_length)
    : OptimizerSolver(one(std::move(nmpc)), 0, std::move(linear_mpc), plan_length) {}

OptimizerSolver::OptimizerSolver(std::vector<std::unique_ptr<control::Nmpc>> nmpc, int active,
                                 std::unique_ptr<control::Nmpc> linear_mpc, int plan_length,
                                 BankSwitch bank)
    : nmpc_(std::move(nmpc)), linear_mpc_(std::move(linear_mpc)),
      active_(std::max(0, std::min(active, static_cast<int>(nmpc_.size()) - 1))),
      plan_len_(std::max(1, std::min(supervisor::kMaxPlan, plan_length))),
      bank_(bank) {}

control::Nmpc* OptimizerSolver::optimizer(Optimizer o, int model) const noexcept {
  switch (o) {
    case Optimizer::Nmpc:
      return model >= 0 && model < static_cast<int>(nmpc_.size()) ? nmpc_[static_cast<size_t>(model)].get()
                                                                  : nullptr;
    case Optimizer::LinearMpc: return linear_mpc_.get();
    case Optimizer::None: break;
  }
  return nullptr;
}

// The members next to the one in use follow what is applied, so a switch to either starts
// from a converged estimate.
void OptimizerSolver::track_neighbours(const SolveJob& job) noexcept {
  for (int i : {active_ - 1, active_ + 1}) {
    if (i < 0 || i >= static_cast<int>(nmpc_.size()) || !nmpc_[static_cast<size_t>(i)]) continue;
    try {
      nmpc_[static_cast<size_t>(i)]->track(job.m, job.setpoint_in_force, job.t);
    } catch (...) {  // a neighbour's estimator is not worth a lost tick
    }
  }
}

double OptimizerSolver::member_estimate(int i) const noexcept {
  if (i < 0 || i >= members() || !nmpc_[static_cast<size_t>(i)]) return std::nan("");
  return nmpc_[static_cast<size_t>(i)]->bit_estimate().speed;
}

// The member to solve with: the job's, once a tracking neighbour's estimate agrees with the
// one in use's (or after the wait); at once when not engaged or for a member that has not been
// tracking (nothing to wait for).
int OptimizerSolver::member_for(const SolveJob& job) noexcept {
  if (job.optimizer != Optimizer::Nmpc || job.model == active_ ||
      optimizer(Optimizer::Nmpc, job.model) == nullptr) {
    pending_since_ = -1;
    return active_;
  }
  const bool tracked = bank_.track_neighbours && std::abs(job.model - active_) == 1;
  if (job.track || !tracked) {
    pending_since_ = -1;
    return job.model;
  }
  if (pending_since_ < 0) pending_since_ = job.t;
  const double gap = std::abs(member_estimate(job.model) - member_estimate(active_));
  if (gap <= bank_.agreement || job.t - pending_since_ >= bank_.wait) {
    pending_since_ = -1;
    return job.model;
  }
  return active_;
}

void OptimizerSolver::solve(const SolveJob& job, SolveAnswer& out,
                            const supervisor::SolveContext& ctx) noexcept {
  const int64_t t0 = runtime::now_ns();
  SolveJob j = job;
  const int use = member_for(job);
  if (job.optimizer == Optimizer::Nmpc && use != active_) {
    active_ = use;
    j.reset = !job.track;  // the new member starts from the setpoint in force
  }
  control::Nmpc* mpc = optimizer(job.optimizer, active_);
  out = SolveAnswer{};
  out.model = active_;
  if (mpc == nullptr) {
    out.plan.status = supervisor::PlanStatus::NoOptimizer;
    return;
  }
  if (j.track) {  // another law drives: keep the estimator converging
    mpc->track(j.m, j.setpoint_in_force, j.t);
    out.plan.status = supervisor::PlanStatus::Ok;
    out.plan.length = 1;
    out.plan.u[0] = j.setpoint_in_force;
    fill_estimate(*mpc, out);
  } else {
    try {
      mpc->set_solve_limit(ctx.deadline_ns, ctx.cancel);  // one clock: the job's deadline
      solve_with(*mpc, j, out);
    } catch (...) {
      out.plan.status = supervisor::PlanStatus::Exception;
    }
  }
  if (j.optimizer == Optimizer::Nmpc && bank_.track_neighbours) track_neighbours(j);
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
  fill_estimate(mpc, out);
}

ControllerSet::ControllerSet(const DaemonConfig& cfg, const plant::Model& plant,
                             const model::Artifact& a)
    : ControllerSet(cfg, plant, std::vector<model::Artifact>{a}, 0) {}

ControllerSet::ControllerSet(const DaemonConfig& cfg, const plant::Model& plant,
                             const std::vector<model::Artifact>& bank, int own) {
  control::InternalModels none;  // the laws take the well's figures only
  auto make = [&](const char* name) {
    return control::make_controller(name, cfg.settings, plant, none, cfg.limits);
  };
  softspeed_ = make("softspeed");
  fallback_ = make("softspeed");
  impedance_ = make("impedance");
  stiff_ = make("stiff-pi");
  if (bank.empty()) {  // no model (--no-model): no optimizer; a job for one answers NoOptimizer
    solver_ = std::make_shared<OptimizerSolver>(nullptr, nullptr, cfg.max_shifts + 1);
    return;
  }
  const model::Artifact& a = bank.at(static_cast<size_t>(own));
  control::InternalModels im;
  im.nonlinear = &a.nonlinear;
  im.linear = &a.linear;
  auto make_optimizer = [&](const char* name) {
    return control::make_nmpc(name, cfg.settings, plant, im, cfg.limits);
  };
  std::vector<std::unique_ptr<control::Nmpc>> nmpc;
  for (const model::Artifact& m : bank) {
    control::InternalModels mi;
    mi.nonlinear = &m.nonlinear;
    nmpc.push_back(control::make_nmpc("nmpc", cfg.settings, plant, mi, cfg.limits));
  }
  solver_ = std::make_shared<OptimizerSolver>(std::move(nmpc), own, make_optimizer("linear-mpc"),
                                              cfg.max_shifts + 1,
                                              BankSwitch{cfg.bank_track_neighbours, cfg.bank_switch_agreement,
                                                         cfg.bank_switch_wait});
}

std::array<control::Controller*, 5> ControllerSet::laws() {
  // proto::ControllerKind order: NMPC, SOFTSPEED, IMPEDANCE, LINEAR_MPC, STIFF_PI.
  return {nullptr, softspeed_.get(), impedance_.get(), nullptr, stiff_.get()};
}

}  // namespace stickslip::daemon
