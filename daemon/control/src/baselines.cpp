// Baseline setpoint laws: stiff PI (pass-through), SoftSpeed (virtual soft drive), impedance.
#include "stickslip/control/baselines.hpp"

#include <cmath>
#include <numbers>

namespace stickslip::control {

void StiffPi::reset(const Measurement&, double setpoint_in_force, double target) {
  u_ = setpoint_in_force;
  target_ = target;
}

Command StiffPi::step(const Measurement&, double) {
  Command c;
  u_ = limit(target_, u_, c.flags);
  c.setpoint = u_;
  return c;
}

void PeriodEstimator::update(double x, double t) {
  // Upward crossing of +hyst after having been below -hyst: one period since the last one.
  if (x < -hyst_) armed_ = true;
  if (armed_ && x > hyst_) {
    armed_ = false;
    if (last_ >= 0) {
      const double p = t - last_;
      if (p >= min_ && p <= max_) period_ += 0.3 * (p - period_);
    }
    last_ = t;
  }
}

SoftSpeed::SoftSpeed(double period, const Limits& limits, const SoftSpeedConfig& cfg)
    : Controller(period, limits),
      cfg_(cfg),
      kp_(cfg.a * cfg.impedance),
      jv_(cfg.inertia - cfg.inertia_compensation),
      period_est_(cfg.period, 0.3 * cfg.period, 3.0 * cfg.period, 0.05 * cfg.impedance) {}

double SoftSpeed::ki() const {
  const double ws = 2.0 * std::numbers::pi / period_est_.period();
  return ws * ws * jv_;
}

void SoftSpeed::reset(const Measurement& m, double setpoint_in_force, double target) {
  target_ = target;
  w_ = setpoint_in_force;
  // Bumpless: the integral carries the torque the string needs now.
  integral_ = m.torque / ki();
  hp_state_ = m.torque;
  t_prev_ = 0;
  period_est_.reset();
}

Command SoftSpeed::step(const Measurement& m, double t) {
  Command c;
  const double dt = period_;
  if (cfg_.estimate_period) {
    // Band-pass for the period estimate: remove the mean with a 2-period high-pass.
    const double a = dt / (2.0 * period_est_.period() + dt);
    hp_state_ += a * (m.torque - hp_state_);
    period_est_.update(m.torque - hp_state_, t);
  }
  const double k_i = ki();
  // Semi-implicit Euler of the virtual drive: integral first, then speed with the new integral.
  const double e = target_ - w_;
  integral_ += dt * e;
  const double wdot = (kp_ * e + k_i * integral_ - m.torque) / jv_;
  const double wanted = w_ + dt * wdot;
  const double u = limit(wanted, w_, c.flags);
  if (u != wanted) {
    // Anti-windup: the virtual drive is where the real one is; stop integrating into a limit.
    integral_ -= dt * e;
  }
  w_ = u;
  c.setpoint = u;
  return c;
}

Impedance::Impedance(double period, const Limits& limits, const ImpedanceConfig& cfg)
    : Controller(period, limits), cfg_(cfg) {}

void Impedance::reset(const Measurement& m, double setpoint_in_force, double target) {
  target_ = target;
  mean_ = m.torque;
  lp_ = m.torque;
  u_ = setpoint_in_force;
}

Command Impedance::step(const Measurement& m, double) {
  Command c;
  const double dt = period_;
  if (cfg_.tau_lp > 0)
    lp_ += dt / (cfg_.tau_lp + dt) * (m.torque - lp_);
  else
    lp_ = m.torque;
  mean_ += dt / (cfg_.tau_hp + dt) * (lp_ - mean_);
  const double wanted = target_ - cfg_.alpha * (lp_ - mean_) / cfg_.impedance;
  u_ = limit(wanted, u_, c.flags);
  c.setpoint = u_;
  return c;
}

}  // namespace stickslip::control
