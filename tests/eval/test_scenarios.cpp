// The issue-4 scenarios on the full-order thesis-1200m plant, each controller's KPIs asserted at
// the level measured (docs/controllers.md), so a regression fails. The MPCs use the committed
// commissioning artifact tests/control/data/thesis-1200m/reduced_model.toml, made on 2026-12-14 from
// tests/control/data/thesis-1200m-commission.toml. Today's commissioning of that file gives a
// slightly different model (the code changed since); the test "thesis-1200m commissioned anew"
// runs the NMPC on that one, since a user gets it.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/model/reduced_dynamics.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/reduction/commission.hpp"

using namespace stickslip;
using namespace stickslip::control;
using namespace stickslip::eval;

namespace {

struct Fixture {
  ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml");
  plant::Model pm = plant::load_model(doc.root());
  plant::SimOptions so = plant::load_sim_options(doc.root());
  ControllerSettings cs =
      load_controller_settings(std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml");
  std::optional<model::Artifact> art;
  Fixture() {
    // Instrumented builds: the solve budget scaled (tests/CMakeLists.txt) so the MPCs still
    // converge as in Release; the scenarios run in lockstep, so only the run time grows.
    cs.nmpc.max_time *= STICKSLIP_TEST_TIME_SCALE;
    cs.linear_mpc.max_time *= STICKSLIP_TEST_TIME_SCALE;
    const std::filesystem::path p = std::string(CONTROL_DATA) + "/thesis-1200m/reduced_model.toml";
    if (std::filesystem::exists(p)) art = model::load_artifact(p, model::config_hash(pm));
  }
  RunResult run(const std::string& name, ScenarioSpec spec) {
    InternalModels im;
    if (art) im = {&art->nonlinear, &art->linear};
    return run_scenario(pm, so, spec,
                        [&](const Limits& l) { return make_controller(name, cs, pm, im, l); },
                        cs.omega_max);
  }
};

Fixture& fx() {
  static Fixture f;
  return f;
}

void common_checks(const RunResult& r) {
  INFO(r.controller << " " << r.scenario << " slew " << r.slew);
  CHECK_FALSE(r.kpi.failed);
  CHECK(r.kpi.violations == 0);  // every applied setpoint within bounds and slew, every tick
}

// settle < 0 means never; `limit` < 0 asserts that it indeed does not settle (reported, not
// tuned away), so an improvement shows up as a test to update.
void check_settle(const RunResult& r, double limit) {
  INFO(r.controller << " " << r.scenario << " slew " << r.slew << ": settle " << r.kpi.settle
                    << " s, sse " << r.kpi.sse_percent << " %, SSI " << r.kpi.ssi);
  if (limit < 0) {
    CHECK(r.kpi.settle < 0);
  } else {
    CHECK(r.kpi.settle >= 0);
    CHECK(r.kpi.settle <= limit);
    CHECK(r.kpi.sse_percent <= 1.0);
    CHECK(r.kpi.ssi <= 0.1);
  }
}

// An open-loop "escape" of the driller's kind: from the setpoint in force, up at the slew limit
// by `up`, hold, back down to the target at the slew limit. Not a controller anyone should ship;
// it probes what 1 rad/s^2 can do at all (docs/controllers.md, "what the physics allows").
class Escape final : public Controller {
 public:
  Escape(double period, const Limits& l, double up, double hold)
      : Controller(period, l), up_(up), hold_(hold) {}
  std::string_view name() const override { return "escape"; }
  void reset(const Measurement&, double u, double r) override {
    u_ = u;
    set_target(r);
  }
  Command step(const Measurement&, double t) override {
    const double ds = limits_.slew * period_, r = target();
    if (phase_ == 0) {
      u_ = std::min(u_ + ds, r + up_);
      if (u_ >= r + up_ - 1e-12) {
        phase_ = 1;
        t_top_ = t;
      }
    } else if (phase_ == 1) {
      if (t - t_top_ >= hold_) phase_ = 2;
    } else {
      u_ = std::max(u_ - ds, r);
    }
    Command c;
    c.setpoint = u_;
    return c;
  }

