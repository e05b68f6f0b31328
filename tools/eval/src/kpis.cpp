// KPIs of a closed-loop trace (kpis.hpp).
#include "stickslip/eval/kpis.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/daemon/supervisor/speed_guard.hpp"
#include "stickslip/plant/metrics.hpp"

namespace stickslip::eval {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<size_t>(std::min<double>(static_cast<double>(v.size() - 1),
                                                      std::floor(q * static_cast<double>(v.size()))));
  return v[i];
}

namespace {

// The samples from t_ref on: the first of them, the last outside the +-5 % band around r (-1:
// none) and the peak torque.
struct FromRef {
  size_t first;
  long last_out = -1;
  double max_torque = 0;
};

FromRef scan_from_ref(const Trace& tr, double tref, double r) {
  const size_t n = tr.t.size();
  FromRef f{n};
  for (size_t i = 0; i < n; ++i) {
    if (tr.t[i] < tref - 1e-9) continue;
    if (f.first == n) f.first = i;
    if (std::abs(tr.bit[i] - r) > 0.05 * std::abs(r)) f.last_out = static_cast<long>(i);
    f.max_torque = std::max(f.max_torque, tr.torque[i]);
  }
  return f;
}

double settle_time(const Trace& tr, long last_out, double tref) {
  const size_t n = tr.t.size();
  double settle;
  if (last_out < 0)
    settle = 0;
  else if (static_cast<size_t>(last_out) + 1 >= n)
    settle = -1;
  else
    settle = tr.t[static_cast<size_t>(last_out) + 1] - tref;
  // Settled means staying in the band for at least the last 5 s of the run.
  if (settle >= 0 && tr.t.back() - (tref + settle) < 5.0 - 1e-9) settle = -1;
  return settle;
}

// The bit speed's last `seconds` of the run.
std::vector<double> bit_tail(const Trace& tr, double seconds) {
  const size_t n = tr.t.size();
  const double dt = n > 1 ? tr.t[1] - tr.t[0] : 0.01;
  const size_t m = std::min(n, static_cast<size_t>(std::lround(seconds / dt)));
  return std::vector<double>(tr.bit.end() - static_cast<long>(m), tr.bit.end());
}

double overshoot_percent(const ScenarioSpec& spec, const Trace& tr, size_t first) {
  const bool in_stick_slip = spec.start_at_rest && spec.t_step <= spec.t_on;
  const bool step = spec.t_step >= 0 && spec.r1 != spec.r0 && !in_stick_slip;
  const double sign = step && spec.r1 < spec.r0 ? -1.0 : 1.0;
  // A step: the peak past the new target, of the step. A cure (or a step at a switch-on in
  // stick-slip): the bit passes through the target while it slips, so the peak above the target
  // counts from its last time below half the target (the last stick, or near it; from the
  // switch-on if there is none), of the target: the overspeed of the last breakaway.
  size_t from = first;
  if (!step)
    for (size_t i = first; i < tr.t.size(); ++i)
      if (tr.bit[i] < 0.5 * spec.r1) from = i;
  double peak = -INFINITY;
  for (size_t i = from; i < tr.t.size(); ++i) peak = std::max(peak, sign * (tr.bit[i] - spec.r1));
  if (!(peak > -INFINITY)) return 0;
  const double scale = step ? std::abs(spec.r1 - spec.r0) : std::abs(spec.r1);
  return scale > 0 ? std::max(0.0, 100.0 * peak / scale) : 0;
}

// RMS of the estimator's bit-speed error after switch-on; -1 without an estimate.
double estimator_rms(const ScenarioSpec& spec, const Trace& tr) {
  double se = 0;
  long ne = 0;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    if (tr.t[i] < spec.t_on || !std::isfinite(tr.bit_est[i])) continue;
    se += (tr.bit_est[i] - tr.bit[i]) * (tr.bit_est[i] - tr.bit[i]);
    ++ne;
  }
  return ne > 0 ? std::sqrt(se / static_cast<double>(ne)) : -1;
}

// The speed guard over the trace, engaged from switch-on, on the top-drive speed and target.
void guard_events(const ScenarioSpec& spec, const Trace& tr, Kpis& k) {
  daemon::supervisor::SpeedGuard g;
  const double dt = tr.t.size() > 1 ? tr.t[1] - tr.t[0] : 0;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    const bool engaged = tr.t[i] >= spec.t_on - 1e-9;
    if (g.step(tr.top_speed[i], tr.target[i], engaged, dt) == daemon::supervisor::GuardTrip::None)
      continue;
    if (k.guard_trips++ == 0) k.guard_first_t = tr.t[i];
  }
}

}  // namespace

Kpis compute_kpis(const ScenarioSpec& spec, const Trace& tr) {
  Kpis k;
  const double r = spec.target_end();
  const double tref = spec.t_ref();
  if (tr.t.empty()) return k;
  const FromRef f = scan_from_ref(tr, tref, r);
  k.max_torque = f.max_torque;
  k.settle = settle_time(tr, f.last_out, tref);
  const auto last5 = bit_tail(tr, 5.0);
  double mean = 0;
  for (double v : last5) mean += v;
  mean /= static_cast<double>(last5.size());
  k.sse_percent = 100.0 * std::abs(mean - r) / std::abs(r);
  k.ssi = plant::stick_slip_index(bit_tail(tr, 10.0));
  k.overshoot_percent = overshoot_percent(spec, tr, f.first);
  k.est_rms = estimator_rms(spec, tr);
  guard_events(spec, tr, k);
  return k;
}

}  // namespace stickslip::eval
