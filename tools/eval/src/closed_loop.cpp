// The in-process closed loop (closed_loop.hpp): the plant steps at dt_plant, the controller runs
// every `per` plant steps on the measured top-drive speed and (noisy) surface torque, delayed
// as plant_sim's rig delays them (the spec's sensor and actuation delays, delay_line.hpp).
#include "stickslip/eval/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <utility>
#include <vector>

#include "stickslip/plant/delay_line.hpp"
#include "stickslip/plant/dynamics.hpp"
#include "stickslip/plant/simulator.hpp"
#include "stickslip/proto/as_decoded.hpp"

namespace stickslip::eval {

using control::Command;
using control::Measurement;

namespace {

// The scenario's plant: its slew limit, bit friction and model error on the base model.
plant::Model scenario_plant(const plant::Model& base, const ScenarioSpec& spec) {
  plant::Model model = plant::apply_model_error(base, spec.error);
  model.drive.slew_limit = spec.slew;
  model.nominal.bit.mu *= spec.friction_scale;
  return model;
}

plant::SimOptions scenario_sim_options(const plant::SimOptions& sim_opts, const ScenarioSpec& spec) {
  plant::SimOptions so = sim_opts;
  so.output_step = spec.dt_plant;
  return so;
}

control::Limits scenario_limits(const ScenarioSpec& spec, double omega_max) {
  control::Limits lim;
  lim.slew = spec.slew;
  lim.omega_max = omega_max;
  return lim;
}

double seconds_between(const timespec& c0, const timespec& c1) {
  return static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
}

// The trace's KPIs, with the loop's own counters and the step-time percentiles.
void finish_kpis(const ScenarioSpec& spec, RunResult& res) {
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
}

class ClosedLoop {
 public:
  ClosedLoop(const plant::Model& base, const plant::SimOptions& sim_opts, const ScenarioSpec& spec,
             const ControllerFactory& make, double omega_max)
      : spec_(spec),
        model_(scenario_plant(base, spec)),
        so_(scenario_sim_options(sim_opts, spec)),
        sim_(model_, so_),
        omega_max_(omega_max),
        ctl_(make(scenario_limits(spec, omega_max))),
        per_(std::max(1, static_cast<int>(std::lround(ctl_->period() / spec.dt_plant)))),
        offset_(((spec.control_offset % per_) + per_) % per_),
        Tc_(per_ * spec.dt_plant),
        rng_(spec.seed),
        noise_sd_(spec.noise_rel * std::abs(plant::steady_torque(model_, model_.nominal, spec.target_end()))),
        steady_torque_(std::abs(plant::steady_torque(model_, model_.nominal, spec.target_end()))),
        sensed_(spec.sensor_delay, spec.dt_plant),
        actuation_(spec.actuation_delay, 1.0 / spec.dt_plant),
        cmd_(spec.r0),                                // open-loop setpoint before switch-on
        drive_cmd_(spec.r0),
        prev_cmd_(spec.start_at_rest ? 0.0 : spec.r0) {  // setpoint in force
    res_.scenario = spec.name;
    res_.controller = std::string(ctl_->name());
    res_.slew = spec.slew;
    if (spec.start_at_rest)
      sim_.reset_rest();
    else
      sim_.reset_steady(spec.r0);
    sense(0.0);
  }

  RunResult run() {
    const long steps = std::lround(spec_.t_end / spec_.dt_plant);
    for (long i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) * spec_.dt_plant;
      apply_wob_step(t);
      for (int n = ticks_at(i); n > 0; --n) control_period(t);
      if (i == steps) break;
      double v = 0, te = 0;
      if (actuation_.due(t, v, te)) drive_cmd_ = v;
      for (; applied_ < apply_.size() && apply_[applied_].first <= i; ++applied_) drive_cmd_ = apply_[applied_].second;
      if (sim_.step(spec_.dt_plant, drive_cmd_) != plant::SimStatus::Ok) {
        res_.kpi.failed = true;
        break;
      }
      sense(static_cast<double>(i + 1) * spec_.dt_plant);
    }
    finish_kpis(spec_, res_);
    return std::move(res_);
  }

 private:
  void apply_wob_step(double t) {
    if (spec_.wob_step == 0 || wob_done_ || t < spec_.t_wob - 1e-9) return;
    plant::Params p = sim_.params();
    p.bit.normal *= 1.0 + spec_.wob_step;
    sim_.set_params(p);
    wob_done_ = true;
  }

  // The controller's ticks at plant step i: one every period, or the replayed run's there.
  int ticks_at(long i) {
    if (spec_.replay_steps.empty()) return i % per_ == offset_ ? 1 : 0;
    const std::vector<long>& at = spec_.replay_steps;
    while (next_tick_ < at.size() && at[next_tick_] < i) ++next_tick_;  // out of order: dropped
    int n = 0;
    for (std::size_t k = next_tick_; k < at.size() && at[k] == i; ++k) ++n;
    return n;
  }

  // The measurement as the bus carries it (the codec's own rounding), if the spec asks.
  Measurement measured(double speed, double torque) const {
    proto::TopDriveStatus st;
    st.speed = speed;
    st.motor_torque = torque;
    if (spec_.bus_quantized) proto::as_decoded(st);
    return Measurement{st.speed, st.motor_torque};
  }

  // The setpoint as the drive decodes it, if the spec asks for the bus's rounding (1 mrad/s).
  double sent(double u) const {
    proto::SpeedSetpoint sp;
    sp.speed = u;
    if (spec_.bus_quantized) proto::as_decoded(sp);
    return sp.speed;
  }

  // What the drive's sensors read at plant time t (reported sensor_delay later).
  void sense(double t) {
    sensed_.push(t, {sim_.outputs().top_drive_speed, sim_.outputs().surface_torque});
  }

