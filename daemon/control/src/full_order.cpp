// Exact embedding of the lumped string (ideal drive) in the ReducedModel form.
#include "stickslip/control/full_order.hpp"

#include "stickslip/common/error.hpp"

namespace stickslip::control {

model::ReducedModel full_order_model(const plant::Model& pm, double omega_op) {
  if (pm.has_drive()) throw InputError(pm.name, "full_order_model needs an ideal drive");
  for (double w : pm.nominal.wall_normal)
    if (w != 0) throw InputError(pm.name, "full_order_model does not model wall friction");
  const int n = pm.elements();
  model::ReducedModel m;
  m.A.setZero(2 * n, 2 * n);
  m.B.setZero(2 * n);
  m.f0.setZero(2 * n);
  auto W = [](int i) { return i; };
  auto P = [n](int i) { return n + i; };
  for (int i = 0; i < n; ++i) {
    const double ji = pm.j[i];
    // c_i (w_{i-1} - w_i) + k_i phi_i
    if (i > 0)
      m.A(W(i), W(i - 1)) += pm.c[i] / ji;
    else
      m.B(W(0)) += pm.c[0] / ji;
    m.A(W(i), W(i)) -= pm.c[i] / ji;
    m.A(W(i), P(i)) += pm.k[i] / ji;
    // - c_{i+1}(w_i - w_{i+1}) - k_{i+1} phi_{i+1}
    if (i + 1 < n) {
      m.A(W(i), W(i)) -= pm.c[i + 1] / ji;
      m.A(W(i), W(i + 1)) += pm.c[i + 1] / ji;
      m.A(W(i), P(i + 1)) -= pm.k[i + 1] / ji;
    }
    m.A(W(i), W(i)) -= pm.v[i] / ji;
    // phi_i' = w_{i-1} - w_i
    if (i > 0)
      m.A(P(i), W(i - 1)) += 1;
    else
      m.B(P(0)) += 1;
    m.A(P(i), W(i)) -= 1;
  }
  model::FrictionChannel bit;
  bit.E.setZero(2 * n);
  bit.E(W(n - 1)) = -1.0 / pm.j[n - 1];
  bit.cy.setZero(2 * n);
  bit.cy(W(n - 1)) = 1;
  bit.dy = 0;
  bit.law = pm.nominal.bit;
  m.channels.push_back(bit);
  m.c_bit.setZero(2 * n);
  m.c_bit(W(n - 1)) = 1;
  m.d_bit = 0;
  m.c_torque.setZero(2 * n);
  m.c_torque(W(0)) = -pm.c[0];
  m.c_torque(P(0)) = pm.k[0];
  m.e_torque = pm.c[0];
  m.d_torque = 0;
  m.u_op = omega_op;
  // Steady state at omega_op: all speeds omega, twists carry the friction below each spring.
  m.x_op.setZero(2 * n);
  double below = pm.nominal.bit.torque(omega_op);
  for (int i = n - 1; i >= 0; --i) {
    m.x_op(W(i)) = omega_op;
    below += pm.v[i] * omega_op;
    m.x_op(P(i)) = below / pm.k[i];
  }
  return m;
}

}  // namespace stickslip::control
