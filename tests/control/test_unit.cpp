// NMPC internals: exact gradients, feasible warm starts, constraint checks; estimator
// convergence; baseline laws.
#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <filesystem>
#include <vector>

#include "small_model.hpp"
#include "stickslip/control/baselines.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/control/linear_mpc.hpp"
#include "stickslip/control/nmpc.hpp"
#include "stickslip/control/nmpc_solve.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/model/reduced_dynamics.hpp"

using namespace stickslip;
using namespace stickslip::control;

namespace {
NmpcConfig small_cfg(int moves) {
  NmpcConfig c;
  c.blocks.assign(static_cast<size_t>(moves), 0.3);
  c.h_max = 0.01;
  c.r_du = 0.05;
  // Bounded by evaluations only: the tests compare runs bitwise, and a solve a loaded machine cut
  // short at a wall-clock budget (0.05 s until 12-21) made them differ (first_diff 5, not 9).
  c.max_time = 10.0;
  c.max_eval = 60;
  return c;
}
}  // namespace

TEST_CASE("NMPC gradient is exact against central differences", "[nmpc]") {
  for (int moves : {1, 3, 8}) {
    Limits lim;
    lim.slew = 2.0;
    lim.torque_max = 1500;  // active: exercises the torque penalty's gradient
    NmpcConfig cfg = small_cfg(moves);
    cfg.q_wave = 1e-5;  // the downward-wave term, active from the start (no wave pause)
    cfg.z_wave = 300;
    Nmpc n(test::small_model(), EstimatorConfig{}, cfg, 0.02, lim);
    n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
    std::vector<double> p(static_cast<size_t>(moves)), g(p.size()), gd(p.size());
    for (int j = 0; j < moves; ++j) p[static_cast<size_t>(j)] = 7.0 + 0.4 * (j + 1) * (j % 2 ? -1 : 1);
    n.evaluate(p.data(), g.data());
    for (size_t j = 0; j < p.size(); ++j) {
      const double h = 1e-5;
      auto q = p;
      q[j] += h;
      const double fp = n.evaluate(q.data(), nullptr);
      q[j] -= 2 * h;
      const double fm = n.evaluate(q.data(), nullptr);
      gd[j] = (fp - fm) / (2 * h);
      INFO("moves " << moves << " j " << j << " exact " << g[j] << " fd " << gd[j]);
      CHECK(g[j] == Approx(gd[j]).epsilon(1e-5).margin(1e-8));
    }
  }
}

// After a target change the wave term is off for wave_pause: a step has to send a wave down the
// pipe. An NMPC with the term then commands exactly what one without it does, and only then not.
TEST_CASE("NMPC's wave pause: no wave term for wave_pause after a target change", "[nmpc]") {
  Limits lim;
  lim.slew = 10.0;
  NmpcConfig with = small_cfg(3);
  with.q_wave = 1e-4;
  with.z_wave = 300;
  with.wave_pause = 0.2;  // 10 periods
  NmpcConfig without = with;
  without.q_wave = 0;
  auto torque = [](int k) { return 1700.0 + 400.0 * std::sin(0.9 * k); };  // a wave at the top
  for (const double target : {9.0, 7.0}) {  // towards another speed: paused; at the speed: not
    INFO("switched on at 7 rad/s towards " << target);
    Nmpc a(test::small_model(), EstimatorConfig{}, with, 0.02, lim);
    Nmpc b(test::small_model(), EstimatorConfig{}, without, 0.02, lim);
    a.reset(Measurement{7.0, torque(0)}, 7.0, target);
    b.reset(Measurement{7.0, torque(0)}, 7.0, target);
    double ua = 7.0, ub = 7.0;
    int first_diff = -1;
    for (int k = 0; k < 20 && first_diff < 0; ++k) {
      ua = a.step(Measurement{ua, torque(k)}, 0.02 * k).setpoint;
      ub = b.step(Measurement{ub, torque(k)}, 0.02 * k).setpoint;
      if (ua != ub) first_diff = k;
    }
    if (target == 9.0) {
      CHECK(first_diff == 9);  // the tenth solve: the first after the pause
    } else {
      CHECK(first_diff >= 0);  // (the first solve starts at rest, where the term is zero)
      CHECK(first_diff < 9);
    }
  }
}

// torque_pause: q_torque is off in the same pause (the PI-driven well, where q_wave is 0). With
// it an NMPC with q_torque commands exactly what one without does for wave_pause after a target
// change, and only then not; without it the two differ from the first solves.
TEST_CASE("NMPC's torque pause: no q_torque term in the wave pause after a target change", "[nmpc]") {
  Limits lim;
  lim.slew = 10.0;
  NmpcConfig with = small_cfg(3);
  with.q_torque = 1e-4;
  with.wave_pause = 0.2;  // 10 periods
  with.torque_pause = true;
  NmpcConfig without = with;
  without.q_torque = 0;
  NmpcConfig unpaused = with;
  unpaused.torque_pause = false;
  auto torque = [](int k) { return 1700.0 + 400.0 * std::sin(0.9 * k); };
  auto first_diff = [&](const NmpcConfig& a_cfg, double target) {
    Nmpc a(test::small_model(), EstimatorConfig{}, a_cfg, 0.02, lim);
    Nmpc b(test::small_model(), EstimatorConfig{}, without, 0.02, lim);
    a.reset(Measurement{7.0, torque(0)}, 7.0, target);
    b.reset(Measurement{7.0, torque(0)}, 7.0, target);
    double ua = 7.0, ub = 7.0;
    for (int k = 0; k < 20; ++k) {
      ua = a.step(Measurement{ua, torque(k)}, 0.02 * k).setpoint;
      ub = b.step(Measurement{ub, torque(k)}, 0.02 * k).setpoint;
      if (ua != ub) return k;
    }
    return -1;
  };
  CHECK(first_diff(with, 9.0) == 9);  // towards another speed: paused, the tenth solve the first after
  const int at_speed = first_diff(with, 7.0);  // at the speed in force: no pause
  CHECK(at_speed >= 0);
  CHECK(at_speed < 9);
  const int off = first_diff(unpaused, 9.0);  // torque_pause false: the term from the start
  CHECK(off >= 0);
  CHECK(off < 9);
}

