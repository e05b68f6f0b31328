// The baselines' search spaces (search_space.hpp).
#include "stickslip/tune/search_space.hpp"

#include <algorithm>
#include <numbers>

#include "stickslip/common/error.hpp"
#include "stickslip/plant/linearize.hpp"

namespace stickslip::tune {

const std::vector<std::string>& tunable_controllers() {
  static const std::vector<std::string> n{"softspeed", "impedance"};
  return n;
}

SearchSpace search_space(const std::string& controller, const control::ControllerSettings& s,
                         const plant::Model& pm) {
  if (controller == "softspeed") {
    // SoftSpeed's three: the damping gain (kp = a Z), the virtual inertia and the tuning period;
    // the shipped 0s mean "the drive's inertia" and "the first fixed-top mode".
    const double mode = 2.0 * std::numbers::pi / plant::fixed_top_frequencies(pm).at(0);
    const double inertia = s.softspeed.inertia > 0 ? s.softspeed.inertia : pm.drive.inertia;
    const double period = s.softspeed.period > 0 ? s.softspeed.period : mode;
    return {controller, "softspeed",
            {{"a", 0.1, 3.0, s.softspeed.a},
             {"inertia", 0.05 * pm.drive.inertia, 3.0 * pm.drive.inertia, inertia},
             {"period", 0.5 * mode, 1.6 * mode, std::clamp(period, 0.5 * mode, 1.6 * mode)}}};
  }
  if (controller == "impedance") {
    return {controller, "impedance",
            {{"alpha", 0.1, 2.0, s.impedance.alpha},
             {"tau_hp", 0.2, 6.0, s.impedance.tau_hp},
             {"tau_lp", 0.0, 0.2, s.impedance.tau_lp}}};
  }
  std::string names;
  for (const auto& n : tunable_controllers()) names += (names.empty() ? "" : ", ") + n;
  throw InputError("CONTROLLER", "'" + controller + "' cannot be tuned (tunable: " + names + ")");
}

control::ControllerSettings with_params(const SearchSpace& sp, control::ControllerSettings s,
                                        const std::vector<double>& x) {
  for (std::size_t i = 0; i < sp.params.size(); ++i) {
    const std::string& k = sp.params[i].key;
    const double v = x.at(i);
    if (sp.controller == "softspeed") {
      if (k == "a") s.softspeed.a = v;
      else if (k == "inertia") s.softspeed.inertia = v;
      else if (k == "period") s.softspeed.period = v;
    } else if (sp.controller == "impedance") {
      if (k == "alpha") s.impedance.alpha = v;
      else if (k == "tau_hp") s.impedance.tau_hp = v;
      else if (k == "tau_lp") s.impedance.tau_lp = v;
    }
  }
  return s;
}

}  // namespace stickslip::tune