 private:
  double up_, hold_, u_ = 0, t_top_ = 0;
  int phase_ = 0;
};

// The thesis's setting: the controller on its own reduced model as the plant (RK4 at 1 ms, the
// drive an ideal slew-limited speed source), measuring what the real one does (top-drive speed
// and surface torque), 40 s open loop at 7 rad/s from the operating point, then 40 s closed
// loop. Returns the time after switch-on from which the bit stays within +-5 % of 7 rad/s
// around its own final mean (< 0: never) and that mean.
struct OwnModelRun {
  double settle = -1, final_mean = 0, swing_open = 0;
};
OwnModelRun run_on_own_model(const char* name, double slew) {
  auto& f = fx();
  const auto& m = f.art->nonlinear;
  Limits lim;
  lim.slew = slew;
  lim.omega_max = f.cs.omega_max;
  lim.torque_max = f.cs.torque_max;
  const InternalModels im{&f.art->nonlinear, &f.art->linear};
  auto c = make_controller(name, f.cs, f.pm, im, lim);
  Predictor plant(m, 0);
  Eigen::VectorXd x = m.x_op;
  const double T = c->period(), t_on = 20, t_end = 60;
  const int sub = static_cast<int>(std::lround(T / 0.001));
  double u = 7.0, t = 0, lo = 1e9, hi = -1e9;
  std::vector<double> tt, ww;
  bool on = false;
  while (t < t_end - 1e-9) {
    const Measurement meas{u, model::surface_torque(m, x, u)};
    double cmd = 7.0;
    if (t >= t_on - 1e-9) {
      if (!on) c->reset(meas, u, 7.0);
      on = true;
      cmd = c->step(meas, t).setpoint;
    } else {
      c->track(meas, u, t);
    }
    const double u1 = u + std::clamp(cmd - u, -slew * T, slew * T);
    for (int i = 0; i < sub; ++i) {
      InputPoint in[3];
      for (int q = 0; q < 3; ++q) in[q].u = u + (u1 - u) * (i + 0.5 * q) / sub;
      plant.step(x, nullptr, T / sub, 0.0, in);
    }
    u = u1;
    t += T;
    const double w = model::bit_speed(m, x, u);
    if (t > t_on - 10 && t < t_on) lo = std::min(lo, w), hi = std::max(hi, w);
    if (t >= t_on) tt.push_back(t), ww.push_back(w);
  }
  OwnModelRun r;
  int n = 0;
  for (std::size_t i = 0; i < tt.size(); ++i)
    if (tt[i] > t_end - 5) r.final_mean += ww[i], ++n;
  r.final_mean /= n;
  r.swing_open = (hi - lo) / 14.0;  // swing before switch-on relative to 2 x 7 rad/s
  for (std::size_t i = 0; i < tt.size(); ++i) {
    const bool in = std::abs(ww[i] - r.final_mean) <= 0.05 * 7.0;
    if (in && r.settle < 0) r.settle = tt[i] - t_on;
    if (!in) r.settle = -1;
  }
  return r;
}

}  // namespace

// Limits are the measured values (docs/controllers.md, `stickslip eval ... --set all`) plus a
// margin of about 15 % for solver timing differences (the NMPC's solves are time-bounded).
TEST_CASE("cure at 10 rad/s^2: NMPC within 1.5 s, impedance cures, stiff drive and SoftSpeed do not",
          "[scenario]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  const auto nm = f.run("nmpc", cure_scenario(10));  // measured 1.10 s
  common_checks(nm);
  check_settle(nm, 1.5);  // the goal itself (issue 4)
  CHECK(nm.kpi.est_rms <= 0.15);  // measured 0.104 rad/s: the estimate tracks the bit
  const auto im = f.run("impedance", cure_scenario(10));  // measured 2.60 s
  common_checks(im);
  check_settle(im, 3.0);
  for (const char* n : {"stiff-pi", "softspeed"}) {
    const auto r = f.run(n, cure_scenario(10));
    common_checks(r);
    check_settle(r, -1);
    CHECK(r.kpi.ssi >= 0.9);
  }
}

TEST_CASE("steps at 10 rad/s^2: NMPC settles in under 2 s", "[scenario]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  const auto a = f.run("nmpc", step_scenario(7, 10, 10));  // measured 0.60 s, overshoot 8.0 %
  common_checks(a);
  check_settle(a, 1.2);
  CHECK(a.kpi.overshoot_percent <= 10.0);
  const auto b = f.run("nmpc", step_scenario(10, 15, 10));  // measured 0.68 s, overshoot 4.3 %
  common_checks(b);
  check_settle(b, 1.2);
  CHECK(b.kpi.overshoot_percent <= 10.0);
  const auto z = f.run("impedance", step_scenario(7, 10, 10));  // measured 2.34 s, 34 %
  common_checks(z);
  check_settle(z, 2.8);
  CHECK(a.kpi.settle < z.kpi.settle);  // never worse than the best baseline
}

TEST_CASE("steps at 1 rad/s^2: NMPC within the goals", "[scenario]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  const auto a = f.run("nmpc", step_scenario(7, 10, 1));  // measured 2.58 s (goal 4.5)
  common_checks(a);
  check_settle(a, 3.0);
  CHECK(a.kpi.overshoot_percent <= 10.0);
  const auto b = f.run("nmpc", step_scenario(10, 15, 1));  // measured 4.34 s (goal 6.5)
  common_checks(b);
  check_settle(b, 5.0);
  CHECK(b.kpi.overshoot_percent <= 10.0);
}

TEST_CASE("slew sweep: the NMPC cures at 2 rad/s^2, the impedance law does not",
          "[scenario]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  const auto nm = f.run("nmpc", cure_scenario(2));  // measured 4.90 s
  common_checks(nm);
  check_settle(nm, 5.6);
  const auto im = f.run("impedance", cure_scenario(3));  // measured: never (cures from 5)
  common_checks(im);
  check_settle(im, -1);
  // At the thesis's 1 rad/s^2 nothing here cures within 30 s (reported, docs/controllers.md).
  const auto n1 = f.run("nmpc", cure_scenario(1));
  common_checks(n1);
  check_settle(n1, -1);
}

TEST_CASE("robustness at 10 rad/s^2: friction +-20 %, 1 % torque noise, WOB +30 %",
          "[scenario]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  for (double fs : {0.8, 1.2}) {
    auto sp = cure_scenario(10);
    sp.friction_scale = fs;
    const auto r = f.run("nmpc", sp);  // measured 1.04 s (-20 %), 1.18 s (+20 %)
    common_checks(r);
    check_settle(r, 1.45);
  }
  auto n = cure_scenario(10);
  n.noise_rel = 0.01;
  const auto rn = f.run("nmpc", n);  // measured 1.10 s
  common_checks(rn);
  check_settle(rn, 1.6);
  auto w = step_scenario(7, 7, 10);
  w.t_step = -1;
  w.wob_step = 0.3;
  w.t_wob = 5;
  const auto rw = f.run("nmpc", w);
  common_checks(rw);
  check_settle(rw, 1.75);  // measured 1.48 s after the WOB step
  const auto iw = f.run("impedance", w);
  common_checks(iw);
  check_settle(iw, 2.2);  // measured 1.86 s
  CHECK(rw.kpi.settle < iw.kpi.settle);  // never worse than the best baseline
}

