// The scenario sets of `stickslip eval` (scenario_sets.hpp).
#include "stickslip/eval/scenario_sets.hpp"

#include <algorithm>
#include <cstdio>

namespace stickslip::eval {

namespace {

bool wants(const SetOptions& o, const char* set) {
  for (auto& x : o.sets)
    if (x == set || x == "all") return true;
  return false;
}

void main_set(const SetOptions& o, std::vector<ScenarioJob>& jobs) {
  const WellTargets& t = o.targets;
  for (double s : o.slews) {
    jobs.push_back({"main", cure_scenario(s, t)});
    jobs.push_back({"main", step_scenario(t.cure, t.stable, s, t)});
    jobs.push_back({"main", step_scenario(t.second_from, t.second_to, s, t)});
  }
}

void sweep_set(const SetOptions& o, std::vector<ScenarioJob>& jobs) {
  for (double s : o.sweep) {
    auto sp = cure_scenario(s, o.targets);
    sp.name = "sweep cure";
    jobs.push_back({"sweep", sp});
  }
}

// The cure time depends on where in the stick-slip cycle the controller is switched on (the
// bit stuck and winding up, or slipping): ten switch-on times over one measured period.
void phases_set(const WellTargets& t, std::vector<ScenarioJob>& jobs) {
  for (int k = 0; k < kPhases; ++k) {
    auto sp = cure_scenario(10, t);
    sp.t_on = t.t_on + t.phase_step * k;
    sp.t_end = sp.t_on + t.after;
    char nm[48];
    std::snprintf(nm, sizeof nm, "cure on at %.2f s", sp.t_on);
    sp.name = nm;
    jobs.push_back({"phases", sp});
  }
}

void robust_set(const WellTargets& t, std::vector<ScenarioJob>& jobs) {
  for (double f : {0.8, 1.2}) {
    auto sp = cure_scenario(10, t);
    sp.friction_scale = f;
    sp.name = f < 1 ? "cure friction -20%" : "cure friction +20%";
    jobs.push_back({"robust", sp});
  }
  auto n = cure_scenario(10, t);
  n.noise_rel = 0.01;
  n.name = "cure torque noise 1%";
  jobs.push_back({"robust", n});
  auto w = step_scenario(t.cure, t.cure, 10, t);
  w.t_step = -1;
  w.wob_step = 0.3;
  w.t_wob = 5;
  char nm[48];
  std::snprintf(nm, sizeof nm, "WOB +30%% at %g", t.cure);
  w.name = nm;
  jobs.push_back({"robust", w});
  // Switched on in stick-slip towards another speed: the NMPC's wave pause applies.
  for (double r1 : {t.stable, t.low}) jobs.push_back({"robust", cure_to_scenario(r1, 10, t)});
}

// The cure on a plant that differs from the commissioned one (issue 32's list): the string's
// length and stiffness, wall and bit friction, the bit law, the weight on bit, the torque
// sensor, a slower drive ("slow drive": PI gains halved, inertia +50 %). Names without commas
// (summary.csv).
// With error_phase >= 0 each case runs a second time switched on then (the worst phase of the
// phase sweep on the nominal plant), named "... (phase)".
void model_error_set(const SetOptions& o, std::vector<ScenarioJob>& jobs) {
  const WellTargets& t = o.targets;
  const auto add = [&](const char* name, auto change) {
    auto sp = cure_scenario(10, t);
    sp.name = name;
    change(sp);
    jobs.push_back({"model-error", sp});
    if (o.error_phase < 0) return;
    sp.t_on = o.error_phase;
    sp.t_end = sp.t_on + t.after;
    sp.name += " (phase)";
    jobs.push_back({"model-error", sp});
  };
  for (double s : {0.8, 0.9, 1.1, 1.2}) {
    char nm[48];
    std::snprintf(nm, sizeof nm, "cure length %+.0f%%", 100 * (s - 1));
    add(nm, [s](ScenarioSpec& sp) { sp.error.length = s; });
  }
  add("cure stiffness -10%", [](ScenarioSpec& sp) { sp.error.stiffness = 0.9; });
  add("cure stiffness +10%", [](ScenarioSpec& sp) { sp.error.stiffness = 1.1; });
  add("cure wall mu -30%", [](ScenarioSpec& sp) { sp.error.wall_friction = 0.7; });
  add("cure wall mu +30%", [](ScenarioSpec& sp) { sp.error.wall_friction = 1.3; });
  add("cure bit mu -30%", [](ScenarioSpec& sp) { sp.error.bit_friction = 0.7; });
  add("cure bit mu +30%", [](ScenarioSpec& sp) { sp.error.bit_friction = 1.3; });
  add("cure bit p 1.5", [](ScenarioSpec& sp) { sp.error.bit_p = 1.5; });
  add("cure bit p 3", [](ScenarioSpec& sp) { sp.error.bit_p = 3.0; });
  add("cure WOB -30%", [](ScenarioSpec& sp) { sp.error.wob = 0.7; });
  add("cure WOB +30%", [](ScenarioSpec& sp) { sp.error.wob = 1.3; });
  add("cure sensor bias -5%", [](ScenarioSpec& sp) { sp.error.sensor_bias = -0.05; });
  add("cure sensor bias +5%", [](ScenarioSpec& sp) { sp.error.sensor_bias = 0.05; });
  add("cure sensor gain -3%", [](ScenarioSpec& sp) { sp.error.sensor_scale = 0.97; });
  add("cure sensor gain +3%", [](ScenarioSpec& sp) { sp.error.sensor_scale = 1.03; });
  add("cure slow drive", [](ScenarioSpec& sp) {
    sp.error.drive_gain = 0.5;
    sp.error.drive_inertia = 1.5;
  });
}

}  // namespace

const std::vector<std::string>& scenario_set_names() {
  static const std::vector<std::string> n{"main", "sweep", "robust", "phases", "model-error", "all"};
  return n;
}

std::vector<ScenarioJob> scenario_jobs(const SetOptions& o) {
  std::vector<ScenarioJob> jobs;
  if (wants(o, "main")) main_set(o, jobs);
  if (wants(o, "sweep")) sweep_set(o, jobs);
  if (wants(o, "phases")) phases_set(o.targets, jobs);
  if (wants(o, "robust")) robust_set(o.targets, jobs);
  // not in "all": 19 more cures a controller
  if (std::find(o.sets.begin(), o.sets.end(), "model-error") != o.sets.end())
    model_error_set(o, jobs);
  for (auto& j : jobs) j.spec.t_end = std::max(j.spec.t_end, o.t_end);
  return jobs;
}

}  // namespace stickslip::eval
