#include "stickslip/plant/dynamics.hpp"

namespace stickslip::plant {

namespace {
inline double wall_torque(const Params& p, int i, double w) {
  if (p.wall_normal.empty() || p.wall_normal[i] == 0) return 0.0;
  FrictionLaw law = p.wall;
  law.normal = p.wall_normal[i];
  law.radius = p.wall_radius[i];
  return law.torque(w);
}
}  // namespace

void rhs(const Model& m, const Params& p, const double* x, const Input& in, double* xdot) {
  const Layout L = Layout::of(m);
  const int n = L.n;
  const double wtop = top_speed(m, x, in);
  double above = spring_torque(m, x, wtop, 0);  // torque in the spring above element i
  for (int i = 0; i < n; ++i) {
    const double wi = x[L.w(i)];
    const double below = (i + 1 < n) ? spring_torque(m, x, wi, i + 1) : 0.0;
    double t = above - below - m.v[i] * wi - wall_torque(p, i, wi);
    if (i == n - 1) t -= p.bit.torque(wi);
    xdot[L.w(i)] = t / m.j[i];
    xdot[L.phi(i)] = (i == 0 ? wtop : x[L.w(i - 1)]) - wi;
    above = below;
  }
  if (m.has_drive()) {
    const double tu = pi_torque_unsat(m, x, in.u);
    const double tm = saturate(tu, m.drive.torque_limit);
    const double ts = spring_torque(m, x, wtop, 0);
    xdot[L.w_td()] = (tm - ts) / m.drive.inertia;
    xdot[L.xi()] = (in.u - wtop) + (tm - tu) / m.drive.kp;
  }
}

Outputs outputs(const Model& m, const Params& p, const double* x, const Input& in) {
  const Layout L = Layout::of(m);
  Outputs o;
  o.top_drive_speed = top_speed(m, x, in);
  o.surface_torque = spring_torque(m, x, o.top_drive_speed, 0);
  o.bit_speed = x[L.w(L.n - 1)];
  o.bit_torque = p.bit.torque(o.bit_speed);
  if (m.has_drive())
    o.motor_torque = saturate(pi_torque_unsat(m, x, in.u), m.drive.torque_limit);
  else  // a speed source: the torque it must apply to follow its ramp
    o.motor_torque = o.surface_torque + m.drive.inertia * in.dudt;
  return o;
}

double steady_torque(const Model& m, const Params& p, double omega) {
  double t = p.bit.torque(omega);
  for (int i = 0; i < m.elements(); ++i) t += m.v[i] * omega + wall_torque(p, i, omega);
  return t;
}

std::vector<double> steady_state(const Model& m, const Params& p, double omega) {
  const Layout L = Layout::of(m);
  std::vector<double> x(L.size(), 0.0);
  // Torque through spring i carries everything below it: k_i phi_i = sum_{m>=i} friction_m.
  double below = p.bit.torque(omega);
  for (int i = L.n - 1; i >= 0; --i) {
    below += m.v[i] * omega + wall_torque(p, i, omega);
    x[L.w(i)] = omega;
    x[L.phi(i)] = below / m.k[i];
  }
  if (m.has_drive()) {
    x[L.w_td()] = omega;
    x[L.xi()] = below / m.drive.ki;  // integrator holds the surface torque
  }
  return x;
}

double stored_energy(const Model& m, const double* x) {
  const Layout L = Layout::of(m);
  double e = 0;
  for (int i = 0; i < L.n; ++i) {
    const double w = x[L.w(i)], f = x[L.phi(i)];
    e += 0.5 * m.j[i] * w * w + 0.5 * m.k[i] * f * f;
  }
  return e;
}

double power_in(const Model& m, const double* x, const Input& in) {
  const double wtop = top_speed(m, x, in);
  return spring_torque(m, x, wtop, 0) * wtop;
}

double power_dissipated(const Model& m, const Params& p, const double* x, const Input& in) {
  const Layout L = Layout::of(m);
  const double wtop = top_speed(m, x, in);
  double d = 0;
  for (int i = 0; i < L.n; ++i) {
    const double wi = x[L.w(i)];
    const double dw = (i == 0 ? wtop : x[L.w(i - 1)]) - wi;
    d += m.c[i] * dw * dw + m.v[i] * wi * wi + wall_torque(p, i, wi) * wi;
    if (i == L.n - 1) d += p.bit.torque(wi) * wi;
  }
  return d;
}

}  // namespace stickslip::plant
