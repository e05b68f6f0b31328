#pragma once
// The right-hand side of the string model, its analytic Jacobian, outputs, steady state and
// energy. Free functions over a constant Model and run-time Params (pinocchio style); states are
// in Layout's interleaved order. None of these allocate.
#include <vector>

#include "stickslip/plant/model.hpp"

namespace stickslip::plant {

// Ideal drive: `u` is the top-drive speed, `dudt` its rate (for the reported motor torque).
// PI drive: `u` is the rate-limited speed setpoint the drive's PI loop tracks.
struct Input {
  double u = 0;
  double dudt = 0;
};

struct Outputs {
  double top_drive_speed = 0;  // [rad/s]
  double motor_torque = 0;     // what the drive reports [N m]
  double surface_torque = 0;   // torque in the top spring [N m]
  double bit_speed = 0;        // [rad/s]
  double bit_torque = 0;       // [N m]
};

void rhs(const Model& m, const Params& p, const double* x, const Input& in, double* xdot);

// Calls set(row, col, value) for every structurally non-zero entry of d(xdot)/dx (interleaved
// order, half-bandwidth 2). Also gives d(xdot)/du through set_b(row, value).
template <class SetJ, class SetB>
void jacobian(const Model& m, const Params& p, const double* x, const Input& in, SetJ&& set,
              SetB&& set_b);

Outputs outputs(const Model& m, const Params& p, const double* x, const Input& in);

// Top-drive speed as the string sees it (the input, or the drive's speed state).
inline double top_speed(const Model& m, const double* x, const Input& in) {
  return m.has_drive() ? x[Layout::of(m).w_td()] : in.u;
}

// Torque in spring i (positive drives element i forward).
inline double spring_torque(const Model& m, const double* x, double w_above, int i) {
  const Layout L = Layout::of(m);
  return m.c[i] * (w_above - x[L.w(i)]) + m.k[i] * x[L.phi(i)];
}

// Drive motor torque (PI drive): saturated PI output, and the unsaturated one.
inline double pi_torque_unsat(const Model& m, const double* x, double setpoint) {
  const Layout L = Layout::of(m);
  return m.drive.kp * (setpoint - x[L.w_td()]) + m.drive.ki * x[L.xi()];
}
inline double saturate(double v, double lim) { return v > lim ? lim : (v < -lim ? -lim : v); }

// Equilibrium with every element turning at `omega` (and the drive settled there).
std::vector<double> steady_state(const Model& m, const Params& p, double omega);

// Kinetic + elastic energy; power put in by the top drive into the string; power dissipated.
double stored_energy(const Model& m, const double* x);
double power_in(const Model& m, const double* x, const Input& in);
double power_dissipated(const Model& m, const Params& p, const double* x, const Input& in);

// Total friction torque (bit + walls + viscous) of the string turning at omega: the surface
// torque in steady rotation.
double steady_torque(const Model& m, const Params& p, double omega);

}  // namespace stickslip::plant

#include "stickslip/plant/dynamics_jacobian.inl"
