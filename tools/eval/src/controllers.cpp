#include "stickslip/eval/controllers.hpp"

namespace stickslip::eval {

const std::vector<std::string>& controller_order() {
  static const std::vector<std::string> n{"stiff-pi", "softspeed", "impedance", "linear-mpc", "nmpc"};
  return n;
}

}  // namespace stickslip::eval
