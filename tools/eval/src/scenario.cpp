// The standard scenarios of issue 4 (scenario.hpp).
#include "stickslip/eval/scenario.hpp"

#include <cstdio>

namespace stickslip::eval {

ScenarioSpec cure_scenario(double slew) {
  ScenarioSpec s;
  s.name = "cure";
  s.start_at_rest = true;
  s.t_on = 10;
  s.r0 = s.r1 = 7;
  s.t_end = 40;
  s.slew = slew;
  return s;
}

ScenarioSpec cure_to_scenario(double r1, double slew) {
  ScenarioSpec s = cure_scenario(slew);
  s.r1 = r1;
  s.t_step = s.t_on;
  char buf[64];
  std::snprintf(buf, sizeof buf, "cure to %g rad/s", r1);
  s.name = buf;
  return s;
}

ScenarioSpec step_scenario(double r0, double r1, double slew) {
  ScenarioSpec s;
  char buf[64];
  std::snprintf(buf, sizeof buf, "step %g-%g", r0, r1);
  s.name = buf;
  s.start_at_rest = false;
  s.t_on = 0;
  s.r0 = r0;
  s.r1 = r1;
  s.t_step = 2;
  s.t_end = 40;
  s.slew = slew;
  return s;
}

}  // namespace stickslip::eval
