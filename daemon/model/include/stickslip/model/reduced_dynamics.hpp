#pragma once
// Evaluation of the reduced model's right-hand side, outputs and Jacobians. Real-time safe: the
// caller passes preallocated vectors of the right size; nothing here allocates (tested in
// tests/reduction/test_reduced_dynamics.cpp with a counting global operator new).
#include "stickslip/model/reduced_model.hpp"

namespace stickslip::model {

// Speed seen by friction channel c.
inline double channel_speed(const FrictionChannel& c, const Eigen::VectorXd& x, double u) {
  return c.cy.dot(x) + c.du * u + c.dy;
}

inline double bit_speed(const ReducedModel& m, const Eigen::VectorXd& x, double u) {
  return m.c_bit.dot(x) + m.e_bit * u + m.d_bit;
}
// Without u: exact for truncated models (e_bit = 0); residualized ones need the 3-argument form.
inline double bit_speed(const ReducedModel& m, const Eigen::VectorXd& x) {
  return m.c_bit.dot(x) + m.d_bit;
}

inline double surface_torque(const ReducedModel& m, const Eigen::VectorXd& x, double u) {
  double t = m.c_torque.dot(x) + m.d_torque + m.e_torque * u;
  for (const auto& c : m.channels)
    if (c.g_torque != 0) t += c.g_torque * c.law.torque(channel_speed(c, x, u));
  return t;
}

// xdot = A x + B u + sum E_c T_c(v_c) + f0
inline void rhs(const ReducedModel& m, const Eigen::VectorXd& x, double u, Eigen::VectorXd& xdot) {
  xdot.noalias() = m.A * x;
  xdot += m.B * u + m.f0;
  for (const auto& c : m.channels) xdot += c.E * c.law.torque(channel_speed(c, x, u));
}

// Jx = d(xdot)/dx (r x r), Ju = d(xdot)/du (r).
inline void jacobian(const ReducedModel& m, const Eigen::VectorXd& x, double u,
                     Eigen::MatrixXd& Jx, Eigen::VectorXd& Ju) {
  Jx = m.A;
  Ju = m.B;
  for (const auto& c : m.channels) {
    const double s = c.law.slope(channel_speed(c, x, u));
    Jx.noalias() += c.E * (s * c.cy);
    if (c.du != 0) Ju += (s * c.du) * c.E;
  }
}
// Without u: exact when every du_c = 0 (truncated models).
inline void jacobian(const ReducedModel& m, const Eigen::VectorXd& x, Eigen::MatrixXd& Jx,
                     Eigen::VectorXd& Ju) {
  jacobian(m, x, 0.0, Jx, Ju);
}

}  // namespace stickslip::model
