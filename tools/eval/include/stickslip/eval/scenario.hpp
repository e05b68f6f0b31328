#pragma once
// A closed-loop scenario on the full-order plant: start, switch-on, target steps, disturbances;
// and the standard scenarios of issue 4.
#include <string>
#include <vector>

#include "stickslip/plant/model_error.hpp"

namespace stickslip::eval {

// How the plant differs from the well the controllers were commissioned for (the model-error
// set; plant/model_error.hpp, as plant_sim's --model-error).
using PlantError = plant::ModelError;

struct ScenarioSpec {
  std::string name;
  bool start_at_rest = true;  // true: from rest, open loop at r0 until t_on; false: steady at r0
  double t_on = 10.0;         // controller switch-on [s]
  double r0 = 7.0, r1 = 7.0;  // target before / after t_step [rad/s]
  double t_step = -1;         // < 0: no step
  double t_end = 40.0;
  double slew = 10.0;         // plant slew limit and every controller's [rad/s^2]
  double friction_scale = 1;  // plant bit friction (mu) relative to the controllers' model
  double wob_step = 0;        // relative weight-on-bit step (0.3: +30 %) at t_wob
  double t_wob = 0;
  double noise_rel = 0;       // torque noise std relative to its mean
  PlantError error;           // the plant against the controllers' model (model-error set)
  unsigned seed = 1;
  double dt_plant = 0.01;
  // The rig's loop delays [s] (plant/delay_line.hpp): the measurement a controller gets is the
  // plant's this long before, and its setpoint takes effect this long after it is sent.
  double sensor_delay = 0, actuation_delay = 0;
  // Plant steps the controller's ticks sit after the plant's control-period grid (0: on it, at
  // t = 0, per, 2 per, ...). A real-time daemon locks to whichever status frame it sees first, so
  // its ticks may fall on the odd 10 ms step (`stickslip hil --realtime --compare-lockstep`).
  int control_offset = 0;
  // A real-time run replayed (`stickslip hil --realtime --compare-lockstep`): the plant steps
  // whose status frame each of the daemon's controller ticks used, in order, and the loop delay
  // its MPCs predicted over at each [s]. Empty: a tick every period from control_offset. A tick
  // the daemon did not run (a stalled wake-up, a busy worker) is not run here either, and a late
  // one reads the later frame it read: the estimator sees what the daemon's saw.
  std::vector<long> replay_steps;
  std::vector<double> replay_delay;
  std::vector<double> replay_t;  // the daemon's clock at each (what its controllers were given) [s]
  // The plant step from which each one's setpoint was in force on the rig (-1: actuation_delay
  // after it), and whether stickslipd was engaged (ACTIVE) at it: after the switch-on a tick not
  // engaged (STANDBY after a FAULT, FALLBACK) only tracks and sends nothing, and the next engaged
  // one resets the controller, as stickslipd does.
  std::vector<long> replay_apply;
  std::vector<char> replay_engaged;
  // The measurements rounded as the TopDriveStatus frame carries them (2 mrad/s, 1 N m), and the
  // setpoint the drive acts on as the SpeedSetpoint frame does (1 mrad/s).
  bool bus_quantized = false;
  // The time KPIs count from: the step if any, else the WOB step if any, else switch-on.
  double t_ref() const { return t_step >= 0 ? t_step : (wob_step != 0 ? t_wob : t_on); }
  double target_end() const { return t_step >= 0 ? r1 : r0; }
};

// The standard scenarios at one slew limit, on a well's targets and times (well_targets.hpp:
// the default is the reference well's, the thesis's cure at 7 rad/s, on at 10 s, 30 s after).
struct WellTargets;
ScenarioSpec cure_scenario(double slew);
ScenarioSpec cure_scenario(double slew, const WellTargets& t);
// The cure, switched on towards another speed r1 (a target change in stick-slip).
ScenarioSpec cure_to_scenario(double r1, double slew);
ScenarioSpec cure_to_scenario(double r1, double slew, const WellTargets& t);
ScenarioSpec step_scenario(double r0, double r1, double slew);
ScenarioSpec step_scenario(double r0, double r1, double slew, const WellTargets& t);

}  // namespace stickslip::eval
