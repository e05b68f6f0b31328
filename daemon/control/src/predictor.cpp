// RK4 with exact discrete sensitivities on the reduced model (see predictor.hpp).
#include "stickslip/control/predictor.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/model/reduced_dynamics.hpp"

namespace stickslip::control {

Predictor::Predictor(const model::ReducedModel& m, int columns, int dist_column)
    : m_(m), cols_(columns), dist_col_(dist_column) {
  const int r = m.order();
  e_dist_ = disturbance_direction(m);
  for (auto* v : {&k1_, &k2_, &k3_, &k4_, &xs_}) v->setZero(r);
  for (auto* M : {&K1_, &K2_, &K3_, &K4_, &Ss_}) M->setZero(r, columns);
  row_.setZero(columns);
}

void Predictor::f(const Eigen::VectorXd& x, double u, double d, Eigen::VectorXd& xdot) const {
  model::rhs(m_, x, u, xdot);
  if (d != 0) xdot += d * e_dist_;
}

void Predictor::fs(const Eigen::VectorXd& x, const Eigen::MatrixXd& S, const InputPoint& u,
                   Eigen::MatrixXd& K) {
  K.noalias() = m_.A * S;
  for (const auto& c : m_.channels) {
    const double slope = c.law.slope(model::channel_speed(c, x, u.u));
    if (slope == 0) continue;
    // dv_c/dp = cy_c S + du_c du/dp
    row_.noalias() = c.cy * S;
    if (c.du != 0) {
      if (u.i0 >= 0) row_(u.i0) += c.du * u.w0;
      if (u.i1 >= 0) row_(u.i1) += c.du * u.w1;
    }
    for (int j = 0; j < cols_; ++j) K.col(j) += (slope * row_(j)) * c.E;
  }
  if (u.i0 >= 0) K.col(u.i0) += u.w0 * m_.B;
  if (u.i1 >= 0) K.col(u.i1) += u.w1 * m_.B;
  if (dist_col_ >= 0) K.col(dist_col_) += e_dist_;
}

void Predictor::step(Eigen::VectorXd& x, Eigen::MatrixXd* S, double h, double d,
                     const InputPoint u[3]) {
  const double h2 = 0.5 * h;
  f(x, u[0].u, d, k1_);
  if (S) fs(x, *S, u[0], K1_);
  xs_ = x + h2 * k1_;
  if (S) Ss_ = *S + h2 * K1_;
  f(xs_, u[1].u, d, k2_);
  if (S) fs(xs_, Ss_, u[1], K2_);
  xs_ = x + h2 * k2_;
  if (S) Ss_ = *S + h2 * K2_;
  f(xs_, u[1].u, d, k3_);
  if (S) fs(xs_, Ss_, u[1], K3_);
  xs_ = x + h * k3_;
  if (S) Ss_ = *S + h * K3_;
  f(xs_, u[2].u, d, k4_);
  if (S) fs(xs_, Ss_, u[2], K4_);
  x += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  if (S) *S += (h / 6.0) * (K1_ + 2.0 * K2_ + 2.0 * K3_ + K4_);
}

Eigen::VectorXd disturbance_direction(const model::ReducedModel& m) {
  if (m.e_disturbance.size() == m.order()) return m.e_disturbance;
  if (!m.channels.empty()) return m.channels[0].E;
  return 1e-3 * m.B;
}

namespace {
void jac(const model::ReducedModel& m, const Eigen::VectorXd& x, double u, Eigen::MatrixXd& J) {
  J = m.A;
  for (const auto& c : m.channels)
    J.noalias() += (c.law.slope(model::channel_speed(c, x, u)) * c.E) * c.cy;
}
}  // namespace

double spectral_radius(const model::ReducedModel& m) {
  Eigen::MatrixXd J;
  jac(m, m.x_op, m.u_op, J);
  Eigen::EigenSolver<Eigen::MatrixXd> es(J, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

double rk4_stable_step(const model::ReducedModel& m, double h_max) {
  return std::min(h_max, 2.0 / std::max(1e-9, spectral_radius(m)));
}

bool steady_state(const model::ReducedModel& m, double u, double d, Eigen::VectorXd& x) {
  const int r = m.order();
  if (x.size() != r) x = m.x_op;
  Predictor p(m, 0);
  Eigen::VectorXd F(r);
  Eigen::MatrixXd J(r, r);
  for (int it = 0; it < 50; ++it) {
    p.f(x, u, d, F);
    jac(m, x, u, J);
    Eigen::VectorXd dx = J.partialPivLu().solve(F);
    if (!dx.allFinite()) return false;
    x -= dx;
    if (dx.norm() <= 1e-10 * (1.0 + x.norm())) return true;
  }
  return false;
}

SteadyTorque::SteadyTorque(const model::ReducedModel& m)
    : m_(m), p_(m, 0), x_(m.x_op), xn_(m.x_op), F_(m.order()), dx_(m.order()),
      J_(m.order(), m.order()), lu_(m.order()) {
  steady_state(m, m.u_op, 0.0, x_);
}

bool SteadyTorque::torque(double u, double d, double& out) {
  constexpr int kIterations = 8;  // from the last steady state: 1-3 on a slow target or d
  xn_ = x_;
  bool ok = false;
  for (int it = 0; it < kIterations && !ok; ++it) {
    p_.f(xn_, u, d, F_);
    jac(m_, xn_, u, J_);
    lu_.compute(J_);
    dx_.noalias() = lu_.solve(F_);
    if (!dx_.allFinite()) break;
    xn_ -= dx_;
    ok = dx_.norm() <= 1e-9 * (1.0 + xn_.norm());
  }
  if (ok) x_ = xn_;
  out = model::surface_torque(m_, x_, u);
  return ok;
}

}  // namespace stickslip::control
