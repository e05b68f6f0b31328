#pragma once
// What `stickslip tune` may change for each baseline: its own parameters, each a key of its
// controllers.toml section with a box the search stays in (set from the well where the
// parameter is physical: the drive inertia, the first fixed-top mode's period).
#include <string>
#include <vector>

#include "stickslip/control/factory.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::tune {

struct TuneParam {
  std::string key;            // in the controller's section of controllers.toml
  double lo = 0, hi = 1;      // the search box
  double start = 0;           // the shipped setting (resolved from the well where it is 0)
};

struct SearchSpace {
  std::string controller;     // "softspeed", "impedance"
  std::string section;        // its controllers.toml table
  std::vector<TuneParam> params;
};

// Throws InputError for a controller that has no search space (naming those that have).
SearchSpace search_space(const std::string& controller, const control::ControllerSettings& s,
                         const plant::Model& plant);
// The settings with x (one value per parameter, in order) in place.
control::ControllerSettings with_params(const SearchSpace& sp, control::ControllerSettings s,
                                        const std::vector<double>& x);
const std::vector<std::string>& tunable_controllers();

}  // namespace stickslip::tune
