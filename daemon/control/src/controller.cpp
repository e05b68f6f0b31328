#include "stickslip/control/controller.hpp"

#include <algorithm>

namespace stickslip::control {

double Controller::limit(double wanted, double previous, std::uint32_t& flags) const {
  const double d = limits_.slew * period_;
  double u = std::clamp(wanted, previous - d, previous + d);
  u = std::clamp(u, 0.0, limits_.omega_max);
  if (u != wanted) flags |= kRateLimited;
  return u;
}

}  // namespace stickslip::control