// Switched on in stick-slip towards another speed: the NMPC keeps its wave term (no wave pause
// after a change in stick-slip, wave_steady) and cures faster than the impedance law. With the
// pause after every change (before wave_steady) the cure to 5 rad/s took 4.38 s.
TEST_CASE("cure switched on towards 10 and 5 rad/s, at 10 rad/s^2", "[scenario]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  const double limit[2] = {2.6, 3.6};     // NMPC measured 2.26 s, 3.16 s
  const double baseline[2] = {3.1, 4.5};  // impedance measured 2.76 s, 4.08 s
  int i = 0;
  for (double r1 : {10.0, 5.0}) {
    const auto sp = cure_to_scenario(r1, 10);
    const auto n = f.run("nmpc", sp);
    const auto z = f.run("impedance", sp);
    common_checks(n);
    common_checks(z);
    check_settle(n, limit[i]);
    check_settle(z, baseline[i]);
    CHECK(n.kpi.settle < z.kpi.settle);  // never worse than the best baseline
    ++i;
  }
}

// The field-1200m preset (PI drive, 88 states), commissioned here from its config as a user
// would (tests/control/data/field-1200m-commission.toml: 4-state residualization), then run with
// the same controller settings. Measured with `stickslip eval config/field-1200m.toml --slews 10`.
TEST_CASE("field-1200m commissioned from its config: NMPC cures and settles, baselines as measured",
          "[scenario][field]") {
  const std::string cfg = std::string(CONTROL_DATA) + "/field-1200m-commission.toml";
  const auto com = reduction::commission(cfg, nullptr);
  REQUIRE(com.artifact.nonlinear.order() == 4);
  ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/field-1200m.toml");
  const plant::Model pm = plant::load_model(doc.root());
  const plant::SimOptions so = plant::load_sim_options(doc.root());
  // The preset and the commissioning copy describe the same well.
  REQUIRE(com.artifact.config_hash == model::config_hash(pm));
  ControllerSettings cs = fx().cs;
  const InternalModels im{&com.artifact.nonlinear, &com.artifact.linear};
  auto run = [&](const std::string& name, const ScenarioSpec& spec) {
    return run_scenario(pm, so, spec,
                        [&](const Limits& l) { return make_controller(name, cs, pm, im, l); },
                        cs.omega_max);
  };
  const auto cure = run("nmpc", cure_scenario(10));  // measured 3.34 s
  common_checks(cure);
  check_settle(cure, 4.0);
  const auto a = run("nmpc", step_scenario(7, 10, 10));  // measured 1.88 s, overshoot 2.3 %
  common_checks(a);
  check_settle(a, 2.3);
  CHECK(a.kpi.overshoot_percent <= 10.0);
  const auto b = run("nmpc", step_scenario(10, 15, 10));  // measured 2.10 s, overshoot 2.2 %
  common_checks(b);
  check_settle(b, 2.5);
  CHECK(b.kpi.overshoot_percent <= 10.0);
  const auto z = run("impedance", cure_scenario(10));  // measured 13.74 s
  common_checks(z);
  check_settle(z, 16.0);
  CHECK(cure.kpi.settle < z.kpi.settle);  // never worse than the best baseline
  // The linear MPC (its EKF on the reduced model, the prediction on the tangent): measured
  // 11.30 s, est RMS 0.38 rad/s (12-20); the goal is the thesis's linear-MPC cure, 20 s.
  const auto lin = run("linear-mpc", cure_scenario(10));
  common_checks(lin);
  check_settle(lin, 20.0);
  CHECK(lin.kpi.est_rms < 1.0);
  CHECK(cure.kpi.settle < lin.kpi.settle);
  for (const char* n : {"stiff-pi", "softspeed"}) {
    const auto r = run(n, cure_scenario(10));  // measured: neither cures
    common_checks(r);
    check_settle(r, -1);
  }
}

