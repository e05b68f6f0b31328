#pragma once
// Analytic Jacobian of rhs(); kept beside it so the two are read together.
namespace stickslip::plant {

template <class SetJ, class SetB>
void jacobian(const Model& m, const Params& p, const double* x, const Input& in, SetJ&& set,
              SetB&& set_b) {
  const Layout L = Layout::of(m);
  const int n = L.n;
  const bool drive = m.has_drive();
  // d(w_top)/d? : with the drive it is the state w_td, else the input.
  for (int i = 0; i < n; ++i) {
    const int wi = L.w(i), pi = L.phi(i);
    const double inv = 1.0 / m.j[i];
    // spring above
    double dself = -m.c[i] * inv - m.v[i] * inv;
    if (i == 0) {
      if (drive)
        set(wi, L.w_td(), m.c[0] * inv);
      else
        set_b(wi, m.c[0] * inv);
    } else {
      set(wi, L.w(i - 1), m.c[i] * inv);
    }
    set(wi, pi, m.k[i] * inv);
    if (i + 1 < n) {
      dself -= m.c[i + 1] * inv;
      set(wi, L.w(i + 1), m.c[i + 1] * inv);
      set(wi, L.phi(i + 1), -m.k[i + 1] * inv);
    }
    if (!p.wall_normal.empty() && p.wall_normal[i] != 0) {
      FrictionLaw w = p.wall;
      w.normal = p.wall_normal[i];
      w.radius = p.wall_radius[i];
      dself -= w.slope(x[wi]) * inv;
    }
    if (i == n - 1) dself -= p.bit.slope(x[wi]) * inv;
    set(wi, wi, dself);
    // twist above
    if (i == 0) {
      if (drive)
        set(pi, L.w_td(), 1.0);
      else
        set_b(pi, 1.0);
    } else {
      set(pi, L.w(i - 1), 1.0);
    }
    set(pi, wi, -1.0);
  }
  if (drive) {
    const double J = m.drive.inertia, kp = m.drive.kp, ki = m.drive.ki;
    const double tu = pi_torque_unsat(m, x, in.u);
    const bool sat = tu > m.drive.torque_limit || tu < -m.drive.torque_limit;
    // motor torque derivatives
    const double dTm_dw = sat ? 0.0 : -kp, dTm_dxi = sat ? 0.0 : ki, dTm_du = sat ? 0.0 : kp;
    // w_td' = (Tm - Ts)/J, Ts = c0 (w_td - w0) + k0 phi0
    set(L.w_td(), L.w_td(), (dTm_dw - m.c[0]) / J);
    set(L.w_td(), L.xi(), dTm_dxi / J);
    set(L.w_td(), L.w(0), m.c[0] / J);
    set(L.w_td(), L.phi(0), -m.k[0] / J);
    set_b(L.w_td(), dTm_du / J);
    // xi' = (u - w_td) + (Tsat - Tm)/kp  (back-calculation anti-windup)
    if (sat) {
      // saturated: xi' = Tsat/kp - (ki/kp) xi, independent of w_td and u
      set(L.xi(), L.w_td(), 0.0);
      set(L.xi(), L.xi(), -ki / kp);
      set_b(L.xi(), 0.0);
    } else {
      set(L.xi(), L.w_td(), -1.0);
      set(L.xi(), L.xi(), 0.0);
      set_b(L.xi(), 1.0);
    }
  }
}

}  // namespace stickslip::plant
