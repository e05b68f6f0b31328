// Closed-loop scenario runner and KPIs (scenario.hpp).
#include "stickslip/control/scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <ctime>

#include "stickslip/plant/dynamics.hpp"
#include "stickslip/plant/metrics.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::control {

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

namespace {
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<size_t>(std::min<double>(static_cast<double>(v.size() - 1),
                                                      std::floor(q * static_cast<double>(v.size()))));
  return v[i];
}
}  // namespace

Kpis compute_kpis(const ScenarioSpec& spec, const Trace& tr) {
  Kpis k;
  const double r = spec.target_end();
  const double tref = spec.t_ref();
  const size_t n = tr.t.size();
  if (n == 0) return k;
  long last_out = -1;
  size_t first = n;
  for (size_t i = 0; i < n; ++i) {
    if (tr.t[i] < tref - 1e-9) continue;
    if (first == n) first = i;
    if (std::abs(tr.bit[i] - r) > 0.05 * std::abs(r)) last_out = static_cast<long>(i);
    k.max_torque = std::max(k.max_torque, tr.torque[i]);
  }
  if (last_out < 0)
    k.settle = 0;
  else if (static_cast<size_t>(last_out) + 1 >= n)
    k.settle = -1;
  else
    k.settle = tr.t[static_cast<size_t>(last_out) + 1] - tref;
  // Settled means staying in the band for at least the last 5 s of the run.
  if (k.settle >= 0 && tr.t.back() - (tref + k.settle) < 5.0 - 1e-9) k.settle = -1;
  const double dt = n > 1 ? tr.t[1] - tr.t[0] : 0.01;
  auto tail = [&](double seconds) {
    const size_t m = std::min(n, static_cast<size_t>(std::lround(seconds / dt)));
    return std::vector<double>(tr.bit.end() - static_cast<long>(m), tr.bit.end());
  };
  const auto last5 = tail(5.0);
  double mean = 0;
  for (double v : last5) mean += v;
  mean /= static_cast<double>(last5.size());
  k.sse_percent = 100.0 * std::abs(mean - r) / std::abs(r);
  const auto last10 = tail(10.0);
  k.ssi = plant::stick_slip_index(last10);
  // (A step at a switch-on in stick-slip has no overshoot to speak of: the bit is slipping.)
  const bool in_stick_slip = spec.start_at_rest && spec.t_step <= spec.t_on;
  if (spec.t_step >= 0 && spec.r1 != spec.r0 && !in_stick_slip) {
    double peak = -INFINITY;
    for (size_t i = first; i < n; ++i)
      peak = std::max(peak, (spec.r1 > spec.r0 ? 1.0 : -1.0) * (tr.bit[i] - spec.r1));
    k.overshoot_percent = std::max(0.0, 100.0 * peak / std::abs(spec.r1 - spec.r0));
  }
  double se = 0;
  long ne = 0;
  for (size_t i = 0; i < n; ++i) {
    if (tr.t[i] < spec.t_on || !std::isfinite(tr.bit_est[i])) continue;
    se += (tr.bit_est[i] - tr.bit[i]) * (tr.bit_est[i] - tr.bit[i]);
    ++ne;
  }
  k.est_rms = ne > 0 ? std::sqrt(se / static_cast<double>(ne)) : -1;
  return k;
}