// stop_cost: once the loop has settled, the warm start is already optimal (the cost, a sum of
// squares, is ~0) and a solve ends at its first evaluation; without it SLSQP spent tens of
// evaluations on line searches in rounding noise, for the same setpoint.
TEST_CASE("NMPC: a settled solve stops at its first evaluation (stop_cost)", "[nmpc]") {
  NmpcConfig with = small_cfg(3);
  NmpcConfig without = with;
  without.stop_cost = 0;  // off: the cost is never below 0
  Nmpc a(test::small_model(), EstimatorConfig{}, with, 0.02, Limits{});
  Nmpc b(test::small_model(), EstimatorConfig{}, without, 0.02, Limits{});
  const Measurement m{7.0, 1700.0};  // steady at the target, constant torque
  a.reset(m, 7.0, 7.0);
  b.reset(m, 7.0, 7.0);
  int settled_a = 0, more_b = 0;
  double max_diff = 0;
  for (int k = 0; k < 1000; ++k) {  // 20 s: the estimator's disturbance and bias settle
    const double ua = a.step(m, 0.02 * k).setpoint, ub = b.step(m, 0.02 * k).setpoint;
    if (k < 900) continue;
    max_diff = std::max(max_diff, std::abs(ua - ub));
    if (a.last_solve().evaluations == 1 && a.last_solve().cost < with.stop_cost) ++settled_a;
    if (b.last_solve().evaluations > 1) ++more_b;
  }
  INFO("last solve: with stop_cost " << a.last_solve().evaluations << " evaluations, cost "
       << a.last_solve().cost << "; without " << b.last_solve().evaluations << ", cost "
       << b.last_solve().cost);
  CHECK(settled_a == 100);
  CHECK(more_b == 100);         // what it saves
  CHECK(max_diff < 1e-6);       // and the setpoints agree far below the bus's 1e-3 rad/s
}

// wave_steady: the pause applies only when the string ran steady before the change. Tracked
// through a stuck bit (the surface torque winding up as if the bit stood still), the estimate
// leaves the band, so a switch-on towards another speed keeps the wave term; a cold switch-on
// (the estimator starts at rest at the speed in force) pauses as before.
TEST_CASE("NMPC's wave pause only after steady running (wave_steady)", "[nmpc]") {
  Limits lim;
  lim.slew = 10.0;
  NmpcConfig with = small_cfg(3);
  with.q_wave = 1e-4;
  with.z_wave = 300;
  with.wave_pause = 0.2;  // 10 periods
  with.wave_steady = 1.0;
  NmpcConfig without = with;
  without.q_wave = 0;
  auto torque = [](int k) { return 1700.0 + 400.0 * std::sin(0.9 * k); };
  for (const bool stuck : {true, false}) {
    INFO((stuck ? "tracked through a stuck bit" : "cold switch-on"));
    Nmpc a(test::small_model(), EstimatorConfig{}, with, 0.02, lim);
    Nmpc b(test::small_model(), EstimatorConfig{}, without, 0.02, lim);
    double off_band = 0;
    if (stuck) {
      for (int k = 0; k < 40; ++k) {  // 0.8 s: torque rising at k_eff * 7 rad/s
        const Measurement m{7.0, 1700.0 + 889.0 * 7.0 * 0.02 * k};
        a.track(m, 7.0, 0.02 * k);
        b.track(m, 7.0, 0.02 * k);
        off_band = std::max(off_band, std::abs(a.bit_estimate().speed - 7.0));
      }
      REQUIRE(off_band > with.band * 7.0);  // the precondition: the estimate left the band
    }
    a.reset(Measurement{7.0, torque(0)}, 7.0, 9.0);
    b.reset(Measurement{7.0, torque(0)}, 7.0, 9.0);
    double ua = 7.0, ub = 7.0;
    int first_diff = -1;
    for (int k = 0; k < 20 && first_diff < 0; ++k) {
      ua = a.step(Measurement{ua, torque(k)}, 0.02 * k).setpoint;
      ub = b.step(Measurement{ub, torque(k)}, 0.02 * k).setpoint;
      if (ua != ub) first_diff = k;
    }
    if (stuck) {
      CHECK(first_diff >= 0);
      CHECK(first_diff < 9);  // no pause
    } else {
      CHECK(first_diff == 9);  // paused
    }
  }
}

