// The NMPC's constant problem (nmpc_problem.hpp).
#include "stickslip/control/nmpc_problem.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/common/error.hpp"
#include "stickslip/control/predictor.hpp"

namespace stickslip::control {

namespace {

// The integrator and its step bound. RK4 and Rosenbrock: h_max, and no longer than the model's
// fastest time constant 1/rho(J). The exponential RK4 integrates the linear part exactly, so a
// fast stable pole does not bound its step: h_max. "auto" keeps RK4 where 1/rho(J) >= h_max
// (the same steps as RK4, bit for bit), and takes the exponential RK4 where RK4 would need a
// shorter step (a 7-state cut with a pole at -142 1/s: 7.1 ms, 637 steps on the thesis grid
// instead of 90).
Integrator resolved_integrator(const NmpcConfig& cfg, double h_rk4) {
  if (cfg.integrator != Integrator::kAuto) return cfg.integrator;
  return h_rk4 >= cfg.h_max ? Integrator::kRk4 : Integrator::kExpRk4;
}

// The cost's constant part: the weights, and each block (then the hold) cut into equal steps
// no longer than the integrator's step bound.
ShootingProblem shooting_problem(const model::ReducedModel& model, const NmpcConfig& cfg,
                                 const Limits& limits) {
  const double h_rk4 = 1.0 / std::max(1e-9, spectral_radius(model));
  ShootingProblem pb;
  pb.integrator = resolved_integrator(cfg, h_rk4);
  const double h_bound =
      pb.integrator == Integrator::kExpRk4 ? cfg.h_max : std::min(cfg.h_max, h_rk4);
  pb.blocks = cfg.blocks;
  pb.q = cfg.q;
  pb.r_du = cfg.r_du;
  pb.band = cfg.band;
  pb.rho_band = cfg.rho_band;
  pb.rho_torque = cfg.rho_torque;
  pb.q_torque = cfg.q_torque;
  pb.q_wave = cfg.q_wave;
  pb.z_wave = cfg.z_wave;
  pb.torque_max = limits.torque_max;
  auto add_segment = [&](double len) {
    const int k = std::max(1, static_cast<int>(std::ceil(len / h_bound - 1e-9)));
    pb.steps.push_back(k);
    pb.h.push_back(len / k);
    pb.horizon += len;
  };
  for (double b : cfg.blocks) {
    if (!(b > 0)) throw InputError("nmpc.blocks", "block lengths must be > 0");
    add_segment(b);
  }
  if (cfg.hold > 0) add_segment(cfg.hold);
  return pb;
}

// cfg.max_eval, or fewer where cfg.max_steps bounds the solve's prediction steps (at least 1).
int evaluation_budget(const NmpcConfig& cfg, const ShootingProblem& sp) {
  if (cfg.max_steps < 0) throw InputError("nmpc.max_steps", "must be >= 0 (0: max_eval alone)");
  if (cfg.max_steps == 0) return cfg.max_eval;
  const int steps = std::max(1, sp.total_steps());
  return std::clamp(cfg.max_steps / steps, 1, cfg.max_eval);
}

long ticks(double seconds, double period) {
  return static_cast<long>(std::ceil(seconds / period - 1e-9));
}

int checked_moves(const NmpcConfig& cfg, double period) {
  const int m = static_cast<int>(cfg.blocks.size());
  if (m < 1) throw InputError("nmpc.blocks", "needs at least one move");
  if (cfg.blocks[0] < period * (1 - 1e-9))
    throw InputError("nmpc.blocks", "the first block must be at least one control period");
  return m;
}

double checked_delay(const NmpcConfig& cfg) {
  if (!(cfg.delay >= 0 && cfg.delay <= 1.0))
    throw InputError("delay", "is " + std::to_string(cfg.delay) + " s; the loop delay must be in [0, 1] s");
  return cfg.delay;
}

model::ReducedModel same_order(const model::ReducedModel& est, model::ReducedModel pred) {
  if (pred.order() != est.order())
    throw InputError("prediction model", "has " + std::to_string(pred.order()) +
                                             " states; the estimator's model has " +
                                             std::to_string(est.order()));
  return pred;
}

}  // namespace

NmpcProblem::NmpcProblem(model::ReducedModel reduced, const NmpcConfig& config,
                         double control_period, const Limits& hard_limits)
    : NmpcProblem(reduced, reduced, config, control_period, hard_limits) {}

NmpcProblem::NmpcProblem(model::ReducedModel reduced, model::ReducedModel predicting,
                         const NmpcConfig& config, double control_period,
                         const Limits& hard_limits)
    : model(std::move(reduced)),
      prediction(same_order(model, std::move(predicting))),
      cfg(config),
      period(control_period),
      limits(hard_limits),
      moves(checked_moves(config, control_period)),
      shooting(shooting_problem(prediction, cfg, limits)),
      max_eval(evaluation_budget(cfg, shooting)),
      horizon(shooting.horizon),
      pause_ticks(ticks(cfg.wave_pause, period)),
      steady_need(ticks(cfg.wave_steady, period)),
      history(static_cast<int>(ticks(checked_delay(cfg) + kMaxAge, period)) + 2),
      delay_step(rk4_stable_step(model, 0.01)) {}

}  // namespace stickslip::control
