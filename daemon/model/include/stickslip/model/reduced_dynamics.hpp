#pragma once
// Evaluation of the reduced model's right-hand side, outputs and Jacobians. Real-time safe: the
// caller passes preallocated vectors; nothing here allocates.
#include "stickslip/model/reduced_model.hpp"

namespace stickslip::model {

inline double bit_speed(const ReducedModel& m, const Eigen::VectorXd& x) {
  return m.c_bit.dot(x) + m.d_bit;
}
inline double surface_torque(const ReducedModel& m, const Eigen::VectorXd& x, double u) {
  return m.c_torque.dot(x) + m.d_torque + m.e_torque * u;
}

// xdot = A x + B u + sum E_c T_c(cy_c x + dy_c) + f0
inline void rhs(const ReducedModel& m, const Eigen::VectorXd& x, double u, Eigen::VectorXd& xdot) {
  xdot.noalias() = m.A * x;
  xdot += m.B * u + m.f0;
  for (const auto& c : m.channels) xdot += c.E * c.law.torque(c.cy.dot(x) + c.dy);
}

// Jx = d(xdot)/dx (r x r), Ju = d(xdot)/du (r).
inline void jacobian(const ReducedModel& m, const Eigen::VectorXd& x, Eigen::MatrixXd& Jx,
                     Eigen::VectorXd& Ju) {
  Jx = m.A;
  for (const auto& c : m.channels) Jx.noalias() += c.E * (c.law.slope(c.cy.dot(x) + c.dy) * c.cy);
  Ju = m.B;
}

}  // namespace stickslip::model
