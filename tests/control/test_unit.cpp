// NMPC internals: exact gradients, feasible warm starts, constraint checks; estimator
// convergence; baseline laws.
#include <catch2/catch.hpp>
#include <cmath>

#include "small_model.hpp"
#include "stickslip/control/baselines.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/nmpc.hpp"

using namespace stickslip;
using namespace stickslip::control;

namespace {
NmpcConfig small_cfg(int moves) {
  NmpcConfig c;
  c.blocks.assign(static_cast<size_t>(moves), 0.3);
  c.h_max = 0.01;
  c.r_du = 0.05;
  c.max_time = 0.05;
  c.max_eval = 60;
  return c;
}
}  // namespace

TEST_CASE("NMPC gradient is exact against central differences", "[nmpc]") {
  for (int moves : {1, 3, 8}) {
    Limits lim;
    lim.slew = 2.0;
    lim.torque_max = 1500;  // active: exercises the torque penalty's gradient
    Nmpc n(test::small_model(), EstimatorConfig{}, small_cfg(moves), 0.02, lim);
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

TEST_CASE("EKF converges to the model's steady state and tracks the bit", "[estimator]") {
  const auto m = test::small_model();
  Ekf e(m, EstimatorConfig{}, 0.02);
  // Truth: the same model at 9 rad/s with a 100 N m bit-torque offset.
  Eigen::VectorXd xt = m.x_op;
  REQUIRE(steady_state(m, 9.0, 100.0, xt));
  e.reset(7.0, 1700.0);
  const double torque = m.c_torque.dot(xt) + m.d_torque + m.e_torque * 9.0;
  for (int k = 0; k < 3000; ++k) e.update(9.0, 9.0, Measurement{9.0, torque});
  CHECK(e.disturbance() == Approx(100.0).margin(5.0));
  CHECK(e.bit_speed() == Approx(9.0).margin(0.02));
  CHECK(e.bit_speed_variance() >= 0.0);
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
