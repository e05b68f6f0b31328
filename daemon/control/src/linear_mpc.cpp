// The linear MPC's internal models (linear_mpc.hpp).
#include "stickslip/control/linear_mpc.hpp"

#include <cmath>
#include <string>

#include "stickslip/common/error.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/model/reduced_dynamics.hpp"

namespace stickslip::control {

model::ReducedModel tangent_model(const model::ReducedModel& m, double u_lin) {
  if (!(u_lin > 0 && std::isfinite(u_lin)))
    throw InputError("linear_mpc.linearize_at", "is " + std::to_string(u_lin) + "; needs a speed > 0");
  Eigen::VectorXd x = m.x_op;
  if (!steady_state(m, u_lin, 0.0, x))
    throw InputError("linear_mpc.linearize_at", "the reduced model has no steady state found at " +
                                                    std::to_string(u_lin) + " rad/s");
  model::ReducedModel t;
  t.e_disturbance = disturbance_direction(m);
  Eigen::MatrixXd J;
  Eigen::VectorXd Ju, f;
  model::jacobian(m, x, u_lin, J, Ju);
  model::rhs(m, x, u_lin, f);  // ~0 at the steady state; kept so the tangent passes through it
  t.A = J;
  t.B = Ju;
  t.f0 = f - J * x - Ju * u_lin;
  t.c_bit = m.c_bit;  // the bit speed is affine in (x, u) already
  t.e_bit = m.e_bit;
  t.d_bit = m.d_bit;
  // surface torque: c_torque x + e_torque u + d_torque + sum_c g_c T_c(v_c), v_c linearised
  t.c_torque = m.c_torque;
  t.e_torque = m.e_torque;
  for (const auto& c : m.channels)
    if (c.g_torque != 0) {
      const double s = c.g_torque * c.law.slope(model::channel_speed(c, x, u_lin));
      t.c_torque += s * c.cy;
      t.e_torque += s * c.du;
    }
  t.d_torque = model::surface_torque(m, x, u_lin) - t.c_torque.dot(x) - t.e_torque * u_lin;
  t.x_op = x;
  t.u_op = u_lin;
  return t;
}

model::ReducedModel as_reduced(const model::LinearReducedModel& lin) {
  if (lin.order() == 0 || lin.C.rows() != 2)
    throw InputError("linear model", "needs y = [bit speed; surface torque]");
  if (std::abs(lin.D(0, 0)) > 1e-12)
    throw InputError("linear model", "bit speed with direct feed-through is not supported");
  model::ReducedModel m;
  m.A = lin.A;
  m.B = lin.B.col(0);
  m.f0 = -lin.B.col(0) * lin.u_op;
  m.c_bit = lin.C.row(0);
  m.d_bit = lin.y_op(0);
  m.c_torque = lin.C.row(1);
  m.e_torque = lin.D(1, 0);
  m.d_torque = lin.y_op(1) - lin.D(1, 0) * lin.u_op;
  m.x_op = Eigen::VectorXd::Zero(lin.order());
  m.u_op = lin.u_op;
  return m;
}

}  // namespace stickslip::control
