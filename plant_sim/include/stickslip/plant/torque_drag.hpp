#pragma once
// Soft-string torque and drag (Johancsik, Friesen & Dawson 1984) for a rotating string: each
// element is a cable lying on the low or high side of the hole, carrying tension but no bending.
// Working up from the bit, for an element from md_top to md_bot with buoyed weight W = w_b L,
// end tangents t_top, t_bot (minimum curvature) and mean direction t = (t_top + t_bot)/|..|:
//   N     = | F_bot (t_bot - t_top) + W (g - (g.t) t) |     (g = vertical down)
//   F_top = F_bot + W (g.t) = F_bot + W cos(inc)
//   dM    = mu N r
// In the vertical plane |t_bot - t_top| = 2 sin(dogleg/2) and the weight's part is W sin(inc)
// on the opposite side of a build, so N = |2 F sin(dogleg/2) - W sin(inc)|: Johancsik's
// sqrt((F da sin(inc))^2 + (F di + W sin(inc))^2) with its small-angle dogleg and the sign of di
// that makes tension pull the pipe to the inside of the curve. Rotation puts all of the wall
// friction into torque: no axial drag, so the hook load is the buoyed weight's axial part minus
// the weight on bit. Buckling and pipe stiffness are outside the model.
#include <vector>

#include "stickslip/plant/survey.hpp"

namespace stickslip::plant {

struct StringElement {
  double md_top = 0, md_bot = 0;  // [m]
  double buoyed_weight = 0;       // per length [N/m]
  double contact_radius = 0;      // [m]
};

struct TorqueDrag {
  std::vector<double> normal;   // per element wall normal force [N]
  std::vector<double> tension;  // per element axial force at its top [N] (tension > 0)
  double hook_load = 0;         // axial force at the top of the string [N]
  double wall_torque = 0;       // sum of mu N r [N m]
  double surface_torque = 0;    // wall_torque + the bit torque given [N m]
};

// Elements top to bottom, contiguous. bottom_tension is the axial force below the last element
// (minus the weight on bit); mu_wall the friction factor of the wall.
TorqueDrag soft_string(const Survey& s, const std::vector<StringElement>& elements,
                       double bottom_tension, double mu_wall, double bit_torque);

}  // namespace stickslip::plant