TEST_CASE("NMPC commands respect bounds and slew against the setpoint in force", "[nmpc]") {
  Limits lim;
  lim.slew = 1.0;
  lim.omega_max = 8.0;
  Nmpc n(test::small_model(), EstimatorConfig{}, small_cfg(3), 0.02, lim);
  n.reset(Measurement{7.0, 1700.0}, 7.0, 15.0);  // target above omega_max: bound active
  double prev = 7.0;
  for (int k = 0; k < 200; ++k) {
    const Command c = n.step(Measurement{prev, 1700.0}, 0.02 * k);
    REQUIRE(c.setpoint <= lim.omega_max + 1e-12);
    REQUIRE(c.setpoint >= 0.0);
    REQUIRE(std::abs(c.setpoint - prev) <= lim.slew * 0.02 + 1e-12);
    REQUIRE(n.feasible(n.warm_start().data(), 1e-12));
    prev = c.setpoint;
  }
  CHECK(prev == Approx(8.0).margin(1e-6));  // it went to the bound, not past it
}

TEST_CASE("NMPC's plan for the watchdog: its own input through the knots, period by period", "[nmpc]") {
  Limits lim;
  lim.slew = 10.0;
  lim.omega_max = 25.0;
  for (const double block : {0.3, 0.02}) {  // the thesis-style grid, and one move per period
    INFO("blocks of " << block << " s");
    NmpcConfig cfg = small_cfg(3);
    cfg.blocks.assign(3, block);
    Nmpc n(test::small_model(), EstimatorConfig{}, cfg, 0.02, lim);
    double none[1];
    CHECK(n.planned(none, 1) == 0);  // no plan before the first step
    n.reset(Measurement{7.0, 1700.0}, 7.0, 10.0);
    const Command c0 = n.step(Measurement{7.0, 1700.0}, 0.0);
    const Command c = n.step(Measurement{7.0, 1700.0}, 0.02);  // the setpoint in force: c0
    double u[60];
    REQUIRE(n.planned(u, 60) == 60);
    CHECK(u[0] == c.setpoint);
    const Eigen::VectorXd& p = n.plan();
    const int per_block = static_cast<int>(std::lround(block / 0.02));
    for (int j = 0; j < 3; ++j) CHECK(u[(j + 1) * per_block - 1] == Approx(p(j)).margin(1e-9));
    // The first block's ramp starts from the setpoint in force when the solve began (c0).
    for (int k = 1; k < per_block; ++k)
      CHECK(u[k] == Approx(c0.setpoint + (k + 1) * (c.setpoint - c0.setpoint)).margin(1e-9));
    CHECK(u[59] == Approx(p(2)).margin(1e-9));  // held after the last knot
    if (per_block > 6) {  // linear between knots: 6 periods into block 1
      const int k = per_block + 5;
      CHECK(u[k] == Approx(p(0) + (p(1) - p(0)) * (6 * 0.02 / block)).margin(1e-9));
    }
    for (int k = 1; k < 60; ++k) CHECK(std::abs(u[k] - u[k - 1]) <= lim.slew * 0.02 + 1e-9);
  }
}

TEST_CASE("NMPC starts from the setpoints the drive got, not its own commands (applied)", "[nmpc]") {
  Limits lim;
  lim.slew = 10.0;  // 0.2 rad/s a period
  lim.omega_max = 25.0;
  for (const bool sync : {false, true}) {
    Nmpc n(test::small_model(), EstimatorConfig{}, small_cfg(3), 0.02, lim);
    n.reset(Measurement{7.0, 1700.0}, 7.0, 15.0);  // far below the target: every move at the slew
    const Command c1 = n.step(Measurement{7.0, 1700.0}, 0.0);
    REQUIRE(c1.setpoint == Approx(7.2).margin(1e-9));
    // A watchdog then sent one more period of the plan (7.4) instead of a new answer.
    const double applied = 7.4;
    const Measurement m{7.2, 1700.0};
    const Command c2 = sync ? n.step(m, 0.04, AppliedSetpoints{c1.setpoint, applied}) : n.step(m, 0.04);
    INFO("sync " << sync);
    // Synced: the next move goes on from 7.4 at the slew; unsynced, it restarts from 7.2 and the
    // guard downstream would see a step back.
    if (sync) CHECK(c2.setpoint == Approx(applied + 0.2).margin(1e-9));
    else CHECK(c2.setpoint == Approx(c1.setpoint + 0.2).margin(1e-9));
  }
}

// The loop delay (nmpc.hpp, docs/controllers.md "Loop delay"): configured and measured parts
// add up; with a delay the estimate is carried through the setpoints in flight, so the plan
// differs from the undelayed one once those differ from the one in force.
TEST_CASE("NMPC's loop delay: configured plus measured, predicted through the setpoints in flight",
          "[nmpc][delay]") {
  Limits lim;
  lim.slew = 10.0;
  lim.omega_max = 25.0;
  auto run = [&](double configured, double measured) {
    NmpcConfig cfg = small_cfg(3);
    cfg.delay = configured;
    Nmpc n(test::small_model(), EstimatorConfig{}, cfg, 0.02, lim);
    n.reset(Measurement{7.0, 1700.0}, 7.0, 12.0);  // a target step: the setpoints ramp
    std::vector<double> u;
    for (int i = 0; i < 15; ++i) {
      Measurement m{7.0 + 0.05 * i, 1700.0 + 10.0 * i};
      m.measured_delay = measured;
      u.push_back(n.step(m, 0.02 * i).setpoint);
    }
    return u;
  };
  const auto none = run(0.0, 0.0), cfg40 = run(0.04, 0.0), split = run(0.025, 0.015);
  for (std::size_t i = 0; i < none.size(); ++i) CHECK(split[i] == Approx(cfg40[i]).margin(1e-12));
  double diff = 0;
  for (std::size_t i = 0; i < none.size(); ++i) diff = std::max(diff, std::abs(cfg40[i] - none[i]));
  INFO("largest difference of the 40 ms plan's commands from the undelayed one " << diff);
  CHECK(diff > 1e-6);
  // A measured part beyond kMaxAge is clamped, not taken (the history holds delay + kMaxAge).
  const auto huge = run(0.04, 5.0), capped = run(0.04, NmpcProblem::kMaxAge);
  for (std::size_t i = 0; i < huge.size(); ++i) CHECK(huge[i] == Approx(capped[i]).margin(1e-12));
}

