// The issue-4 scenarios on the full-order thesis-1200m plant, on the model a user gets: the
// fixture commissions config/thesis-1200m.toml once per test process (reduction::commission, as
// `stickslip commission` does) and every MPC here runs on that artifact. Limits are the goals
// (issue 4: cure <= 1.5 s, steps <= 2 s at 10 rad/s^2; steps <= 4.5 / 6.5 s at 1 rad/s^2) and
// "never worse than the best tuned baseline" (config/controllers-tuned-thesis-1200m.toml, made
// by `stickslip tune`) for every scenario of eval's main and robust sets. A goal the NMPC misses
// today is asserted in a test case tagged [!mayfail] whose name says so: Catch2 reports its
// failed checks, ctest stays green, and docs/journal.md gives the measured miss.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/model/reduced_dynamics.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/eval/scenario_sets.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/reduction/commission.hpp"

using namespace stickslip;
using namespace stickslip::control;
using namespace stickslip::eval;

namespace {

const std::string kSrc = STICKSLIP_SOURCE_DIR;

// The scenario runs are lockstep (the plant waits for each step), so the NMPC's solve budget only
// decides where a solve stops when the machine is loaded: on an idle one no solve comes near the
// 4 ms (bench p99 0.1-0.35 ms), all end on max_eval or convergence. The tests raise the budget to
// 0.1 s so that a shared CI machine gives the idle machine's closed loop (at 4 ms under a load of
// 11 on 2 vCPUs the standard cure measured 1.44 s instead of 1.16 s).
// The settings as the tools give them: derived for the well where the file leaves them out.
ControllerSettings settings(const std::string& file, const std::string& well) {
  const ConfigDoc doc = ConfigDoc::load(well);
  ControllerSettings cs = load_well_settings(file, plant::load_checked_well(doc.root()).figures).settings;
  cs.nmpc.max_time = std::max(cs.nmpc.max_time * STICKSLIP_TEST_TIME_SCALE, 0.1);
  cs.linear_mpc.max_time = std::max(cs.linear_mpc.max_time * STICKSLIP_TEST_TIME_SCALE, 0.1);
  return cs;
}

struct Fixture {
  ConfigDoc doc = ConfigDoc::load(kSrc + "/config/thesis-1200m.toml");
  plant::Model pm = plant::load_model(doc.root());
  plant::SimOptions so = plant::load_sim_options(doc.root());
  ControllerSettings cs = settings(kSrc + "/config/controllers.toml", kSrc + "/config/thesis-1200m.toml");
  // The baselines at their best for this well (`stickslip tune`, docs/controllers.md).
  ControllerSettings tuned = settings(kSrc + "/config/controllers-tuned-thesis-1200m.toml",
                                      kSrc + "/config/thesis-1200m.toml");
  // What `stickslip commission config/thesis-1200m.toml` gives today (~3 s on an idle machine).
  model::Artifact art = reduction::commission(kSrc + "/config/thesis-1200m.toml", nullptr).artifact;
  RunResult run(const std::string& name, const ScenarioSpec& spec, const ControllerSettings& s) {
    const InternalModels im{&art.nonlinear, &art.linear};
    return run_scenario(pm, so, spec,
                        [&](const Limits& l) { return make_controller(name, s, pm, im, l); },
                        s.omega_max);
  }
  RunResult run(const std::string& name, const ScenarioSpec& spec) { return run(name, spec, cs); }
  RunResult run_tuned(const std::string& name, const ScenarioSpec& spec) {
    return run(name, spec, tuned);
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
// it probes what 1 rad/s^2 can do at all (docs/controllers.md, "Why 1 rad/s^2 does not cure").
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
  const auto& m = f.art.nonlinear;
  Limits lim;
  lim.slew = slew;
  lim.omega_max = f.cs.omega_max;
  lim.torque_max = f.cs.torque_max;
  const InternalModels im{&f.art.nonlinear, &f.art.linear};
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


// The reduced model's equilibrium at constant input u (Newton from its operating point): the
// state the own-model run ends in when the NMPC's estimate sits on the target. Its bit-speed
// output is that run's final mean: the estimate's bias comes from the mean-speed identity (the
// bit's mean is the top drive's), so the NMPC holds u at the target and the model's own static
// error stays in its bit speed.
double equilibrium_bit_speed(const model::ReducedModel& m, double u) {
  Eigen::VectorXd x = m.x_op, f(m.order()), ju(m.order());
  Eigen::MatrixXd jx(m.order(), m.order());
  for (int it = 0; it < 50; ++it) {
    model::rhs(m, x, u, f);
    if (f.norm() < 1e-10 * (1 + x.norm())) break;
    model::jacobian(m, x, u, jx, ju);
    x -= jx.partialPivLu().solve(f);
  }
  model::rhs(m, x, u, f);
  REQUIRE(f.norm() < 1e-6 * (1 + x.norm()));
  return model::bit_speed(m, x, u);
}

// The tuned baselines' best settle time in one scenario (< 0: none settles), each run checked.
// A case that is met and its known miss (a [!mayfail] case) share their runs.
const RunResult& tuned_run(const std::string& name, const ScenarioSpec& sp) {
  static std::map<std::string, RunResult> cache;
  const std::string key = name + "|" + sp.name + "|" + std::to_string(sp.slew) + "|" +
                          std::to_string(sp.t_on) + "|" + std::to_string(sp.r1);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, fx().run_tuned(name, sp)).first;
  return it->second;
}

const std::vector<std::string> kTunedLaws{"impedance", "softspeed"};
const std::vector<std::string> kTunedAll{"impedance", "softspeed", "linear-mpc"};

double best_tuned_baseline(const ScenarioSpec& sp, std::string& who,
                           const std::vector<std::string>& names = kTunedLaws) {
  double best = -1;
  for (const std::string& n : names) {
    const RunResult& r = tuned_run(n, sp);
    common_checks(r);
    if (r.kpi.settle >= 0 && (best < 0 || r.kpi.settle < best)) best = r.kpi.settle, who = n;
  }
  return best;
}

// NMPC settle <= the best tuned baseline's (a baseline that settles where the NMPC does not
// fails it; none settling asks nothing).
void check_not_worse(const RunResult& nm, double best, const std::string& who) {
  INFO(nm.scenario << " slew " << nm.slew << ": nmpc " << nm.kpi.settle << " s, best tuned baseline ("
                   << who << ") " << best << " s");
  if (best < 0) return;
  CHECK(nm.kpi.settle >= 0);
  CHECK(nm.kpi.settle <= best);
}

const RunResult& nmpc_run(const ScenarioSpec& sp) {
  static std::map<std::string, RunResult> cache;
  const std::string key = sp.name + "|" + std::to_string(sp.slew) + "|" + std::to_string(sp.t_on) +
                          "|" + std::to_string(sp.r1);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, fx().run("nmpc", sp)).first;
  return it->second;
}

std::vector<ScenarioJob> jobs(std::vector<std::string> sets) {
  SetOptions o;
  o.sets = std::move(sets);
  o.slews = {10, 1};
  return scenario_jobs(o);
}

}  // namespace

