#pragma once
// The loop delay a real-time run had, measured from its two CSVs: stickslipd's telemetry.csv
// (per tick: unix_time, status_age_us, latency_us, setpoint, sent) and plant_sim's truth.csv
// (per 100 Hz step: t, setpoint = the drive's setpoint in force over the step that ended at t,
// unix_time = the step's due time, lateness_us).
//
// Per sent setpoint: the status frame its tick used (telemetry's top_drive_speed and
// motor_torque, as decoded) is found in the truth by value, among the plant steps within 40 ms
// before to 15 ms after the tick's due time (the two processes' CLOCK_REALTIME offsets agree
// only to about a millisecond, so the clocks alone cannot tell which 10 ms step a frame came
// from): its plant time t_s is the state the frame reported (with a rig sensor delay the frame
// went out that much later). The setpoint acts from the start of the first plant step whose
// setpoint in force is it (after the rig's actuation delay), of plant time t_a - dt. The loop
// delay in plant time is (t_a - dt) - t_s: the delay `eval` and lockstep model
// (plant/delay_line.hpp) and an MPC predicts over. Only setpoints that differ from the one sent
// before by more than the bus's quantum can be found in the truth; the others are not counted.
//
// In real time plant_sim wakes at due_k+1, integrates the step [t_k, t_k+1] with the setpoints
// it took at t_k, publishes the status of t_k+1 and then reads the bus: a setpoint that arrives
// within the period after the status of t_k acts from t_k+1 (delay 10 ms); one that misses that
// wake-up acts a step later (20 ms), and so on. (Until 12-20 it read the bus before the step:
// such a setpoint acted from t_k, delay 0, before it had arrived.)
#include <cstddef>
#include <string>
#include <vector>

#include "stickslip/hil/logs.hpp"

namespace stickslip::hil {

struct LoopDelay {
  std::vector<double> plant_ms;  // per measured setpoint: the loop delay in plant time [ms]
  std::vector<double> age_ms;    // the status frame's age at the tick (telemetry) [ms]
  std::size_t sent = 0;          // setpoints sent while engaged
  std::size_t unmatched = 0;     // changed setpoints not found in force within 0.5 s
  std::size_t unfound = 0;       // engaged ticks whose status frame was not found in the truth
  // Per telemetry row: the plant time of the status frame its tick used (NaN: none found).
  std::vector<double> status_t;
  double p(const std::vector<double>& v, double q) const { return percentile(v, q); }
};

// Needs telemetry columns unix_time, lateness_us, status_age_us, top_drive_speed, motor_torque,
// setpoint, sent, mode and truth columns t, setpoint, unix_time, lateness_us, top_drive_speed and
// torque_column (surface_torque, or motor_torque where the rig reports that); InputError names a
// missing one.
LoopDelay measure_loop_delay(const Csv& truth, const Csv& tele, const std::string& torque_column);

}  // namespace stickslip::hil