  // One controller period: switch-on, then step (or track the open-loop setpoint), and a sample.
  void control_period(double t) {
    const auto& o = sim_.outputs();
    const auto seen = sensed_.at(t);
    Measurement m = measured(seen[0], plant::sensor_torque(spec_.error, seen[1], steady_torque_) + noise_sd_ * gauss_(rng_));
    const std::size_t k = next_tick_;  // the replayed tick (if any)
    if (k < spec_.replay_delay.size()) m.measured_delay = spec_.replay_delay[k];
    const double tc = k < spec_.replay_t.size() ? spec_.replay_t[k] : t;  // controller's clock
    if (!spec_.replay_steps.empty()) ++next_tick_;
    const double r = (spec_.t_step >= 0 && t >= spec_.t_step - 1e-9) ? spec_.r1 : spec_.r0;
    // stickslipd, not engaged, takes the measured top-drive speed for the setpoint in force.
    const double in_force = spec_.replay_steps.empty() || on_ ? sim_.command() : m.top_drive_speed;
    if (!on_ && t >= spec_.t_on - 1e-9) {
      ctl_->reset(m, in_force, r);
      on_ = true;
      prev_cmd_ = in_force;  // the first command is checked against the setpoint in force now
    }
    const bool engaged = !(on_ && k < spec_.replay_engaged.size() && !spec_.replay_engaged[k]);
    if (on_ && engaged && !engaged_) {
      ctl_->reset(m, m.top_drive_speed, r);  // stickslipd engaging again (after a FAULT, FALLBACK)
      prev_cmd_ = m.top_drive_speed;
    }
    engaged_ = engaged;
    if (on_ && engaged)
      step_controller(m, r, tc);
    else
      ctl_->track(m, on_ ? m.top_drive_speed : in_force, tc);
    if (on_ && !engaged) {  // no setpoint sent: the drive holds what it has
      record(t, o.bit_speed, o.top_drive_speed, o.surface_torque, r);
      return;
    }
    prev_cmd_ = on_ ? cmd_ : in_force;
    if (spec_.replay_apply.empty()) {
      actuation_.push(t, sent(cmd_));  // takes effect actuation_delay from now
    } else {  // one queue in tick order: in force from the step the rig had it, else the delay after
      const long i = std::lround(t / spec_.dt_plant);
      long at = k < spec_.replay_apply.size() && spec_.replay_apply[k] >= 0
                    ? spec_.replay_apply[k]
                    : i + std::lround(spec_.actuation_delay / spec_.dt_plant);
      if (!apply_.empty()) at = std::max(at, apply_.back().first);
      apply_.emplace_back(at, sent(cmd_));
    }
    record(t, o.bit_speed, o.top_drive_speed, o.surface_torque, r);
  }

  // The controller's step, timed, and its setpoint checked against the bounds and the slew.
  void step_controller(const Measurement& m, double r, double t) {
    ctl_->set_target(r);
    timespec c0{}, c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    const auto t0 = std::chrono::steady_clock::now();
    const Command c = ctl_->step(m, t);
    res_.step_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    res_.step_cpu_seconds.push_back(seconds_between(c0, c1));
    if (c.flags != control::kOk) ++res_.kpi.flagged;
    const double tol = 1e-9 * (1 + std::abs(prev_cmd_));
    if (!(c.setpoint >= -tol && c.setpoint <= omega_max_ + tol) ||
        std::abs(c.setpoint - prev_cmd_) > spec_.slew * Tc_ + tol)
      ++res_.kpi.violations;
    cmd_ = c.setpoint;
  }

  void record(double t, double bit, double top_speed, double torque, double r) {
    const control::BitEstimate be = ctl_->bit_estimate();
    Trace& tr = res_.trace;
    tr.t.push_back(t);
    tr.bit.push_back(bit);
    tr.bit_est.push_back(on_ || std::isfinite(be.speed) ? be.speed : NAN);
    tr.bit_sd.push_back(std::sqrt(std::max(0.0, be.variance)));
    tr.setpoint.push_back(cmd_);
    tr.top_speed.push_back(top_speed);
    tr.torque.push_back(torque);
    tr.target.push_back(r);
  }

  const ScenarioSpec& spec_;
  const plant::Model model_;
  const plant::SimOptions so_;
  plant::Simulator sim_;  // keeps a reference to model_
  const double omega_max_;
  std::unique_ptr<control::Controller> ctl_;
  const int per_;     // plant steps per control period
  const int offset_;  // the controller's ticks: the plant steps i with i % per_ == offset_
  const double Tc_;   // control period [s]
  std::mt19937 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  const double noise_sd_;
  const double steady_torque_;  // at the run's target: what a sensor bias is a fraction of
  plant::SensorDelay<2> sensed_;  // top-drive speed, surface torque
  plant::ActuationDelay actuation_;
  double cmd_;       // the setpoint sent to the plant
  double drive_cmd_; // the setpoint the drive acts on (cmd_, actuation_delay later)
  double prev_cmd_;  // the setpoint in force before this period's command
  bool on_ = false, wob_done_ = false;
  bool engaged_ = true;  // the replayed daemon's last tick was engaged (or not replaying)
  std::size_t next_tick_ = 0;  // the replayed run's next tick
  std::vector<std::pair<long, double>> apply_;  // replayed setpoints: (in force from step, value)
  std::size_t applied_ = 0;
  RunResult res_;
};

}  // namespace

RunResult run_scenario(const plant::Model& base, const plant::SimOptions& sim_opts,
                       const ScenarioSpec& spec, const ControllerFactory& make, double omega_max) {
  return ClosedLoop(base, sim_opts, spec, make, omega_max).run();
}

}  // namespace stickslip::eval