// Eval's main set (cure, 7->10, 10->15 at 10 and 1 rad/s^2): the goals, and never worse than the
// best tuned baseline (impedance, SoftSpeed and the linear MPC, which has the NMPC's estimator and
// cost: docs/controllers.md "The linear MPC"; cure 1.10 s each, 12-20). The shipped stiff drive and SoftSpeed (a = 1, J = 2900 kg m^2) never cure
// (reported, docs/controllers.md); tuned, SoftSpeed does.
TEST_CASE("main set on the preset commissioned now: NMPC goals met, never worse than the best tuned baseline",
          "[scenario][main]") {
  auto& f = fx();
  for (const auto& j : jobs({"main"})) {
    const ScenarioSpec& sp = j.spec;
    const RunResult& nm = nmpc_run(sp);
    common_checks(nm);
    std::string who;
    const double best = best_tuned_baseline(sp, who, kTunedAll);
    check_not_worse(nm, best, who);
    const bool cure = sp.t_step < 0;
    if (sp.slew == 10) {
      check_settle(nm, cure ? 1.5 : 2.0);  // the goals (issue 4)
      if (cure) CHECK(nm.kpi.est_rms <= 1.0);  // the estimate tracks the bit (issue 22's bar)
    } else if (cure) {
      check_settle(nm, -1);  // 1 rad/s^2: nothing cures ("Why 1 rad/s^2 does not cure")
    } else {
      check_settle(nm, sp.r1 == 10 ? 4.5 : 6.5);  // the goals at 1 rad/s^2 (issue 4)
    }
    if (!cure) CHECK(nm.kpi.overshoot_percent <= 10.0);
  }
  for (const char* n : {"stiff-pi", "softspeed"}) {
    const auto r = f.run(n, cure_scenario(10));
    common_checks(r);
    check_settle(r, -1);
    CHECK(r.kpi.ssi >= 0.9);
  }
}