// What a user who commissions thesis-1200m today gets (a better-fitting model than the committed
// artifact, docs/controllers.md, "Robust to the commissioned model"): the NMPC meets the 1.5 s cure
// goal there too (measured 1.46 s against 1.10 s on the committed artifact; 1.60 s with the
// previous q_torque 5e-6 / q_friction 1e5), and the worst switch-on phase is bounded (measured
// 3.40 s; 8.12 s with the first wave-term tuning, whose estimator diverged there).
TEST_CASE("thesis-1200m commissioned anew: NMPC cures, worst switch-on phase bounded",
          "[scenario][recommission]") {
  auto& f = fx();
  const auto com =
      reduction::commission(std::string(CONTROL_DATA) + "/thesis-1200m-commission.toml", nullptr);
  REQUIRE(com.artifact.nonlinear.order() == 4);
  REQUIRE(com.artifact.config_hash == model::config_hash(f.pm));
  const InternalModels im{&com.artifact.nonlinear, &com.artifact.linear};
  auto run = [&](const ScenarioSpec& spec) {
    return run_scenario(f.pm, f.so, spec,
                        [&](const Limits& l) { return make_controller("nmpc", f.cs, f.pm, im, l); },
                        f.cs.omega_max);
  };
  double sum = 0, worst = 0;
  for (int k = 0; k < 10; ++k) {
    auto sp = cure_scenario(10);
    sp.t_on = 10.0 + 0.18 * k;
    sp.t_end = sp.t_on + 30.0;
    const auto r = run(sp);
    common_checks(r);
    INFO("switch-on at " << sp.t_on << " s: cure " << r.kpi.settle << " s");
    REQUIRE(r.kpi.settle >= 0);
    // measured 1.46 s (goal 1.5), on the band's edge: the second swing peaks at 7.35 rad/s, and
    // one that leaves the band settles at ~1.6 s
    if (k == 0) CHECK(r.kpi.settle <= 1.7);
    sum += r.kpi.settle;
    worst = std::max(worst, r.kpi.settle);
  }
  CHECK(sum / 10 <= 2.1);  // measured 1.83 s
  CHECK(worst <= 3.9);     // measured 3.40 s
}

