#include "stickslip/plant/torque_drag.hpp"

#include <cmath>

namespace stickslip::plant {

TorqueDrag soft_string(const Survey& s, const std::vector<StringElement>& elements,
                       double bottom_tension, double mu_wall, double bit_torque) {
  TorqueDrag td;
  const size_t n = elements.size();
  td.normal.assign(n, 0.0);
  td.tension.assign(n, 0.0);
  double F = bottom_tension;
  for (size_t k = n; k-- > 0;) {
    const StringElement& e = elements[k];
    const Vec3 a = tangent_at(s, e.md_top), b = tangent_at(s, e.md_bot);
    Vec3 t{a[0] + b[0], a[1] + b[1], a[2] + b[2]};
    const double tn = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (double& c : t) c /= tn;
    const double W = e.buoyed_weight * (e.md_bot - e.md_top);
    const double gt = t[2];  // g . t with g = (0, 0, 1)
    double lat2 = 0;
    for (int c = 0; c < 3; ++c) {
      const double g = c == 2 ? 1.0 : 0.0;
      const double l = F * (b[c] - a[c]) + W * (g - gt * t[c]);
      lat2 += l * l;
    }
    td.normal[k] = std::sqrt(lat2);
    F += W * gt;
    td.tension[k] = F;
    td.wall_torque += mu_wall * td.normal[k] * e.contact_radius;
  }
  td.hook_load = F;
  td.surface_torque = td.wall_torque + bit_torque;
  return td;
}

}  // namespace stickslip::plant
