#include "stickslip/daemon/supervision.hpp"

namespace stickslip::daemon {

using supervisor::Mode;

Supervision::Supervision(const DaemonConfig& cfg, double torque_hysteresis)
    : period_(cfg.period()), sm_(cfg.sm), policy_(cfg.max_shifts),
      guard_(cfg.omega_min, cfg.limits.omega_max, cfg.limits.slew, cfg.period()),
      speed_guard_(cfg.guard), monitor_(cfg.mismatch, cfg.period(), torque_hysteresis) {}

supervisor::Observations Supervision::observe(bool plant_fresh, bool driller_fresh,
                                              bool driller_enable,
                                              bool bad_frame_burst) const noexcept {
  supervisor::Observations o;
  o.plant_fresh = plant_fresh;
  o.operator_fresh = driller_fresh;
  o.operator_enable = driller_enable;
  o.bad_frame_burst = bad_frame_burst;
  o.estimator_ok = estimator_ok_;
  o.miss_streak = policy_.misses_in_row();
  o.fail_streak = fail_streak_;
  o.good_streak = good_streak_;
  return o;
}

bool Supervision::step_guard(supervisor::Observations& o, double speed, double target) noexcept {
  const Mode m = sm_.mode();
  const bool engaged = (m == Mode::Active || m == Mode::Fallback) && o.operator_fresh &&
                       o.operator_enable && o.plant_fresh && !o.bad_frame_burst;
  const bool tripped =
      speed_guard_.step(speed, target, engaged, period_) != supervisor::GuardTrip::None;
  o.speed_guard = speed_guard_.tripped();
  return tripped;
}

supervisor::Transition Supervision::step_mode(const supervisor::Observations& o) noexcept {
  transitioned_ = false;
  const supervisor::Transition tr = sm_.step(o);
  if (tr) {
    last_tr_ = tr;
    transitioned_ = true;
    if (tr.to == Mode::Active && tr.from == Mode::Fallback) policy_.reset();
  }
  return tr;
}

double Supervision::on_plan(const supervisor::Plan& p, bool estimator_ok) noexcept {
  ++good_streak_;
  fail_streak_ = 0;
  estimator_ok_ = estimator_ok;
  return policy_.on_answer(p);
}

bool Supervision::on_failure(bool answered, double& u) noexcept {
  good_streak_ = 0;
  if (answered) ++fail_streak_;
  return policy_.on_miss(u);
}

void Supervision::on_tracking(bool good, bool estimator_ok) noexcept {
  if (!good) {
    good_streak_ = 0;
    return;
  }
  ++good_streak_;
  estimator_ok_ = estimator_ok;
}

void Supervision::restart() noexcept {
  policy_.reset();
  good_streak_ = fail_streak_ = 0;
}

void Supervision::disengage() noexcept {
  restart();
  estimator_ok_ = true;
}

}  // namespace stickslip::daemon