// At the thesis's 1 rad/s^2 no controller here cures. The open-loop escapes show what the drive
// can do: every escape whose ramps fit into 10 s (up to +5 rad/s) leaves the stick-slip as it
// was (measured: 25 of 25 profiles, up 1..5 rad/s, hold 0..4 s, SSI 0.95-0.97 after 50 s).
TEST_CASE("1 rad/s^2: no escape that fits into 10 s cures the stick-slip", "[scenario][physics]") {
  auto& f = fx();
  for (double up : {2.0, 5.0}) {
    for (double hold : {0.0, 3.0}) {
      auto spec = cure_scenario(1);
      spec.t_end = 60;
      const auto r = run_scenario(
          f.pm, f.so, spec,
          [&](const Limits& l) { return std::make_unique<Escape>(0.02, l, up, hold); },
          f.cs.omega_max);
      INFO("escape up " << up << " hold " << hold << ": SSI " << r.kpi.ssi);
      common_checks(r);
      check_settle(r, -1);
      CHECK(r.kpi.ssi >= 0.9);
    }
  }
}

// The thesis's NMPC controlled its own reduced model. Ours, put in that setting (through the
// EKF still), cures there too but not faster (measured 2.70 s; on the 86-state plant 1.10 s:
// the tuning is for the plant, docs/controllers.md), and it does not cure at 1 rad/s^2 there.
// This run is sensitive to rounding: with forward sensitivities instead of the adjoint (the
// same gradient to 1e-13) it measured 2.14 s.
TEST_CASE("on its own reduced model the NMPC cures at 10 rad/s^2, and not at 1 rad/s^2",
          "[scenario][own-model]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  const auto a = run_on_own_model("nmpc", 10);  // measured 2.70 s (full plant: 1.10 s)
  INFO("own model, 10 rad/s^2: settle " << a.settle << " s around " << a.final_mean);
  CHECK(a.swing_open >= 0.9);  // the reduced model is in stick-slip before switch-on
  CHECK(a.settle >= 0);
  CHECK(a.settle <= 3.0);
  // The mean-speed identity does not hold in the reduced model itself (its bit-speed output has
  // a 5 % static error at 7 rad/s): measured final mean 7.34 rad/s.
  CHECK(a.final_mean == Approx(7.34).margin(0.1));
  // Measured: never settles; once, on a loaded CI machine (solves cut by their time budget), it
  // came to rest around 4.74 rad/s instead. Either way it is not cured at the target.
  const auto b = run_on_own_model("nmpc", 1);
  INFO("own model, 1 rad/s^2: settle " << b.settle << " around " << b.final_mean);
  CHECK((b.settle < 0 || std::abs(b.final_mean - a.final_mean) > 0.05 * 7.0));
}

