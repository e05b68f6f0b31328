#pragma once
// The scenario sets of `stickslip eval`: main (cure and two steps per slew limit), sweep (the
// cure over slew limits), phases (the cure at ten switch-on times), robust (friction, noise,
// WOB, switch-on towards another speed), model-error (the cure on a plant unlike the
// commissioned one: PlantError; not in "all").
#include <string>
#include <vector>

#include "stickslip/eval/scenario.hpp"
#include "stickslip/eval/well_targets.hpp"

namespace stickslip::eval {

struct ScenarioJob {
  std::string set;
  ScenarioSpec spec;
};

struct SetOptions {
  std::vector<std::string> sets{"main"};  // main sweep robust phases all
  std::vector<double> slews{10, 1};       // slew limits of the main set [rad/s^2]
  std::vector<double> sweep{0.5, 1, 2, 3, 5, 10, 20};  // slew limits of the sweep [rad/s^2]
  double t_end = 40;                      // minimum simulated time per run [s]
  WellTargets targets;                    // the well's (default: the reference well's)
  // The model-error set's second switch-on time [s]: each case also runs switched on then (the
  // worst phase of the phase sweep on the nominal plant); < 0: none.
  double error_phase = -1;
};

constexpr int kPhases = 10;  // switch-on times over one stick-slip period, targets.phase_step apart

// What --set takes.
const std::vector<std::string>& scenario_set_names();

// The scenarios of the chosen sets, in table order.
std::vector<ScenarioJob> scenario_jobs(const SetOptions& o);

}  // namespace stickslip::eval
