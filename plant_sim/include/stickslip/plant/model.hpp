#pragma once
// The lumped drill-string model of the thesis, eq. 3.27, generalised to any number of sections.
//
// Element i (0-based, 0 at the top) has inertia j[i] and sits below the spring k[i] with damping
// c[i] that joins it to element i-1 (or to the top drive for i = 0). States per element: its
// speed w_i and the twist phi_i = theta_{i-1} - theta_i of the spring above it.
//   j_i w_i' = c_i (w_{i-1}-w_i) + k_i phi_i - c_{i+1}(w_i - w_{i+1}) - k_{i+1} phi_{i+1}
//              - v_i w_i - Twall_i(w_i) - [i = last] Tbit(w_i)
//   phi_i'   = w_{i-1} - w_i                         (w_{-1} = top-drive speed)
// The Model is constant; what changes during a run (friction, weight on bit) is in Params.
#include <string>
#include <vector>

#include "stickslip/plant/friction.hpp"

namespace stickslip::plant {

enum class DriveKind { Ideal, PI };

struct TopDrive {
  DriveKind kind = DriveKind::Ideal;
  double slew_limit = 10.0;      // setpoint rate limit [rad/s^2]
  double inertia = 2900.0;       // [kg m^2]
  double torque_limit = 60000.0; // [N m]
  double kp = 0, ki = 0;         // PI speed loop gains [N m s/rad], [N m/rad]
};

// What may change during a run (scenario events): bit and wall friction.
struct Params {
  FrictionLaw bit;
  std::vector<double> wall_normal;  // per element wall normal force [N] (empty: none)
  FrictionLaw wall;                 // shape of the wall law (its `normal` is unused)
  std::vector<double> wall_radius;  // per element contact radius [m]
};

struct Model {
  std::string name;
  std::vector<double> k, j, c, v;  // per element: stiffness, inertia, damping, viscous to ground
  std::vector<int> section;        // per element: index of the section it came from
  std::vector<std::string> section_names;
  double element_length = 28.0;    // nominal [m]
  double impedance = 0;            // pipe characteristic impedance Ip*sqrt(G*rho) [N m s/rad]
  double string_length = 0;        // [m]
  TopDrive drive;
  Params nominal;

  int elements() const { return static_cast<int>(k.size()); }
  bool has_drive() const { return drive.kind == DriveKind::PI; }
  // 2 per element, plus top-drive speed and the PI integrator with the PI drive.
  int states() const { return 2 * elements() + (has_drive() ? 2 : 0); }
};

// State index layout. The integrator sees an interleaved order [drive..., phi_0, w_0, phi_1, w_1,
// ...] so the Jacobian is banded (half-bandwidth 2); `thesis_index` maps to eq. 3.27's order
// [w_0..w_{n-1}, phi_0..phi_{n-1}, (w_td, xi)] used by every public matrix.
struct Layout {
  int n = 0;      // elements
  int off = 0;    // 2 with the PI drive, else 0
  int w(int i) const { return off + 2 * i + 1; }
  int phi(int i) const { return off + 2 * i; }
  int w_td() const { return 1; }  // only with the drive
  int xi() const { return 0; }    // only with the drive
  int size() const { return off + 2 * n; }
  int thesis_index(int s) const {
    if (s < off) return 2 * n + (s == w_td() ? 0 : 1);
    int e = (s - off) / 2;
    return ((s - off) % 2 == 1) ? e : n + e;
  }
  static Layout of(const Model& m) { return Layout{m.elements(), m.has_drive() ? 2 : 0}; }
};

}  // namespace stickslip::plant