// The cure's estimate error: 0.15 rad/s rms was the limit on the model committed before 12-20
// (measured 0.104 there). On the preset commissioned now the EKF tracks the open-loop stick-slip
// worse (1.21 against 0.67 rad/s rms before switch-on, same settings) and the faster bias of
// tau_bias 0.5 adds to the first seconds after switch-on (docs/controllers.md "The estimate
// error"). Asserted, and known to fail.
TEST_CASE("main set: the NMPC's cure estimate error within 0.15 rad/s rms (not met: 0.281;"
          " issue 22)",
          "[scenario][main][estimate][!mayfail]") {
  const RunResult& nm = nmpc_run(cure_scenario(10));
  INFO("cure est RMS " << nm.kpi.est_rms << " rad/s");
  CHECK(nm.kpi.est_rms >= 0);
  CHECK(nm.kpi.est_rms <= 0.15);
}

// Eval's robust set (friction -+20 %, 1 % torque noise, WOB +30 %, switched on in stick-slip
// towards 10 and 5 rad/s), all at 10 rad/s^2: the NMPC cures each within the case's goal (set per
// case when the robust tests were written: friction 1.45 s, noise 1.6 s, WOB 1.75 s after the WOB
// step, towards 10 / 5 rad/s 2.6 / 3.6 s), faster than the impedance law as shipped where that
// was asserted (WOB, the two switch-ons; the shipped law within its own measured bounds, 2.2 /
// 3.1 / 4.5 s), and never slower than the best tuned baseline (impedance, SoftSpeed, linear MPC)
// in every case. The last misses were the switch-on towards 5 rad/s (until q_disturbance 1e6, 12-20:
// 2.42 -> 1.52 s, tuned impedance 2.06 s) and WOB +30 % (until torque_follow, 12-21: 1.26 -> 1.06 s,
// the tuned linear MPC's 1.06 s; docs/controllers.md "The load step"), [!mayfail] until then.
namespace {
double robust_goal(const ScenarioSpec& sp) {
  if (sp.name == "cure torque noise 1%") return 1.6;
  if (sp.name == "WOB +30% at 7") return 1.75;
  if (sp.name == "cure to 10 rad/s") return 2.6;
  if (sp.name == "cure to 5 rad/s") return 3.6;
  return 1.45;  // friction -20 % and +20 %
}

// The shipped impedance law's bound where the NMPC is asserted against it (< 0: not asserted).
double shipped_impedance_bound(const ScenarioSpec& sp) {
  if (sp.name == "WOB +30% at 7") return 2.2;
  if (sp.name == "cure to 10 rad/s") return 3.1;
  if (sp.name == "cure to 5 rad/s") return 4.5;
  return -1;
}
}  // namespace

TEST_CASE("robust set on the preset commissioned now: NMPC within each case's goal, faster than the"
          " shipped impedance law, never worse than the tuned baselines",
          "[scenario][robust]") {
  auto& f = fx();
  for (const auto& j : jobs({"robust"})) {
    const RunResult& nm = nmpc_run(j.spec);
    common_checks(nm);
    check_settle(nm, robust_goal(j.spec));
    const double bound = shipped_impedance_bound(j.spec);
    if (bound > 0) {
      const auto z = f.run("impedance", j.spec);
      common_checks(z);
      check_settle(z, bound);
      CHECK(nm.kpi.settle < z.kpi.settle);
    }
    std::string who;
    check_not_worse(nm, best_tuned_baseline(j.spec, who, kTunedAll), who);
  }
}


