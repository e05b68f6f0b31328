// EKF with an integrating bit-torque disturbance and the mean-speed identity (estimator.hpp).
#include "stickslip/control/estimator.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/model/reduced_dynamics.hpp"

namespace stickslip::control {

Ekf::Ekf(const model::ReducedModel& m, const EstimatorConfig& cfg, double period)
    : m_(m),
      cfg_(cfg),
      period_(period),
      r_(m.order()),
      substeps_(std::max(
          1, static_cast<int>(std::ceil(period / rk4_stable_step(m, cfg.h_max) - 1e-9)))),
      ramp_(cfg.q_disturbance_rate > 0),
      pred_(m, m.order() + 1, m.order()) {
  const int n = r_ + 1 + (ramp_ ? 1 : 0);
  if (cfg.tau_disturbance_rate > 0) rate_decay_ = std::exp(-period / cfg.tau_disturbance_rate);
  x_ = m.x_op;
  xs_.setZero(r_);
  S_.setZero(r_, r_ + 1);
  F_.setZero(n, n);
  P_.setZero(n, n);
  tmp_.setZero(n, n);
  Pn_.setZero(n, n);  // sized once: the regime switches copy into it on the control path
  H_.setZero(n);
  PH_.setZero(n);
  // Continuous process noise, discretised to first order over one period.
  Q_.setZero(n, n);
  const Eigen::VectorXd e = disturbance_direction(m);
  Q_.topLeftCorner(r_, r_) += cfg.q_friction * e * e.transpose();
  Qf_ = (cfg.q_friction * period) * e * e.transpose();
  Q_.topLeftCorner(r_, r_) += cfg.q_input * m.B * m.B.transpose();
  Q_(r_, r_) = cfg.q_disturbance;
  Q_ *= period;
  // The ramp's rate: the integrated random walk's exact discrete covariance over one period
  // (with a decaying rate, tau_disturbance_rate >> period, the same to first order).
  if (ramp_) {
    const double q = cfg.q_disturbance_rate, T = period;
    Q_(r_, r_) += q * T * T * T / 3.0;
    Q_(r_, r_ + 1) = Q_(r_ + 1, r_) = q * T * T / 2.0;
    Q_(r_ + 1, r_ + 1) = q * T;
  }
  const double eps = 1e-9 * (1.0 + Q_.trace() / n);
  Q_.diagonal().array() += eps;
  x_init_ = m.x_op;
  // A converged covariance to start from: iterate the filter at the operating point.
  P_ = Q_ * 100.0;
  steady_state(m, m.u_op, 0.0, x_init_);
  P0_ = P_;
  reset(m.u_op, predicted_torque(m.u_op));
  for (int i = 0; i < 400; ++i) {
    Measurement meas{m.u_op, 0};
    meas.torque = predicted_torque(m.u_op);
    update(m.u_op, m.u_op, meas);
  }
  P0_ = P_;
  var0_ = bit_speed_variance();
}

double Ekf::bit_speed() const { return model::bit_speed(m_, x_, u_) + bias_; }

double Ekf::bit_speed_variance() const {
  double v = 0;
  for (int j = 0; j < r_; ++j)
    for (int i = 0; i < r_; ++i) v += m_.c_bit(i) * P_(i, j) * m_.c_bit(j);
  return v;
}

double Ekf::predicted_torque(double u) const { return model::surface_torque(m_, x_, u); }

// H = d(surface torque)/dz at (x_, u): c_torque + sum_c g_c slope_c cy_c; 0 for d.
void Ekf::output_jacobian(double u) {
  H_.head(r_) = m_.c_torque.transpose();
  for (const auto& c : m_.channels)
    if (c.g_torque != 0)
      H_.head(r_) += (c.g_torque * c.law.slope(model::channel_speed(c, x_, u))) * c.cy.transpose();
}

// Each channel with speed v = cy x + du u + dy < 0: z += P g (0 - v) / (g' P g), g = [cy; 0],
// the smallest change in P's metric that brings v to 0 (d moves by its covariance with x).
void Ekf::keep_forward(double u) {
  const int n = static_cast<int>(P_.rows());
  for (const auto& c : m_.channels) {
    const double v = model::channel_speed(c, x_, u);
    if (!(v < 0)) continue;
    PH_.noalias() = P_.leftCols(r_) * c.cy.transpose();
    const double s = c.cy.dot(PH_.head(r_));
    if (!(s > 0)) continue;
    const double k = -v / s;
    x_ += k * PH_.head(r_);
    d_ += k * PH_(r_);
    if (n > r_ + 1) dd_ += k * PH_(r_ + 1);
  }
}

// Entering a scaled regime, the covariance as configured goes on beside it (Pn_, propagated and
// updated on the same state and Jacobians); leaving it, the filter takes that covariance back,
// so it resumes as if the friction noise had never been scaled.
void Ekf::set_friction_noise_scale(double s) {
  if (s != 1.0 && friction_scale_ == 1.0) Pn_ = P_;
  if (s == 1.0 && friction_scale_ != 1.0) P_ = Pn_;
  friction_scale_ = s;
}

void Ekf::reset(double u, double torque) {
  Eigen::VectorXd& x = x_;
  x = x_init_;
  if (!steady_state(m_, u, 0.0, x)) x = x_init_;
  d_ = 0;
  // d from the torque the model misses in steady state (dT/dd = 1 at steady rotation, roughly).
  d_ = torque - predicted_torque(u);
  dd_ = 0;
  Eigen::VectorXd xd = x;
  if (steady_state(m_, u, d_, xd)) x = xd;
  P_ = P0_;
  if (friction_scale_ != 1.0) Pn_ = P0_;
  u_ = u;
  innov_ = innov_var_ = 0;
  lp_td_ = u;
  lp_bit_ = model::bit_speed(m_, x_, u);
  bias_ = lp_td_ - lp_bit_;
}

void Ekf::predict(double u_from, double u_to) {
  // RK4 with the transition matrix [dx/dx0, dx/dd].
  S_.setZero();
  for (int i = 0; i < r_; ++i) S_(i, i) = 1.0;
  const double h = period_ / substeps_;
  for (int s = 0; s < substeps_; ++s) {
    const double a0 = static_cast<double>(s) / substeps_, a1 = (s + 1.0) / substeps_;
    InputPoint u[3];
    u[0].u = u_from + a0 * (u_to - u_from);
    u[2].u = u_from + a1 * (u_to - u_from);
    u[1].u = 0.5 * (u[0].u + u[2].u);
    pred_.step(x_, &S_, h, d_, u);
  }
  F_.setZero();
  F_.topLeftCorner(r_, r_ + 1) = S_;
  F_(r_, r_) = 1.0;
  if (ramp_) {
    // The states saw d held over the period; the ramp moves it by dd T, half of which (on
    // average) the states would have seen: dx/ddd ~ (dx/dd) T / 2.
    F_.block(0, r_ + 1, r_, 1) = S_.col(r_) * (0.5 * period_);
    F_(r_, r_ + 1) = period_;
    F_(r_ + 1, r_ + 1) = rate_decay_;
    d_ += dd_ * period_;
    dd_ *= rate_decay_;
  }
  tmp_.noalias() = F_ * P_;
  P_.noalias() = tmp_ * F_.transpose();
  P_ += Q_;
  if (friction_scale_ != 1.0) {
    P_.topLeftCorner(r_, r_) += (friction_scale_ - 1.0) * Qf_;
    tmp_.noalias() = F_ * Pn_;
    Pn_.noalias() = tmp_ * F_.transpose();
    Pn_ += Q_;
  }
  u_ = u_to;
}

std::uint32_t Ekf::update(double u_from, double u_to, const Measurement& meas) {
  const int n = static_cast<int>(P_.rows());
  predict(u_from, u_to);
  // Update with the torque (scalar measurement).
  const double y = model::surface_torque(m_, x_, u_to);
  output_jacobian(u_to);
  PH_.noalias() = P_ * H_;
  const double s = H_.dot(PH_) + cfg_.r_torque;
  const double innov = meas.torque - y;
  innov_ = innov;
  innov_var_ = s;
  x_ += (innov / s) * PH_.head(r_);
  d_ += (innov / s) * PH_(r_);
  if (ramp_) dd_ += (innov / s) * PH_(r_ + 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) P_(i, j) -= PH_(i) * PH_(j) / s;
  tmp_ = 0.5 * (P_ + P_.transpose());
  P_ = tmp_;
  if (friction_scale_ != 1.0) {  // the covariance as configured, on the same Jacobian
    PH_.noalias() = Pn_ * H_;
    const double sn = H_.dot(PH_) + cfg_.r_torque;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) Pn_(i, j) -= PH_(i) * PH_(j) / sn;
    tmp_ = 0.5 * (Pn_ + Pn_.transpose());
    Pn_ = tmp_;
  }
  if (cfg_.forward_only) keep_forward(u_to);
  std::uint32_t flags = kOk;
  if (!x_.allFinite() || !P_.allFinite() || !std::isfinite(d_) || !std::isfinite(dd_)) {
    reset(u_to, meas.torque);
    flags |= kEstimatorReset;
  }
  // Mean-speed identity for the bit-speed bias.
  const double a = period_ / (cfg_.tau_lowpass + period_);
  lp_td_ += a * (meas.top_drive_speed - lp_td_);
  lp_bit_ += a * (model::bit_speed(m_, x_, u_to) - lp_bit_);
  bias_ += period_ / (cfg_.tau_bias + period_) * ((lp_td_ - lp_bit_) - bias_);
  return flags;
}

}  // namespace stickslip::control