TEST_CASE("NMPC's loop delay is refused outside [0, 1] s, naming it", "[nmpc][delay]") {
  NmpcConfig cfg = small_cfg(3);
  cfg.delay = -0.01;
  CHECK_THROWS_WITH(Nmpc(test::small_model(), EstimatorConfig{}, cfg, 0.02, Limits{}),
                    Catch::Contains("delay"));
}

TEST_CASE("NMPC: its own commands applied are step(m, t); nothing applied before a start", "[nmpc]") {
  Limits lim;
  lim.slew = 10.0;
  NmpcConfig cfg = small_cfg(3);
  Nmpc a(test::small_model(), EstimatorConfig{}, cfg, 0.02, lim);
  Nmpc b(test::small_model(), EstimatorConfig{}, cfg, 0.02, lim);
  a.set_target(9.0);
  b.set_target(9.0);
  // Never reset: the first step starts from the measurement and ignores what it is given.
  const Command a0 = a.step(Measurement{7.0, 1700.0}, 0.0);
  const Command b0 = b.step(Measurement{7.0, 1700.0}, 0.0, AppliedSetpoints{3.0, 4.0});
  CHECK(a0.setpoint == b0.setpoint);
  CHECK(a0.flags == b0.flags);
  double cur = a0.setpoint;
  for (int k = 1; k < 30; ++k) {
    const Measurement m{cur, 1700.0};
    const Command ca = a.step(m, 0.02 * k);
    const Command cb = b.step(m, 0.02 * k, AppliedSetpoints{b.state().plan_start, b.state().command});
    REQUIRE(ca.setpoint == cb.setpoint);
    REQUIRE(a.last_solve().evaluations == b.last_solve().evaluations);
    cur = ca.setpoint;
  }
}

namespace {
// Runs e from a start at 7 rad/s for 60 s against the truth: the same model at 9 rad/s with a
// 100 N m bit-torque offset.
void converge_on_offset(const model::ReducedModel& m, Ekf& e) {
  Eigen::VectorXd xt = m.x_op;
  REQUIRE(steady_state(m, 9.0, 100.0, xt));
  e.reset(7.0, 1700.0);
  const double torque = m.c_torque.dot(xt) + m.d_torque + m.e_torque * 9.0;
  for (int k = 0; k < 3000; ++k) e.update(9.0, 9.0, Measurement{9.0, torque});
}
}  // namespace

TEST_CASE("EKF converges to the model's steady state and tracks the bit", "[estimator]") {
  const auto m = test::small_model();
  Ekf e(m, EstimatorConfig{}, 0.02);
  converge_on_offset(m, e);
  CHECK(e.disturbance() == Approx(100.0).margin(5.0));
  CHECK(e.bit_speed() == Approx(9.0).margin(0.02));
  CHECK(e.bit_speed_variance() >= 0.0);
}

// forward_only (estimator.hpp): a torque well above the model's at a slow speed drives the
// estimated bit backwards without it; with it every friction channel's speed stays >= 0, and the
// projection allocates nothing.
namespace {
double slowest_channel(const model::ReducedModel& m, const EstimatorConfig& c, bool& finite) {
  Ekf e(m, c, 0.02);
  e.reset(1.0, e.predicted_torque(1.0));
  double slowest = INFINITY;
  finite = true;
  for (int k = 0; k < 100; ++k) {
    e.update(1.0, 1.0, Measurement{1.0, e.predicted_torque(1.0) + 4000.0});
    for (const auto& ch : m.channels) slowest = std::min(slowest, model::channel_speed(ch, e.x(), 1.0));
    finite = finite && e.x().allFinite() && std::isfinite(e.disturbance());
  }
  return slowest;
}
}  // namespace

TEST_CASE("EKF's forward_only keeps the friction channels from running backwards", "[estimator]") {
  const auto m = test::small_model();
  REQUIRE(!m.channels.empty());
  EstimatorConfig off, on;
  off.forward_only = false;
  bool finite_off = false, finite_on = false;
  CHECK(slowest_channel(m, off, finite_off) < -0.1);  // the precondition: it runs backwards
  CHECK(slowest_channel(m, on, finite_on) >= -1e-9);
  CHECK(finite_on);
}

// The ramp load state (q_disturbance_rate, estimator.hpp). Off: the plain random walk, its
// covariance one row larger than x, no rate. On: a load that ramps in (quasi-statically here: the
// truth is the model's steady state for the load at each period) is tracked with less lag, as
// the integrated random walk has no steady lag on a ramp, and a constant offset still converges.
// A rate that decays (tau_disturbance_rate) leaves some lag.
namespace {
double ramp_lag(const model::ReducedModel& m, const EstimatorConfig& c, double& rate) {
  Ekf e(m, c, 0.02);
  Eigen::VectorXd xt = m.x_op;
  REQUIRE(steady_state(m, 9.0, 0.0, xt));
  const double t0 = m.c_torque.dot(xt) + m.d_torque + m.e_torque * 9.0;
  e.reset(9.0, t0);
  for (int k = 0; k < 200; ++k) e.update(9.0, 9.0, Measurement{9.0, t0});
  double load = 0;
  for (int k = 0; k < 150; ++k) {  // 3 s at 100 N m/s
    load += 100.0 * 0.02;
    REQUIRE(steady_state(m, 9.0, load, xt));
    const double torque = m.c_torque.dot(xt) + m.d_torque + m.e_torque * 9.0;
    e.update(9.0, 9.0, Measurement{9.0, torque});
  }
  rate = e.disturbance_rate();
  return load - e.disturbance();
}
}  // namespace

