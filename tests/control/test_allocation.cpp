// step() allocates nothing (counting operator new and, with the heap hook, C allocations that
// reach the system heap: tests/support/alloc_guard.hpp). NLopt's SLSQP mallocs inside
// nlopt_optimize; the NMPC's solve arena serves those (rt/include/stickslip/runtime/solve_arena.hpp).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "alloc_guard.hpp"
#include "stickslip/runtime/solve_arena.hpp"
#include "small_model.hpp"
#include "stickslip/control/baselines.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/linear_mpc.hpp"
#include "stickslip/control/nmpc.hpp"

using namespace stickslip;
using namespace stickslip::control;
using stickslip::test::AllocGuard;

namespace {
// The arena tests need the heap hook. Where CMake built it (STICKSLIP_HEAP_HOOK) its absence
// from the link is a failure; in sanitizer builds, which leave it out, they have nothing to check.
bool hook_present() {
#ifdef STICKSLIP_HEAP_HOOK
  REQUIRE(heap::hooked());
  return true;
#else
  WARN("no heap hook in this build (sanitizers interpose malloc): nothing to check");
  return false;
#endif
}
}  // namespace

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
    // and with forward_only's projection at work (a torque that would run the bit backwards)
    for (int i = 0; i < 50; ++i) e.update(1.0, 1.0, Measurement{1.0, 6000.0});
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

TEST_CASE("NMPC step allocates nothing: NLopt's work arrays come from its arena", "[alloc]") {
  if (!hook_present()) return;
  const auto m = control::test::small_model();
  for (int moves : {1, 3, 5, 30}) {
    NmpcConfig cfg;
    cfg.blocks.assign(static_cast<std::size_t>(moves), 0.3);
    Nmpc n(m, EstimatorConfig{}, cfg, 0.02, Limits{});
    n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
    n.step(Measurement{7.0, 1700.0}, 0.0);
    const auto served0 = n.arena().served();
    AllocGuard g;
    int evals = 0;
    for (int i = 1; i <= 20; ++i) {
      const Command c = n.step(Measurement{7.0 + 0.01 * i, 1700.0 + 20.0 * i}, 0.02 * i);
      evals += n.last_solve().evaluations;
      CHECK(c.setpoint > 0);
    }
    const auto count = g.count();
    INFO(moves << " moves: system-heap allocations in 20 steps " << count << ", " << evals
               << " evaluations; arena served " << n.arena().served() - served0
               << ", high water " << n.arena().high_water() << " of " << n.arena().capacity()
               << " bytes, fallbacks " << n.arena().fallbacks());
    CHECK(count == 0);
    CHECK(n.arena().served() - served0 >= 20);  // NLopt did allocate: the arena took it
    CHECK(n.arena().fallbacks() == 0);
    CHECK(n.arena().live() == 0);  // every request was freed by the end of its solve
  }
}

// The torque reference towards the model's steady torque at the target (Newton on the model
// each period, nmpc.hpp), with the wave term on: as shipped in config/controllers.toml.
TEST_CASE("NMPC step with the steady torque reference allocates nothing", "[alloc]") {
  if (!hook_present()) return;
  const auto m = control::test::residualized_small_model();
  NmpcConfig cfg;
  cfg.blocks = {0.1, 0.1, 0.2};
  cfg.q_torque = 2e-6;
  cfg.q_wave = 3e-5;
  cfg.z_wave = 400;
  cfg.torque_ref = TorqueReference::kSteady;
  cfg.torque_ref_weight = 0.5;
  Nmpc n(m, EstimatorConfig{}, cfg, 0.02, Limits{});
  n.reset(Measurement{7.0, 1700.0}, 7.0, 7.0);  // at the speed in force: no wave pause
  n.step(Measurement{7.0, 1700.0}, 0.0);
  AllocGuard g;
  for (int i = 1; i <= 20; ++i) {
    const Command c = n.step(Measurement{7.0 + 0.01 * i, 1700.0 + 20.0 * i}, 0.02 * i);
    CHECK(c.setpoint > 0);
  }
  CHECK(g.count() == 0);
}

TEST_CASE("NMPC step with a loop delay allocates nothing (history, prediction over the delay)",
          "[alloc][delay]") {
  if (!hook_present()) return;
  const auto m = control::test::small_model();
  NmpcConfig cfg;
  cfg.delay = 0.05;  // 2.5 periods: fractional ticks, a split ramp
  Nmpc n(m, EstimatorConfig{}, cfg, 0.02, Limits{});
  n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
  n.step(Measurement{7.0, 1700.0}, 0.0);
  AllocGuard g;
  for (int i = 1; i <= 20; ++i) {
    Measurement meas{7.0 + 0.01 * i, 1700.0 + 20.0 * i};
    meas.measured_delay = 0.003 * (i % 4);  // the daemon's per-tick part varies
    const Command c = n.step(meas, 0.02 * i);
    CHECK(c.setpoint > 0);
    n.track(meas, c.setpoint, 0.02 * i);
  }
  // Ticks that did not run (a stall): the estimate carried over the periods missed.
  for (int i = 21; i <= 60; i += 3) CHECK(n.step(Measurement{7.2, 1900.0}, 0.02 * i).setpoint > 0);
  CHECK(g.count() == 0);
}

