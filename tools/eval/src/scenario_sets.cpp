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
  for (double s : o.slews) {
    jobs.push_back({"main", cure_scenario(s)});
    jobs.push_back({"main", step_scenario(7, 10, s)});
    jobs.push_back({"main", step_scenario(10, 15, s)});
  }
}

void sweep_set(const SetOptions& o, std::vector<ScenarioJob>& jobs) {
  for (double s : o.sweep) {
    auto sp = cure_scenario(s);
    sp.name = "sweep cure";
    jobs.push_back({"sweep", sp});
  }
}

// The cure time depends on where in the stick-slip cycle the controller is switched on (the
// bit stuck and winding up, or slipping): ten switch-on times over one period (1.8 s).
void phases_set(std::vector<ScenarioJob>& jobs) {
  for (int k = 0; k < kPhases; ++k) {
    auto sp = cure_scenario(10);
    sp.t_on = kFirstPhase + kPhaseStep * k;
    sp.t_end = sp.t_on + 30.0;
    char nm[48];
    std::snprintf(nm, sizeof nm, "cure on at %.2f s", sp.t_on);
    sp.name = nm;
    jobs.push_back({"phases", sp});
  }
}

void robust_set(std::vector<ScenarioJob>& jobs) {
  for (double f : {0.8, 1.2}) {
    auto sp = cure_scenario(10);
    sp.friction_scale = f;
    sp.name = f < 1 ? "cure friction -20%" : "cure friction +20%";
    jobs.push_back({"robust", sp});
  }
  auto n = cure_scenario(10);
  n.noise_rel = 0.01;
  n.name = "cure torque noise 1%";
  jobs.push_back({"robust", n});
  auto w = step_scenario(7, 7, 10);
  w.t_step = -1;
  w.wob_step = 0.3;
  w.t_wob = 5;
  w.name = "WOB +30% at 7";
  jobs.push_back({"robust", w});
  // Switched on in stick-slip towards another speed: the NMPC's wave pause applies.
  for (double r1 : {10.0, 5.0}) jobs.push_back({"robust", cure_to_scenario(r1, 10)});
}

}  // namespace

std::vector<ScenarioJob> scenario_jobs(const SetOptions& o) {
  std::vector<ScenarioJob> jobs;
  if (wants(o, "main")) main_set(o, jobs);
  if (wants(o, "sweep")) sweep_set(o, jobs);
  if (wants(o, "phases")) phases_set(jobs);
  if (wants(o, "robust")) robust_set(jobs);
  for (auto& j : jobs) j.spec.t_end = std::max(j.spec.t_end, o.t_end);
  return jobs;
}

}  // namespace stickslip::eval