TEST_CASE("EKF's ramp load state: off unchanged, on tracks a ramp load with less lag",
          "[estimator]") {
  const auto m = test::small_model();
  EstimatorConfig off;
  off.q_disturbance = 1e6;
  EstimatorConfig on = off;
  on.q_disturbance_rate = 1e7;
  {
    Ekf e(m, off, 0.02);
    CHECK(e.covariance().rows() == m.order() + 1);
    Ekf f(m, on, 0.02);
    CHECK(f.covariance().rows() == m.order() + 2);
  }
  double rate_off = 0, rate_on = 0;
  const double lag_off = ramp_lag(m, off, rate_off), lag_on = ramp_lag(m, on, rate_on);
  CHECK(rate_off == 0.0);
  CHECK(rate_on == Approx(100.0).margin(20.0));
  CHECK(lag_off > 0.0);
  CHECK(std::abs(lag_on) < 0.5 * lag_off);
  // A decaying rate (tau_disturbance_rate) sits between: less lag than none, more than a held one.
  EstimatorConfig leaky = on;
  leaky.tau_disturbance_rate = 1.5;
  double rate_leaky = 0;
  const double lag_leaky = ramp_lag(m, leaky, rate_leaky);
  CHECK(lag_leaky < lag_off);
  CHECK(lag_leaky > std::abs(lag_on));
  CHECK(rate_leaky > 0.0);
  CHECK(rate_leaky < rate_on);
  // A constant offset converges with the ramp state as without it.
  Ekf f(m, on, 0.02);
  converge_on_offset(m, f);
  CHECK(f.disturbance() == Approx(100.0).margin(5.0));
  CHECK(f.disturbance_rate() == Approx(0.0).margin(1.0));
  CHECK(f.bit_speed() == Approx(9.0).margin(0.02));
}

TEST_CASE("baselines: bumpless start and steady state", "[baselines]") {
  Limits lim;
  lim.slew = 10;
  SoftSpeedConfig sc;
  sc.impedance = 339;
  SoftSpeed s(0.02, lim, sc);
  s.reset(Measurement{7, 2000}, 7, 7);
  ImpedanceConfig ic;
  ic.impedance = 339;
  ic.tau_lp = 0.04;
  Impedance z(0.02, lim, ic);
  z.reset(Measurement{7, 2000}, 7, 7);
  for (int k = 0; k < 100; ++k) {
    CHECK(s.step(Measurement{7, 2000}, 0.02 * k).setpoint == Approx(7.0).margin(1e-9));
    CHECK(z.step(Measurement{7, 2000}, 0.02 * k).setpoint == Approx(7.0).margin(1e-9));
  }
  // SoftSpeed's tuning: kp = a Z and ki = ws^2 (J - Jc).
  CHECK(s.kp() == Approx(339.0));
  CHECK(s.ki() == Approx(std::pow(2 * M_PI / 1.8, 2) * 2900.0));
  // Impedance: a torque rise lowers the setpoint by alpha * dT / Z (at most the slew).
  const double u = z.step(Measurement{7, 2100}, 2.0).setpoint;
  CHECK(u < 7.0);
  CHECK(u >= 7.0 - 10 * 0.02 - 1e-12);
}

TEST_CASE("period estimator follows the torque oscillation", "[baselines]") {
  PeriodEstimator p(1.5, 0.5, 5.0, 10.0);
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.01 * k;
    p.update(500 * std::sin(2 * M_PI * t / 1.8), t);
  }
  CHECK(p.period() == Approx(1.8).margin(0.02));
}