// The slew sweep's lowest cure: the NMPC cures at 2 rad/s^2 (within the 40 s run; no goal names a
// time there), no slower than a tuned baseline.
TEST_CASE("slew sweep: the NMPC cures at 2 rad/s^2", "[scenario][sweep]") {
  const auto sp = cure_scenario(2);
  const auto nm = fx().run("nmpc", sp);
  common_checks(nm);
  INFO("nmpc at 2 rad/s^2: settle " << nm.kpi.settle << " s");
  CHECK(nm.kpi.settle >= 0);
  std::string who;
  check_not_worse(nm, best_tuned_baseline(sp, who), who);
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
// EKF still), on the preset's model commissioned now: the cure goal of 1.5 s, and no cure at
// 1 rad/s^2 there. The final mean is the model's own static output at u = 7, computed.
const OwnModelRun& own_model_cure() {
  static const OwnModelRun a = run_on_own_model("nmpc", 10);
  return a;
}

TEST_CASE("on its own reduced model the NMPC cures at 10 rad/s^2 within 1.5 s around its own"
          " output, and not at 1 rad/s^2",
          "[scenario][own-model]") {
  auto& f = fx();
  const double w_eq = equilibrium_bit_speed(f.art.nonlinear, 7.0);
  const OwnModelRun& a = own_model_cure();
  INFO("own model, 10 rad/s^2: settle " << a.settle << " s around " << a.final_mean
                                        << " (model equilibrium at u = 7: " << w_eq << ")");
  CHECK(a.swing_open >= 0.9);  // the reduced model is in stick-slip before switch-on
  CHECK(a.final_mean == Approx(w_eq).margin(0.01 * 7.0));  // sse <= 1 %, around its own output
  CHECK(a.settle >= 0);
  CHECK(a.settle <= 1.5);  // the cure goal (measured 1.50 s, 12-20)
  const auto b = run_on_own_model("nmpc", 1);
  INFO("own model, 1 rad/s^2: settle " << b.settle << " around " << b.final_mean);
  CHECK((b.settle < 0 || std::abs(b.final_mean - w_eq) > 0.05 * 7.0));
}

// The cure time depends on the switch-on phase (`stickslip eval --set phases`): over ten
// switch-on times in one stick-slip period the goal is the cure's 1.5 s on average and no phase
// over 2 s (met since q_disturbance 1e6, 12-20: 1.98 s, was 2.08), and the NMPC no slower on
// average than the tuned impedance law (the better tuned baseline over the phases).
struct PhaseRuns {
  double sum_n = 0, sum_i = 0, max_n = 0;
};

const PhaseRuns& phase_runs() {
  static const PhaseRuns p = [] {
  auto& f = fx();
  double sum_n = 0, sum_i = 0, max_n = 0;
  SetOptions o;
  o.sets = {"phases"};
  for (const auto& j : scenario_jobs(o)) {
    const auto n = f.run("nmpc", j.spec);
    const auto i = f.run_tuned("impedance", j.spec);
    common_checks(n);
    common_checks(i);
    INFO("switch-on at " << j.spec.t_on << " s: nmpc " << n.kpi.settle << " s, tuned impedance "
                         << i.kpi.settle);
    REQUIRE(n.kpi.settle >= 0);
    REQUIRE(i.kpi.settle >= 0);
    sum_n += n.kpi.settle;
    sum_i += i.kpi.settle;
    max_n = std::max(max_n, n.kpi.settle);
  }
  return PhaseRuns{sum_n, sum_i, max_n};
  }();
  return p;
}

TEST_CASE("cure at 10 rad/s^2 over one stick-slip period of switch-on phases: every phase cured,"
          " mean <= 1.5 s, max <= 2.0 s, no slower on average than the tuned impedance law",
          "[scenario][phases]") {
  const PhaseRuns& p = phase_runs();
  INFO("nmpc mean " << p.sum_n / kPhases << " s, max " << p.max_n << " s; tuned impedance mean "
                    << p.sum_i / kPhases << " s");
  CHECK(p.sum_n / kPhases <= 1.5);
  CHECK(p.max_n <= 2.0);
  CHECK(p.sum_n <= p.sum_i);
}

// The field-1200m preset (PI drive, 88 states), commissioned once from its config as a user would
// (its [commission] table: 4-state residualization), then run with its controllers file
// (config/controllers.toml derived for the well: with its PI drive q_torque is off in the pause
// after a target change, torque_pause; without it the 10->15 step took 2.20 s). The goals: the cure
// within 3.0 s as first set for this well, the steps within 2 s as on the thesis well; the
// baselines are the shipped ones (`stickslip tune` has tuned them for thesis-1200m only).
// Measured with `stickslip eval config/field-1200m.toml --artifact DIR --slews 10 --solve-time 0.1`.
struct FieldWell {
  model::Artifact art =
      reduction::commission(kSrc + "/config/field-1200m.toml", nullptr)
          .artifact;
  ConfigDoc doc = ConfigDoc::load(kSrc + "/config/field-1200m.toml");
  plant::Model pm = plant::load_model(doc.root());
  plant::SimOptions so = plant::load_sim_options(doc.root());
  ControllerSettings cs = settings(kSrc + "/config/controllers.toml", kSrc + "/config/field-1200m.toml");
  RunResult run(const std::string& name, const ScenarioSpec& spec) {
    const InternalModels im{&art.nonlinear, &art.linear};
    return run_scenario(pm, so, spec,
                        [&](const Limits& l) { return make_controller(name, cs, pm, im, l); },
                        cs.omega_max);
  }
};

FieldWell& field() {
  static FieldWell w;
  return w;
}

TEST_CASE("field-1200m commissioned from its config: NMPC cures within 3 s, baselines as measured",
          "[scenario][field]") {
  auto& w = field();
  REQUIRE(w.art.nonlinear.order() == 4);
  // The artifact belongs to the plant the runs use.
  REQUIRE(w.art.config_hash == model::config_hash(w.pm));
  const auto cure = w.run("nmpc", cure_scenario(10));
  common_checks(cure);
  check_settle(cure, 3.0);
  const auto z = w.run("impedance", cure_scenario(10));
  common_checks(z);
  CHECK(z.kpi.settle >= 0);
  CHECK(cure.kpi.settle <= z.kpi.settle);  // never worse than the (shipped) baseline
  // The linear MPC (its EKF on the reduced model, the prediction on the tangent): measured
  // 11.30 s, est RMS 0.38 rad/s (12-20), 5.56 s, 0.46 rad/s on the configuration of 12-21; the
  // goal is the thesis's linear-MPC cure, 20 s.
  const auto lin = w.run("linear-mpc", cure_scenario(10));
  common_checks(lin);
  check_settle(lin, 20.0);
  CHECK(lin.kpi.est_rms < 1.0);
  CHECK(cure.kpi.settle < lin.kpi.settle);
  for (const char* n : {"stiff-pi", "softspeed"}) {
    const auto r = w.run(n, cure_scenario(10));  // measured: neither cures
    common_checks(r);
    check_settle(r, -1);
  }
}

const RunResult& field_step(double r0) {
  static const RunResult a = field().run("nmpc", step_scenario(7, 10, 10));
  static const RunResult b = field().run("nmpc", step_scenario(10, 15, 10));
  return r0 == 7.0 ? a : b;
}

// Measured 12-21 00:32 (torque_pause, q_disturbance 1e6): 1.56 / 1.74 s, overshoot 6.4 / 5.8 %
// (6.1 / 5.5 % with 5e5); the best baseline, the linear MPC, 5.10 / 5.12 s, the shipped
// impedance law 8.42 / 8.52 s (stiff-pi and SoftSpeed never settle, docs/controllers.md).
TEST_CASE("field-1200m: NMPC steps 7->10 and 10->15 within 2 s, no slower than the baselines",
          "[scenario][field]") {
  for (double r0 : {7.0, 10.0}) {
    const RunResult& s = field_step(r0);
    INFO("step from " << r0 << ": settle " << s.kpi.settle << " s, overshoot "
                      << s.kpi.overshoot_percent << " %");
    common_checks(s);
    check_settle(s, 2.0);
    CHECK(s.kpi.overshoot_percent <= 10.0);
    for (const char* n : {"impedance", "linear-mpc"}) {
      const auto b = field().run(n, step_scenario(r0, r0 == 7.0 ? 10 : 15, 10));
      INFO(n << " settle " << b.kpi.settle << " s");
      common_checks(b);
      CHECK(b.kpi.settle >= 0);
      CHECK(s.kpi.settle <= b.kpi.settle);
    }
  }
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
  REQUIRE(f.art.config_hash == model::config_hash(f.pm));
  const InternalModels im{&f.art.nonlinear, &f.art.linear};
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

// The real-time HIL compares stickslipd with eval given the run's median loop delay; the
// daemon's first tick predicts over its own, a few microseconds off. The NMPC's first solve of a
// switch-on in stick-slip must not jump with that: from the hold alone it stopped at max_eval
// short of its first knot's bound at 10.097 ms (first move 6.945 rad/s) and converged at 10.133
// ms (6.8 rad/s), and the cure's traces were 0.17 rad/s apart, over the HIL's 0.05 rad/s
// (ctest daemon_hil_realtime failed on it once, 12-21). A cold solve (nmpc_solve.cpp) may now
// take twice its evaluation budget (max_eval within max_steps). SLSQP also ended a cold solve on
// ftol_rel at 10.008, 10.070, 10.072 and 10.156 ms (first move 7.06 rad/s, traces 0.35 rad/s
// apart; CI failed on it, 12-25) and at 10.176 (6.93): it now runs once more from where it
// stopped. Plant as plant_sim's in that test: 10 ms of actuation delay, none on the sensor; the
// cure of tests/system/scenarios/cure-short.toml.
TEST_CASE("switch-on in stick-slip: the NMPC's first move and cure do not jump with the predicted"
          " loop delay (10.00-10.39 ms)", "[scenario][delay]") {
  auto& f = fx();
  const InternalModels im{&f.art.nonlinear, &f.art.linear};
  ScenarioSpec spec = cure_scenario(10);
  spec.t_end = 18;
  spec.actuation_delay = 0.01;
  std::vector<RunResult> runs;
  for (double delay : {0.01005, 0.010008, 0.01007, 0.010072, 0.010097, 0.010133, 0.010156,
                       0.010176, 0.010389}) {
    ControllerSettings cs = f.cs;
    cs.delay = delay;
    runs.push_back(run_scenario(
        f.pm, f.so, spec, [&](const Limits& l) { return make_controller("nmpc", cs, f.pm, im, l); },
        cs.omega_max));
    common_checks(runs.back());
  }
  const auto at_on = [&](const RunResult& r) {
    for (std::size_t i = 0; i < r.trace.t.size(); ++i)
      if (r.trace.t[i] >= spec.t_on - 1e-9) return r.trace.setpoint[i];
    return std::nan("");
  };
  for (std::size_t k = 1; k < runs.size(); ++k) {
    INFO("run " << k << ": first move " << at_on(runs[k]) << " against " << at_on(runs[0]));
    CHECK(std::abs(at_on(runs[k]) - at_on(runs[0])) <= 0.01);
    double mx = 0;
    for (std::size_t i = 0; i < runs[k].trace.t.size() && i < runs[0].trace.t.size(); ++i)
      if (runs[0].trace.t[i] >= spec.t_on) mx = std::max(mx, std::abs(runs[k].trace.bit[i] - runs[0].trace.bit[i]));
    INFO("bit speed up to " << mx << " rad/s apart");
    CHECK(mx <= 0.05);
  }
}

// The estimate over ticks that did not run (ScenarioSpec::replay_steps leaves them out, as a
// stalled wake-up or a busy worker does in stickslipd): the NMPC carries it over the periods
// missed (nmpc_solve.cpp, carry_over_missed). Measured before that: one tick missed at 8.1 s of
// the cure's stick-slip (STANDBY) put the bit-speed estimate up to 0.42 rad/s off the run that
// missed none, ten (0.2 s) 4.24 rad/s; with it 0.071 and 1.26. Goal: one missed tick moves it
// less than 0.1 rad/s (a third of the estimator's rms error in the cure, 0.28).
TEST_CASE("a tick that did not run: the NMPC's estimate is carried over the period it missed",
          "[scenario][replay]") {
  Fixture& f = fx();
  ScenarioSpec s = cure_scenario(10.0);
  s.t_end = 11;
  auto replayed = [&](long from, long to) {  // every tick but those at plant steps [from, to)
    ScenarioSpec r = s;
    for (long k = 0; k <= 1100; k += 2)
      if (k < from || k >= to) r.replay_steps.push_back(k);
    return r;
  };
  const RunResult ref = f.run("nmpc", replayed(0, 0));
  auto estimate_off = [&](long from, long to) {
    const RunResult g = f.run("nmpc", replayed(from, to));
    REQUIRE(g.trace.t.size() == ref.trace.t.size() - static_cast<std::size_t>((to - from) / 2));
    double off = 0;
    for (std::size_t i = 0, j = 0; i < ref.trace.t.size(); ++i) {
      while (j < g.trace.t.size() && g.trace.t[j] < ref.trace.t[i] - 1e-9) ++j;
      if (j == g.trace.t.size() || std::abs(g.trace.t[j] - ref.trace.t[i]) > 1e-9) continue;
      if (ref.trace.t[i] < s.t_on) off = std::max(off, std::abs(g.trace.bit_est[j] - ref.trace.bit_est[i]));
    }
    return off;
  };
  const double one = estimate_off(810, 812), ten = estimate_off(810, 830);
  INFO("estimate off the run that missed none: one tick missed " << one << " rad/s, ten " << ten);
  CHECK(one < 0.1);
  CHECK(ten < 2.0);  // 4.24 without the carry-over
}