// The linear MPC as shipped (config/controllers.toml: one 0.2 s move, 9.8 s held): the EKF on
// the nonlinear model, the prediction on its tangent (linear_mpc.hpp).
TEST_CASE("linear MPC step allocates nothing (EKF on the model, prediction on its tangent)",
          "[alloc][linear-mpc]") {
  if (!hook_present()) return;
  const auto m = control::test::residualized_small_model();
  NmpcConfig cfg;
  cfg.blocks = {0.2};
  cfg.hold = 9.8;
  Nmpc n(m, tangent_model(m, 7.0), EstimatorConfig{}, cfg, 0.02, Limits{}, "linear-mpc");
  n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
  n.step(Measurement{7.0, 1700.0}, 0.0);
  AllocGuard g;
  int evals = 0;
  for (int i = 1; i <= 20; ++i) {
    const Command c = n.step(Measurement{7.0 + 0.01 * i, 1700.0 + 20.0 * i}, 0.02 * i);
    evals += n.last_solve().evaluations;
    CHECK(c.setpoint > 0);
  }
  const auto count = g.count();  // before INFO, which allocates
  INFO(evals << " evaluations; arena fallbacks " << n.arena().fallbacks());
  CHECK(count == 0);
  CHECK(evals >= 20);
  CHECK(n.arena().fallbacks() == 0);
}

TEST_CASE("the same solve outside the arena allocates from the system heap", "[alloc]") {
  // What the test above would see without the NMPC's scope: NLopt mallocs in every solve.
  if (!hook_present()) return;
  const auto m = control::test::small_model();
  NmpcConfig cfg;
  cfg.blocks = {0.3, 0.3, 0.3};
  Nmpc n(m, EstimatorConfig{}, cfg, 0.02, Limits{});
  n.reset(Measurement{7.0, 1700.0}, 7.0, 9.0);
  n.step(Measurement{7.0, 1700.0}, 0.0);
  SolveArena small(64);  // too small for SLSQP's workspace: its requests fall back
  AllocGuard g;
  {
    ArenaScope outer(small);  // the NMPC's own scope nests inside and takes precedence ...
    n.step(Measurement{7.0, 1700.0}, 0.02);
  }
  CHECK(g.count() == 0);  // ... so nothing reached the system heap
  CHECK(small.served() == 0);
  // and a bare malloc in a too-small arena's scope does reach it, counted
  void* volatile p = nullptr;  // volatile: the compiler may not elide the malloc/free pair
  {
    ArenaScope s(small);
    p = std::malloc(4096);
  }
  const auto fell_back = small.fallbacks();
  const auto count = g.count();
  std::free(p);
  CHECK(fell_back == 1);
  CHECK(count == 1);
}

TEST_CASE("solve arena: alignment, calloc, realloc, rewind, free from another scope", "[alloc]") {
  if (!hook_present()) return;
  SolveArena a(4096);
  void* volatile p = nullptr;
  void* volatile q = nullptr;
  void* volatile r = nullptr;
  void* volatile al = nullptr;
  AllocGuard g;
  {
    ArenaScope s(a);
    p = std::malloc(100);
    q = std::calloc(10, 8);
    al = std::aligned_alloc(64, 128);
  }
  CHECK(g.count() == 0);
  CHECK(a.served() == 3);
  CHECK(a.owns(p));
  CHECK(a.owns(q));
  CHECK(a.owns(al));
  CHECK(reinterpret_cast<std::uintptr_t>(p) % 16 == 0);
  CHECK(reinterpret_cast<std::uintptr_t>(al) % 64 == 0);
  bool zero = true;
  for (int i = 0; i < 80; ++i) zero = zero && static_cast<unsigned char*>(q)[i] == 0;
  CHECK(zero);
  std::memset(p, 0x5a, 100);
  {
    ArenaScope s(a);
    r = std::realloc(p, 300);  // grows into a new arena block with the old bytes
  }
  CHECK(a.owns(r));
  CHECK(static_cast<unsigned char*>(r)[99] == 0x5a);
  CHECK(a.live() == 3);  // q, al, r
  std::free(q);          // outside any scope: still recognised as arena memory
  std::free(al);
  std::free(r);
  CHECK(a.live() == 0);
  CHECK(g.count() == 0);
  const std::size_t hw = a.high_water();
  {
    ArenaScope s(a);  // nothing live: the block rewinds
    p = std::malloc(100);
    std::free(p);
  }
  CHECK(a.high_water() == hw);
  CHECK(a.fallbacks() == 0);
}

TEST_CASE("solve arena destroyed with a live block keeps it: a late free is harmless", "[alloc]") {
  if (!hook_present()) return;
  void* volatile p = nullptr;
  {
    SolveArena a(1024);
    {
      ArenaScope s(a);
      p = std::malloc(64);  // e.g. a buffer some library allocates lazily and keeps
    }
    CHECK(a.owns(p));
    CHECK(a.live() == 1);
  }  // destroyed while p is live: its block is leaked, its range stays registered
  CHECK(heap::owned(p));
  std::memset(p, 1, 64);  // still valid memory
  std::free(p);           // a count-down, not a glibc free of a pointer glibc never made
  CHECK(heap::owned(p));
  void* q = std::malloc(64);  // the heap still works
  CHECK_FALSE(heap::owned(q));
  std::free(q);
}