TEST_CASE("controllers evaluate du, e_bit and g_torque exactly as model::", "[nmpc][estimator]") {
  const auto m = test::residualized_small_model();
  const int r = m.order();
  // Predictor: xdot is model::rhs (plus E0 d).
  Predictor pr(m, 0);
  Eigen::VectorXd x = m.x_op, xd(r), xr(r);
  x(0) += 0.3;
  x(r - 1) -= 0.02;
  for (double u : {0.0, 3.0, 7.0, 10.0}) {
    pr.f(x, u, 0.0, xd);
    model::rhs(m, x, u, xr);
    CHECK((xd - xr).norm() <= 1e-12 * (1.0 + xr.norm()));
  }
  // Steady state: model::rhs vanishes there.
  Eigen::VectorXd xs = m.x_op;
  REQUIRE(steady_state(m, 9.0, 0.0, xs));
  model::rhs(m, xs, 9.0, xr);
  CHECK(xr.norm() <= 1e-8);
  // SteadyTorque (the NMPC's torque reference): the surface torque at steady_state's state,
  // with and without a disturbance, across targets and back (warm starts from the last one).
  {
    SteadyTorque st(m);
    for (double u : {9.0, 12.0, 5.0, 9.0}) {
      for (double d : {0.0, 100.0}) {
        Eigen::VectorXd xe = m.x_op;
        REQUIRE(steady_state(m, u, d, xe));
        double T = 0;
        CHECK(st.torque(u, d, T));
        CHECK(T == Approx(model::surface_torque(m, xe, u)).epsilon(1e-8));
      }
    }
  }
  // EKF outputs: model::surface_torque and model::bit_speed at the last input.
  Ekf e(m, EstimatorConfig{}, 0.02);
  e.reset(9.0, model::surface_torque(m, xs, 9.0));
  for (int k = 0; k < 50; ++k) e.update(9.0, 10.0, Measurement{10.0, 1800.0});
  CHECK(e.last_input() == 10.0);
  CHECK(e.predicted_torque(10.0) == Approx(model::surface_torque(m, e.x(), 10.0)).epsilon(1e-14));
  CHECK(e.bit_speed() - e.bias() == Approx(model::bit_speed(m, e.x(), 10.0)).epsilon(1e-14));
  // The terms are not negligible here (else the checks above prove nothing).
  CHECK(std::abs(model::bit_speed(m, e.x(), 10.0) - model::bit_speed(m, e.x())) > 0.5);
  // EKF on the same model converges to its steady state (H includes g_torque's slope).
  {
    Ekf f(m, EstimatorConfig{}, 0.02);
    Eigen::VectorXd xt = m.x_op;
    REQUIRE(steady_state(m, 9.0, 100.0, xt));
    f.reset(7.0, 1700.0);
    const double torque = model::surface_torque(m, xt, 9.0);
    for (int k = 0; k < 3000; ++k) f.update(9.0, 9.0, Measurement{9.0, torque});
    CHECK(f.disturbance() == Approx(100.0).margin(5.0));
    CHECK(f.bit_speed() == Approx(9.0).margin(0.02));
  }
  // NMPC cost: with only the tracking term it is the mean of (model::bit_speed + b - r)^2 over
  // the prediction, reproduced here step by step.
  NmpcConfig c = small_cfg(1);
  c.r_du = 0;
  c.rho_band = 0;
  c.rho_torque = 0;
  Nmpc n(m, EstimatorConfig{}, c, 0.02, Limits{});
  n.reset(Measurement{9.0, model::surface_torque(m, xs, 9.0)}, 9.0, 10.0);
  const double p = 9.5;
  const double J = n.evaluate(&p, nullptr);
  const double hb = std::min(c.h_max, 1.0 / spectral_radius(m));
  const int k = static_cast<int>(std::ceil(0.3 / hb - 1e-9));
  const double h = 0.3 / k;
  Predictor pp(m, 0);
  Eigen::VectorXd xp = n.estimator().x();
  double Jr = 0;
  for (int i = 0; i < k; ++i) {
    InputPoint u[3];
    for (int q = 0; q < 3; ++q) u[q].u = 9.0 + (i + 0.5 * q) / k * (p - 9.0);
    pp.step(xp, nullptr, h, n.estimator().disturbance(), u);
    const double w = model::bit_speed(m, xp, u[2].u) + n.estimator().bias() - 10.0;
    Jr += h * w * w;
  }
  CHECK(J == Approx(Jr / 0.3).epsilon(1e-12));
}

TEST_CASE("NMPC gradient is exact with du, e_bit and g_torque", "[nmpc]") {
  for (int moves : {1, 3, 8}) {
    Limits lim;
    lim.slew = 2.0;
    lim.torque_max = 1500;  // active: exercises the torque penalty's gradient (g_torque term)
    NmpcConfig cfg = small_cfg(moves);
    cfg.q_torque = 1e-5;    // and the wave term's
    Nmpc n(test::residualized_small_model(), EstimatorConfig{}, cfg, 0.02, lim);
    n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
    std::vector<double> p(static_cast<size_t>(moves)), g(p.size());
    for (int j = 0; j < moves; ++j) p[static_cast<size_t>(j)] = 7.0 + 0.4 * (j + 1) * (j % 2 ? -1 : 1);
    n.evaluate(p.data(), g.data());
    for (size_t j = 0; j < p.size(); ++j) {
      const double h = 1e-5;
      auto q = p;
      q[j] += h;
      const double fp = n.evaluate(q.data(), nullptr);
      q[j] -= 2 * h;
      const double fm = n.evaluate(q.data(), nullptr);
      const double gd = (fp - fm) / (2 * h);
      INFO("moves " << moves << " j " << j << " exact " << g[j] << " fd " << gd);
      CHECK(g[j] == Approx(gd).epsilon(1e-5).margin(1e-8));
    }
  }
}

TEST_CASE("[nmpc] integrator: auto by default, rk4, etdrk4 or rosenbrock on request, anything "
          "else named", "[nmpc][config]") {
  using stickslip::ConfigDoc;
  const auto dflt = load_controller_settings(ConfigDoc::parse("[nmpc]\nq = 1.0\n", "c.toml").root());
  CHECK(dflt.nmpc.integrator == Integrator::kAuto);
  CHECK(dflt.linear_mpc.integrator == Integrator::kAuto);
  for (const auto& [name, want] : {std::pair{"auto", Integrator::kAuto}, {"rk4", Integrator::kRk4},
                                   {"etdrk4", Integrator::kExpRk4},
                                   {"rosenbrock", Integrator::kRosenbrock}}) {
    const std::string text = std::string("[nmpc]\nintegrator = \"") + name + "\"\n";
    CHECK(load_controller_settings(ConfigDoc::parse(text, "c.toml").root()).nmpc.integrator == want);
  }
  CHECK_THROWS_WITH(
      load_controller_settings(ConfigDoc::parse("[nmpc]\nintegrator = \"euler\"\n", "c.toml").root()),
      Catch::Contains("integrator") && Catch::Contains("euler") && Catch::Contains("etdrk4"));
}

