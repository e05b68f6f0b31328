#include "stickslip/hil/loop_delay.hpp"

#include <algorithm>
#include <cmath>

namespace stickslip::hil {
namespace {
constexpr double kSpeedQuantum = 2e-3;     // TopDriveStatus speed resolution [rad/s]
constexpr double kTorqueQuantum = 1.0;     // TopDriveStatus torque resolution [N m]
constexpr double kSetpointQuantum = 1e-3;  // SpeedSetpoint resolution [rad/s]
}  // namespace

LoopDelay measure_loop_delay(const Csv& truth, const Csv& tele, const std::string& torque_column) {
  const auto& tt = truth.col("t");
  const auto& tsp = truth.col("setpoint");
  const auto& tdue = truth.col("unix_time");
  const auto& tlate = truth.col("lateness_us");
  const auto& tspeed = truth.col("top_drive_speed");
  const auto& ttq = truth.col(torque_column);
  const auto& ut = tele.col("unix_time");
  const auto& age = tele.col("status_age_us");
  const auto& late = tele.col("lateness_us");
  const auto& speed = tele.col("top_drive_speed");
  const auto& tq = tele.col("motor_torque");
  const auto& sp = tele.col("setpoint");
  const auto& sent = tele.col("sent");
  const auto& mode = tele.txt("mode");
  const std::size_t n = tt.size();
  std::vector<double> wake(n);  // each plant step's wake-up on the wall clock
  for (std::size_t i = 0; i < n; ++i) wake[i] = tdue[i] + 1e-6 * tlate[i];

  LoopDelay d;
  d.status_t.assign(ut.size(), std::nan(""));
  double prev_sent = std::nan("");
  std::size_t lo = 0;  // first candidate step (the ticks' due times only grow)
  for (std::size_t k = 0; k < ut.size(); ++k) {
    const bool engaged = mode[k] == "ACTIVE" || mode[k] == "FALLBACK";
    if (!(std::isfinite(ut[k]) && std::isfinite(age[k]) && age[k] > 0)) continue;
    // The status frame: the step within the window whose state decodes to what the tick read.
    // unix_time is the tick's due time; it read the bus `lateness` after it (a tick 45 ms late
    // read a frame published 44 ms after its due time, outside a window around the due time).
    const double read_at = ut[k] + (std::isfinite(late[k]) ? 1e-6 * std::max(0.0, late[k]) : 0.0);
    while (lo < n && wake[lo] < read_at - 0.040) ++lo;
    std::size_t best = n;
    double best_score = 1e300;
    for (std::size_t i = lo; i < n && wake[i] <= read_at + 0.015; ++i) {
      // In quanta of the frame: the step's state as the codec rounds it against what the tick
      // decoded (a quantum off at most, where the rounding is on its edge).
      const double ds = std::abs(std::round(tspeed[i] / kSpeedQuantum) - std::round(speed[k] / kSpeedQuantum));
      const double dq = std::abs(std::round(ttq[i] / kTorqueQuantum) - std::round(tq[k] / kTorqueQuantum));
      if (ds > 1 || dq > 1) continue;
      // Ties (the drive's speed held over two steps, a torque that moved less than 1 N m): the
      // step published nearest to the frame's age before the read. A quantum off costs as much
      // as 100 ms away. Before, the distance within a quantum counted: a tick on the 2.25 s
      // frame (2593.82 N m, read 2594) went to 2.26 s (2593.97).
      const double score = ds + dq + 0.1 * std::abs(wake[i] - (read_at - 1e-6 * age[k])) / 0.01;
      if (score < best_score) best_score = score, best = i;
    }
    if (best == n) {
      if (engaged) ++d.unfound;
      continue;
    }
    const std::size_t i = best;
    d.status_t[k] = tt[i];
    if (!engaged || sent[k] != 1) continue;
    ++d.sent;
    d.age_ms.push_back(1e-3 * age[k]);
    const double v = sp[k];
    const bool changed = !std::isfinite(prev_sent) || std::abs(v - prev_sent) > 2.5 * kSetpointQuantum;
    prev_sent = v;
    // Found only if the drive's setpoint in force was another one when the status was taken.
    if (!changed || std::abs(tsp[i] - v) <= 0.75 * kSetpointQuantum) continue;
    std::size_t j = i + 1;
    while (j < n && tt[j] - tt[i] <= 0.5 && std::abs(tsp[j] - v) > 0.75 * kSetpointQuantum) ++j;
    if (j >= n || tt[j] - tt[i] > 0.5) {
      ++d.unmatched;
      continue;
    }
    d.plant_ms.push_back(1e3 * (tt[j - 1] - tt[i]));  // the step that ended at tt[j] began at tt[j - 1]
  }
  return d;
}

}  // namespace stickslip::hil
