#pragma once
// Offline closed-loop scenarios on the full-order plant (CVODE, 10 ms) with a controller at its
// own period, and their figures of merit. Used by `stickslip eval` and the tests; not real-time.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stickslip/control/controller.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::control {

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
  unsigned seed = 1;
  double dt_plant = 0.01;
  // The time KPIs count from: the step if any, else the WOB step if any, else switch-on.
  double t_ref() const { return t_step >= 0 ? t_step : (wob_step != 0 ? t_wob : t_on); }
  double target_end() const { return t_step >= 0 ? r1 : r0; }
};

struct Kpis {
  double settle = -1;        // time from t_ref until bit speed stays within +-5 % [s]; <0: never
  double sse_percent = 0;    // |mean(last 5 s) - r| / r [%]
  double ssi = 0;            // stick-slip index over the last 10 s
  double overshoot_percent = -1;  // steps: max(w - r1) / |r1 - r0| [%]; -1: not applicable
  long violations = 0;       // ticks whose setpoint broke a bound or the slew limit
  long flagged = 0;          // ticks with a non-zero status (rate-limited, solver flags)
  double max_torque = 0;     // peak surface torque after t_ref [N m]
  double est_rms = -1;       // RMS of (estimated - true) bit speed after t_on; <0: no estimator
  double step_p50 = 0, step_p99 = 0, step_max = 0;  // wall time of step() [s]
  bool failed = false;       // plant solver failure
};

struct Trace {
  std::vector<double> t, bit, bit_est, bit_sd, setpoint, top_speed, torque, target;
};

struct RunResult {
  std::string scenario, controller;
  double slew = 0;
  Kpis kpi;
  Trace trace;  // one sample per control period
  std::vector<double> step_seconds;      // wall time of each step()
  std::vector<double> step_cpu_seconds;  // thread CPU time of each step() (load-independent)
};

using ControllerFactory = std::function<std::unique_ptr<Controller>(const Limits&)>;

RunResult run_scenario(const plant::Model& model, const plant::SimOptions& sim,
                       const ScenarioSpec& spec, const ControllerFactory& make,
                       double omega_max);

Kpis compute_kpis(const ScenarioSpec& spec, const Trace& tr);

// The standard scenario set of issue 4 at one slew limit.
ScenarioSpec cure_scenario(double slew);
// The cure, switched on towards another speed r1 (a target change in stick-slip).
ScenarioSpec cure_to_scenario(double r1, double slew);
ScenarioSpec step_scenario(double r0, double r1, double slew);

}  // namespace stickslip::control