TEST_CASE("[nmpc] integrator auto: RK4 while its bound 1/rho allows h_max, else the exponential "
          "RK4 at h_max", "[nmpc][config]") {
  const model::ReducedModel m = test::small_model();
  const double h_rk4 = 1.0 / spectral_radius(m);
  const auto problem_with = [&](Integrator integ, double h_max) {
    NmpcConfig c = small_cfg(3);
    c.integrator = integ;
    c.h_max = h_max;
    return NmpcProblem(m, c, 0.02, Limits{});
  };
  const auto max_step = [](const NmpcProblem& pb) {
    return *std::max_element(pb.shooting.h.begin(), pb.shooting.h.end());
  };
  {  // RK4's bound is not binding: RK4 at h_max, as "rk4" gives it
    const NmpcProblem a = problem_with(Integrator::kAuto, 0.5 * h_rk4);
    const NmpcProblem r = problem_with(Integrator::kRk4, 0.5 * h_rk4);
    CHECK(a.shooting.integrator == Integrator::kRk4);
    CHECK(a.shooting.steps == r.shooting.steps);
    CHECK(a.shooting.h == r.shooting.h);
    CHECK(max_step(a) <= 0.5 * h_rk4 * (1 + 1e-12));
  }
  {  // it would be: the exponential RK4 at h_max; "rk4" keeps its own bound
    const NmpcProblem a = problem_with(Integrator::kAuto, 4 * h_rk4);
    CHECK(a.shooting.integrator == Integrator::kExpRk4);
    CHECK(max_step(a) <= 4 * h_rk4 * (1 + 1e-12));
    CHECK(max_step(a) > h_rk4);
    const NmpcProblem r = problem_with(Integrator::kRk4, 4 * h_rk4);
    CHECK(r.shooting.integrator == Integrator::kRk4);
    CHECK(max_step(r) <= h_rk4 * (1 + 1e-12));
  }
}

// The linear MPC's prediction (linear_mpc.hpp): the tangent of the reduced model at its steady
// state for u_lin, in the same coordinates. Near that state it agrees with the model to second
// order, away from it not (the friction law is nonlinear), and its disturbance enters along E0.
TEST_CASE("linear MPC's tangent model: first order at its steady state, E0 for d", "[linear-mpc]") {
  const auto m = test::residualized_small_model();
  const double u_lin = 7.0;
  const model::ReducedModel t = tangent_model(m, u_lin);
  REQUIRE(t.order() == m.order());
  CHECK(t.channels.empty());
  CHECK(disturbance_direction(t).isApprox(m.channels[0].E));
  Eigen::VectorXd f(m.order()), ft(m.order());
  model::rhs(t, t.x_op, u_lin, ft);
  CHECK(ft.norm() < 1e-8 * (1 + m.f0.norm()));  // the tangent passes through the steady state
  CHECK(model::surface_torque(t, t.x_op, u_lin) == Approx(model::surface_torque(m, t.x_op, u_lin)));
  CHECK(model::bit_speed(t, t.x_op, u_lin) == Approx(model::bit_speed(m, t.x_op, u_lin)));
  // errors shrink quadratically with the distance from the steady state
  Eigen::VectorXd dir = Eigen::VectorXd::LinSpaced(m.order(), 1.0, -1.0);
  dir /= dir.norm();
  double err[2];
  for (int k = 0; k < 2; ++k) {
    const double eps = k == 0 ? 1e-2 : 1e-3;
    const Eigen::VectorXd x = t.x_op + eps * dir;
    model::rhs(m, x, u_lin + eps, f);
    model::rhs(t, x, u_lin + eps, ft);
    err[k] = (f - ft).norm();
  }
  INFO("tangent error at 1e-2: " << err[0] << ", at 1e-3: " << err[1]);
  CHECK(err[1] < err[0] / 50);  // second order: 100x for 10x closer
  CHECK_THROWS_WITH(tangent_model(m, -1.0), Catch::Contains("linearize_at"));
}

TEST_CASE("[linear_mpc] prediction and linearize_at read; a bad prediction named",
          "[linear-mpc][config]") {
  using stickslip::ConfigDoc;
  const auto d = load_controller_settings(ConfigDoc::parse("[linear_mpc]\nq = 1.0\n", "c.toml").root());
  CHECK(d.linear.prediction == LinearPrediction::kTangent);
  CHECK(d.linear.linearize_at == 0);
  const auto c = load_controller_settings(ConfigDoc::parse(
      "[linear_mpc]\nprediction = \"commissioned\"\nlinearize_at = 8.5\n", "c.toml").root());
  CHECK(c.linear.prediction == LinearPrediction::kCommissioned);
  CHECK(c.linear.linearize_at == 8.5);
  CHECK_THROWS_WITH(load_controller_settings(
                        ConfigDoc::parse("[linear_mpc]\nprediction = \"affine\"\n", "c.toml").root()),
                    Catch::Contains("prediction") && Catch::Contains("affine"));
}