// The cure time depends on the switch-on phase (`stickslip eval --set phases`): over ten
// switch-on times in one stick-slip period the NMPC cures every time and on average faster than
// the impedance law as configured (measured mean 1.76 s, range 0.64-2.90 s; impedance 3.35 s,
// 2.60-4.10 s).
TEST_CASE("cure at 10 rad/s^2 over one stick-slip period of switch-on phases", "[scenario][phases]") {
  auto& f = fx();
  REQUIRE(f.art.has_value());
  double sum_n = 0, sum_i = 0, max_n = 0;
  for (int k = 0; k < 10; ++k) {
    auto sp = cure_scenario(10);
    sp.t_on = 10.0 + 0.18 * k;
    sp.t_end = sp.t_on + 30.0;
    const auto n = f.run("nmpc", sp);
    const auto i = f.run("impedance", sp);
    common_checks(n);
    common_checks(i);
    INFO("switch-on at " << sp.t_on << " s: nmpc " << n.kpi.settle << " s, impedance " << i.kpi.settle);
    REQUIRE(n.kpi.settle >= 0);
    REQUIRE(i.kpi.settle >= 0);
    sum_n += n.kpi.settle;
    sum_i += i.kpi.settle;
    max_n = std::max(max_n, n.kpi.settle);
  }
  CHECK(sum_n / 10 <= 2.05);
  CHECK(max_n <= 3.3);
  CHECK(sum_n < sum_i);  // never worse than the best baseline, on average over the phase
}

// Loop delay (issue 21): the rig's status frames report the state half the delay late and its
// setpoints take effect half the delay after they are sent (plant/delay_line.hpp, as plant_sim
// does). The goals, on the model a user commissions from the preset today: cure within 1.5 s at
// 20 and at 40 ms, at 20 ms no more than 10 % slower than at 0 ms, steps within 2 s. Measured
// 12-20: cure 1.16 / 1.16 / 1.18 s at 0 / 20 / 40 ms; steps 0.62 / 0.70 s at 40 ms. Without the
// compensation the cure takes 2.00 s at 40 ms.
TEST_CASE("loop delay: the delay-aware NMPC on the preset commissioned now meets the goals",
          "[scenario][delay]") {
  auto& f = fx();
  const auto com =
      reduction::commission(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml", nullptr);
  REQUIRE(com.artifact.config_hash == model::config_hash(f.pm));
  const InternalModels im{&com.artifact.nonlinear, &com.artifact.linear};
  auto run = [&](ScenarioSpec spec, double delay, bool compensate) {
    spec.sensor_delay = spec.actuation_delay = 0.5 * delay;
    ControllerSettings cs = f.cs;
    cs.delay = compensate ? delay : 0.0;
    const auto r = run_scenario(
        f.pm, f.so, spec, [&](const Limits& l) { return make_controller("nmpc", cs, f.pm, im, l); },
        cs.omega_max);
    INFO(spec.name << " at " << 1e3 * delay << " ms" << (compensate ? "" : " uncompensated")
                   << ": settle " << r.kpi.settle << " s");
    common_checks(r);
    return r;
  };
  const auto c0 = run(cure_scenario(10), 0.0, true);
  const auto c20 = run(cure_scenario(10), 0.02, true);
  const auto c40 = run(cure_scenario(10), 0.04, true);
  check_settle(c0, 1.5);
  check_settle(c20, 1.5);
  check_settle(c40, 1.5);
  CHECK(c20.kpi.settle <= 1.10 * c0.kpi.settle);
  for (double delay : {0.02, 0.04}) {
    check_settle(run(step_scenario(7, 10, 10), delay, true), 2.0);
    check_settle(run(step_scenario(10, 15, 10), delay, true), 2.0);
  }
  // The compensation is what meets them: without it the 40 ms cure is slower.
  const auto n40 = run(cure_scenario(10), 0.04, false);
  CHECK((n40.kpi.settle < 0 || n40.kpi.settle > c40.kpi.settle));
}
