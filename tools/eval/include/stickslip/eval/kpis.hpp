#pragma once
// The figures of merit of one closed-loop run, from its trace.
#include <vector>

#include "stickslip/eval/scenario.hpp"

namespace stickslip::eval {

struct Kpis {
  double settle = -1;        // time from t_ref until bit speed stays within +-5 % [s]; <0: never
  double sse_percent = 0;    // |mean(last 5 s) - r| / r [%]
  double ssi = 0;            // stick-slip index over the last 10 s
  // Steps: max(w - r1) / |r1 - r0|; cures: max(w - r1) / r1 from the bit's last time below
  // r1 / 2 (its last breakaway) [%].
  double overshoot_percent = 0;
  long violations = 0;       // ticks whose setpoint broke a bound or the slew limit
  long flagged = 0;          // ticks with a non-zero status (rate-limited, solver flags)
  double max_torque = 0;     // peak surface torque after t_ref [N m]
  double est_rms = -1;       // RMS of (estimated - true) bit speed after t_on; <0: no estimator
  double step_p50 = 0, step_p99 = 0, step_max = 0;  // wall time of step() [s]
  // stickslipd's speed guard (supervisor/speed_guard.hpp, its default settings) run over the
  // trace from switch-on: how often it would have left this controller, and when it first did
  // (-1: never). In process nothing is switched; the daemon would have.
  long guard_trips = 0;
  double guard_first_t = -1;
  bool failed = false;       // plant solver failure
};

// One sample per control period.
struct Trace {
  std::vector<double> t, bit, bit_est, bit_sd, setpoint, top_speed, torque, target;
};

// The trace's KPIs (settle, sse, SSI, overshoot, peak torque, estimator RMS); the counters,
// the failure flag and the step times are the closed loop's.
Kpis compute_kpis(const ScenarioSpec& spec, const Trace& tr);

// The q-quantile (0..1) by the nearest lower rank; 0 for no samples.
double percentile(std::vector<double> v, double q);

}  // namespace stickslip::eval
