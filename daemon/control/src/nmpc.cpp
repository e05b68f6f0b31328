// NMPC: the Controller that owns one problem, workspace and state (nmpc.hpp, nmpc_solve.hpp).
#include "stickslip/control/nmpc.hpp"

namespace stickslip::control {

Nmpc::Nmpc(model::ReducedModel model, const EstimatorConfig& est, const NmpcConfig& cfg,
           double period, const Limits& limits, std::string_view label)
    : Controller(period, limits),
      problem_(std::move(model), cfg, period, limits),
      label_(label),
      ws_(problem_),
      state_(problem_, est) {}

Nmpc::Nmpc(model::ReducedModel model, model::ReducedModel prediction, const EstimatorConfig& est,
           const NmpcConfig& cfg, double period, const Limits& limits, std::string_view label)
    : Controller(period, limits),
      problem_(std::move(model), std::move(prediction), cfg, period, limits),
      label_(label),
      ws_(problem_),
      state_(problem_, est) {}

BitEstimate Nmpc::bit_estimate() const {
  return {state_.est.bit_speed(), state_.est.bit_speed_variance(),
          state_.est.converged_bit_speed_variance()};
}

void Nmpc::reset(const Measurement& m, double setpoint_in_force, double target) {
  target_ = target;
  nmpc_reset(problem_, state_, m, setpoint_in_force, target);
}

void Nmpc::track(const Measurement& m, double setpoint_in_force, double t) {
  nmpc_track(problem_, state_, m, setpoint_in_force, t);
}

Command Nmpc::step(const Measurement& m, double t) {
  return nmpc_step(problem_, ws_, state_, m, target_, state_.own(), t, false);
}

Command Nmpc::step(const Measurement& m, double t, const AppliedSetpoints& applied) {
  return nmpc_step(problem_, ws_, state_, m, target_, applied, t, true);
}

double Nmpc::evaluate(const double* p, double* grad) {
  return nmpc_evaluate(problem_, ws_, state_, target_, state_.command, p, grad);
}

bool Nmpc::feasible(const double* p, double tol) const {
  return nmpc_feasible(problem_, state_.command, p, tol);
}

int Nmpc::planned(double* out, int n) const noexcept {
  return nmpc_planned(problem_, state_, out, n);
}

}  // namespace stickslip::control
