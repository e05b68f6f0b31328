// step() allocates nothing (counting operator new, tests/support/alloc_guard.hpp). NLopt's SLSQP
// mallocs inside nlopt_optimize; everything of ours around it is checked separately.
#include <catch2/catch.hpp>

#include "alloc_guard.hpp"
#include "small_model.hpp"
#include "stickslip/control/baselines.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/nmpc.hpp"

using namespace stickslip;
using namespace stickslip::control;
using stickslip::test::AllocGuard;

TEST_CASE("baseline steps allocate nothing", "[alloc]") {
  Limits lim;
  StiffPi a(0.02, lim);
  SoftSpeedConfig sc;
  sc.estimate_period = true;
  SoftSpeed b(0.02, lim, sc);
  Impedance c(0.02, lim, ImpedanceConfig{});
  for (Controller* k : std::initializer_list<Controller*>{&a, &b, &c}) {
    k->reset(Measurement{7, 2000}, 7, 8);
    AllocGuard g;
    for (int i = 0; i < 500; ++i) k->step(Measurement{7.0 + 0.001 * i, 2000.0 + 300 * std::sin(0.1 * i)}, 0.02 * i);
    CHECK(g.count() == 0);
  }
}

TEST_CASE("estimator update and NMPC objective allocate nothing", "[alloc]") {
  const auto m = control::test::small_model();
  Ekf e(m, EstimatorConfig{}, 0.02);
  e.reset(7.0, 1700.0);
  {
    AllocGuard g;
    for (int i = 0; i < 200; ++i) e.update(7.0, 7.1, Measurement{7.1, 1700.0 + i});
    (void)e.bit_speed_variance();
    CHECK(g.count() == 0);
  }
  NmpcConfig cfg;
  cfg.blocks = {0.3, 0.3, 0.3};
  Nmpc n(m, EstimatorConfig{}, cfg, 0.02, Limits{});
  n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
  n.step(Measurement{7.0, 1700.0}, 0.0);
  double p[3] = {7.2, 7.5, 7.8}, g3[3], plan[64];
  {
    AllocGuard g;
    for (int i = 0; i < 50; ++i) n.evaluate(p, g3);
    CHECK(n.planned(plan, 64) == 64);  // the watchdog's plan, on the solver thread
    CHECK(g.count() == 0);
  }
}

TEST_CASE("estimator and NMPC objective allocate nothing with du, e_bit, g_torque", "[alloc]") {
  const auto m = control::test::residualized_small_model();
  Ekf e(m, EstimatorConfig{}, 0.02);
  e.reset(7.0, 1700.0);
  {
    AllocGuard g;
    for (int i = 0; i < 200; ++i) e.update(7.0, 7.1, Measurement{7.1, 1700.0 + i});
    (void)e.bit_speed();
    (void)e.predicted_torque(7.1);
    CHECK(g.count() == 0);
  }
  NmpcConfig cfg;
  cfg.blocks = {0.3, 0.3, 0.3};
  Limits lim;
  lim.torque_max = 1500;  // active: the torque penalty's gradient with the g_torque term
  Nmpc n(m, EstimatorConfig{}, cfg, 0.02, lim);
  n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
  n.step(Measurement{7.0, 1700.0}, 0.0);
  double p[3] = {7.2, 7.5, 7.8}, g3[3];
  {
    AllocGuard g;
    for (int i = 0; i < 50; ++i) n.evaluate(p, g3);
    CHECK(g.count() == 0);
  }
}

TEST_CASE("NMPC step: only NLopt allocates", "[alloc]") {
  const auto m = control::test::small_model();
  NmpcConfig cfg;
  cfg.blocks = {0.3, 0.3, 0.3};
  Nmpc n(m, EstimatorConfig{}, cfg, 0.02, Limits{});
  n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
  n.step(Measurement{7.0, 1700.0}, 0.0);
  // NLopt's SLSQP allocates its work arrays per nlopt_optimize call (a handful of mallocs, not
  // per evaluation). Bound it: the count must not grow with the number of evaluations.
  AllocGuard g;
  const Command c = n.step(Measurement{7.0, 1700.0}, 0.02);
  const auto per_solve = g.count();
  INFO("allocations in one NMPC step (all inside nlopt_optimize): " << per_solve
       << ", evaluations " << n.last_solve().evaluations);
  CHECK(per_solve <= 16);
  CHECK(c.setpoint > 0);
}