// [nmpc] max_steps bounds a solve's work in prediction steps: max_eval where the grid's steps fit,
// fewer on a grid with more steps (at least one), max_eval alone at 0 (nmpc_problem.cpp).
TEST_CASE("[nmpc] max_steps: fewer evaluations on a grid with more steps, never more than max_eval",
          "[nmpc][config]") {
  NmpcConfig c = small_cfg(3);
  c.max_eval = 40;
  const auto problem = [&](const NmpcConfig& k) {
    return NmpcProblem(test::small_model(), k, 0.02, Limits{});
  };
  const long steps = problem(c).shooting.total_steps();
  REQUIRE(steps >= 10);
  const auto budget = [&](long max_steps) {
    NmpcConfig k = c;
    k.max_steps = static_cast<int>(max_steps);
    return problem(k).max_eval;
  };
  CHECK(budget(0) == 40);
  CHECK(budget(40 * steps) == 40);
  CHECK(budget(1000 * steps) == 40);
  CHECK(budget(21 * steps + steps - 1) == 21);
  CHECK(budget(steps - 1) == 1);
  CHECK_THROWS_WITH(budget(-1), Catch::Contains("max_steps"));
  CHECK_THROWS_WITH(load_controller_settings(
                        ConfigDoc::parse("[nmpc]\nmax_steps = -5\n", "c.toml").root()),
                    Catch::Contains("max_steps"));

  // The shipped settings: max_eval on their own grid, 21 on the thesis grid (3 x 1.5 s).
  const std::string src = STICKSLIP_SOURCE_DIR;
  const ConfigDoc well = ConfigDoc::load(src + "/config/thesis-1200m.toml");
  ControllerSettings shipped = load_well_settings(src + "/config/controllers.toml",
                                                  plant::load_checked_well(well.root()).figures)
                                   .settings;
  CHECK(problem(shipped.nmpc).max_eval == shipped.nmpc.max_eval);
  shipped.nmpc.blocks = {1.5, 1.5, 1.5};
  CHECK(problem(shipped.nmpc).max_eval == 21);
}

// The budget is what SLSQP gets: a step from 7 to 10 rad/s needs more than 5 evaluations a
// solve, and with a budget of 5 no warm solve takes more (the first, cold, at most twice that).
TEST_CASE("NMPC: no solve takes more evaluations than the max_steps budget", "[nmpc]") {
  const auto most = [](int max_steps, int& first) {
    NmpcConfig c = small_cfg(3);
    c.max_steps = max_steps;
    Nmpc n(test::small_model(), EstimatorConfig{}, c, 0.02, Limits{});
    const Measurement m{7.0, 1700.0};
    n.reset(m, 7.0, 7.0);
    n.set_target(10.0);
    int warm = 0;
    for (int k = 0; k < 50; ++k) {
      n.step(m, 0.02 * k);
      if (k == 0) first = n.last_solve().evaluations;
      else warm = std::max(warm, n.last_solve().evaluations);
    }
    return warm;
  };
  NmpcConfig c = small_cfg(3);
  const long steps = NmpcProblem(test::small_model(), c, 0.02, Limits{}).shooting.total_steps();
  int first_off = 0, first_on = 0;
  const int off = most(0, first_off);
  const int on = most(static_cast<int>(5 * steps), first_on);
  INFO("evaluations: budget off " << first_off << " then up to " << off << "; budget 5 " << first_on
                                  << " then up to " << on);
  REQUIRE(off > 5);  // the problem needs more: the budget is what stops it
  CHECK(on == 5);
  CHECK(first_on <= 10);
  // A budget of one evaluation: the cold first solve (which needs more than 2) gets twice that.
  int first_one = 0;
  const int one = most(static_cast<int>(steps), first_one);
  REQUIRE(first_off > 2);
  CHECK(first_one == 2);
  CHECK(one == 1);
}

// SLSQP's objective (nmpc_objective): the adjoint is skipped only at a new point that costs
// more than the iterate (a line search's first trial that SLSQP must reject); a point that
// costs less, and a point asked for again (the one a search accepted), get the gradient.
TEST_CASE("nmpc_objective skips the gradient only where SLSQP cannot use it", "[nmpc]") {
  const NmpcProblem pb(test::small_model(), small_cfg(3), 0.02, Limits{});
  NmpcWorkspace ws(pb);
  NmpcState st(pb, EstimatorConfig{});
  Measurement meas;
  meas.top_drive_speed = 7;
  nmpc_reset(pb, st, meas, 7, 7);
  ws.deadline_ns = std::numeric_limits<int64_t>::max();
  const double target = 10, in_force = 7;
  const auto gradient = [&](std::vector<double> p) {  // by nmpc_evaluate, from scratch
    std::vector<double> g(p.size());
    NmpcWorkspace ws1(pb);
    NmpcState st1(pb, EstimatorConfig{});
    nmpc_reset(pb, st1, meas, 7, 7);
    ws1.deadline_ns = ws.deadline_ns;
    nmpc_evaluate(pb, ws1, st1, target, in_force, p.data(), g.data());
    return g;
  };
  std::vector<double> g(3);
  const std::vector<double> start{7, 7, 7}, better{8, 9, 10}, worse{2, 2, 2};
  const int ev0 = st.stats.evaluations;
  const double J0 = nmpc_objective(pb, ws, st, target, in_force, start.data(), g.data());
  CHECK(g == gradient(start));  // the first point: no iterate yet
  const double J1 = nmpc_objective(pb, ws, st, target, in_force, better.data(), g.data());
  REQUIRE(J1 < J0);
  CHECK(g == gradient(better));
  const double J2 = nmpc_objective(pb, ws, st, target, in_force, worse.data(), g.data());
  REQUIRE(J2 > J1);
  CHECK(g == std::vector<double>(3, 0.0));  // rejected for certain: no adjoint
  CHECK(nmpc_objective(pb, ws, st, target, in_force, worse.data(), g.data()) == J2);
  CHECK(g == gradient(worse));  // asked again at the same point: the gradient
  CHECK(st.stats.evaluations - ev0 == 4);  // each call one evaluation
}