RunResult run_scenario(const plant::Model& base, const plant::SimOptions& sim_opts,
                       const ScenarioSpec& spec, const ControllerFactory& make,
                       double omega_max) {
  plant::Model model = base;
  model.drive.slew_limit = spec.slew;
  model.nominal.bit.mu *= spec.friction_scale;
  plant::SimOptions so = sim_opts;
  so.output_step = spec.dt_plant;
  plant::Simulator sim(model, so);
  Limits lim;
  lim.slew = spec.slew;
  lim.omega_max = omega_max;
  auto ctl = make(lim);
  RunResult res;
  res.scenario = spec.name;
  res.controller = std::string(ctl->name());
  res.slew = spec.slew;

  const int per = std::max(1, static_cast<int>(std::lround(ctl->period() / spec.dt_plant)));
  const double Tc = per * spec.dt_plant;
  if (spec.start_at_rest)
    sim.reset_rest();
  else
    sim.reset_steady(spec.r0);
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double noise_sd =
      spec.noise_rel * std::abs(plant::steady_torque(model, model.nominal, spec.target_end()));

  double cmd = spec.start_at_rest ? spec.r0 : spec.r0;  // open-loop setpoint before switch-on
  double prev_cmd = spec.start_at_rest ? 0.0 : spec.r0;  // setpoint in force
  bool on = false, wob_done = false;
  const long steps = std::lround(spec.t_end / spec.dt_plant);
  for (long i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) * spec.dt_plant;
    if (spec.wob_step != 0 && !wob_done && t >= spec.t_wob - 1e-9) {
      plant::Params p = sim.params();
      p.bit.normal *= 1.0 + spec.wob_step;
      sim.set_params(p);
      wob_done = true;
    }
    if (i % per == 0) {
      const auto& o = sim.outputs();
      Measurement m{o.top_drive_speed, o.surface_torque + noise_sd * gauss(rng)};
      const double r = (spec.t_step >= 0 && t >= spec.t_step - 1e-9) ? spec.r1 : spec.r0;
      const double in_force = sim.command();
      if (!on && t >= spec.t_on - 1e-9) {
        ctl->reset(m, in_force, r);
        on = true;
        prev_cmd = in_force;  // the first command is checked against the setpoint in force now
      }
      if (on) {
        ctl->set_target(r);
        timespec c0{}, c1{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
        const auto t0 = std::chrono::steady_clock::now();
        const Command c = ctl->step(m, t);
        res.step_seconds.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
        res.step_cpu_seconds.push_back(static_cast<double>(c1.tv_sec - c0.tv_sec) +
                                       1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec));
        if (c.flags != kOk) ++res.kpi.flagged;
        const double tol = 1e-9 * (1 + std::abs(prev_cmd));
        if (!(c.setpoint >= -tol && c.setpoint <= omega_max + tol) ||
            std::abs(c.setpoint - prev_cmd) > spec.slew * Tc + tol)
          ++res.kpi.violations;
        cmd = c.setpoint;
      } else {
        ctl->track(m, in_force, t);
      }
      prev_cmd = on ? cmd : in_force;
      const BitEstimate be = ctl->bit_estimate();
      res.trace.t.push_back(t);
      res.trace.bit.push_back(o.bit_speed);
      res.trace.bit_est.push_back(on || std::isfinite(be.speed) ? be.speed : NAN);
      res.trace.bit_sd.push_back(std::sqrt(std::max(0.0, be.variance)));
      res.trace.setpoint.push_back(cmd);
      res.trace.top_speed.push_back(o.top_drive_speed);
      res.trace.torque.push_back(o.surface_torque);
      res.trace.target.push_back(r);
    }
    if (i == steps) break;
    if (sim.step(spec.dt_plant, cmd) != plant::SimStatus::Ok) {
      res.kpi.failed = true;
      break;
    }
  }
  const Kpis k = compute_kpis(spec, res.trace);
  const long v = res.kpi.violations, f = res.kpi.flagged;
  const bool failed = res.kpi.failed;
  res.kpi = k;
  res.kpi.violations = v;
  res.kpi.flagged = f;
  res.kpi.failed = failed;
  res.kpi.step_p50 = percentile(res.step_seconds, 0.5);
  res.kpi.step_p99 = percentile(res.step_seconds, 0.99);
  res.kpi.step_max = res.step_seconds.empty()
                         ? 0
                         : *std::max_element(res.step_seconds.begin(), res.step_seconds.end());
  return res;
}

}  // namespace stickslip::control
