// Physics checks: natural frequencies against continuous-string solutions, and energy balance.
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "helpers.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/plant/linearize.hpp"
#include "stickslip/plant/simulator.hpp"

using namespace stickslip;

namespace {
constexpr double G = 79.3e9, rho = 7850.0;
double polar(double od, double id) { return std::numbers::pi / 32 * (std::pow(od, 4) - std::pow(id, 4)); }

// Lowest root of Ip1 cos(kL1) cos(kL2) - Ip2 sin(kL1) sin(kL2) = 0: a string of two segments
// of one material, top fixed, bottom free (angle continuous, torque continuous at the joint).
double two_segment_omega(double L1, double ip1, double L2, double ip2) {
  const double c = std::sqrt(G / rho);
  auto f = [&](double k) { return ip1 * std::cos(k * L1) * std::cos(k * L2) - ip2 * std::sin(k * L1) * std::sin(k * L2); };
  double a = 1e-9, b = a, h = 1e-6;
  while (f(b) > 0) b += h;
  a = b - h;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    (f(m) > 0 ? a : b) = m;
  }
  return 0.5 * (a + b) * c;
}
}  // namespace

TEST_CASE("lowest natural frequency of the two-segment field string within 1 %", "[plant][physics]") {
  const plant::Model m = test::preset("field-1200m");
  const double lumped = plant::fixed_top_frequencies(m)[0];
  const double exact = two_segment_omega(948.0, polar(0.127, 0.1086), 252.0, polar(0.2032, 0.0714));
  INFO("lumped " << lumped << " rad/s, continuous " << exact << " rad/s, period "
                 << 2 * std::numbers::pi / exact << " s");
  CHECK(std::abs(lumped / exact - 1) < 0.01);
  CHECK(2 * std::numbers::pi / exact == Approx(3.8).epsilon(0.03));  // the issue's 3.8 s
}

plant::Model uniform_pipe(double element_length) {
  return test::model_from_text(R"(
[string]
element_length = )" + std::to_string(element_length) + R"(
[[string.section]]
length = 1200.0
od = 0.127
id = 0.1086
shear_modulus = 79.3e9
density = 7850.0
[bit]
[top_drive]
)");
}

// A uniform pipe lumped as eq. 3.27 (each element's inertia at its lower end) is the discrete
// fixed-free chain, w1 = 2 sqrt(k/j) sin(pi / (2(2n+1))), which tends to the continuous
// quarter-wave pi c / (2L) as O(1/n) (one-sided lumping): with 28 m elements (n = 43) it is 1.17 % low.
TEST_CASE("uniform pipe: first period against 4L/c", "[plant][physics]") {
  const double quarter_wave = 4 * 1200.0 / std::sqrt(G / rho);
  CHECK(quarter_wave == Approx(1.51).epsilon(0.01));
  const plant::Model m28 = uniform_pipe(28.0);
  REQUIRE(m28.elements() == 43);
  const double w28 = plant::fixed_top_frequencies(m28)[0];
  const double chain = 2 * std::sqrt(m28.k[0] / m28.j[0]) * std::sin(std::numbers::pi / (2 * (2 * 43 + 1)));
  CHECK(w28 == Approx(chain).epsilon(1e-9));
  const double p28 = 2 * std::numbers::pi / w28;
  INFO("28 m elements: period " << p28 << " s vs 4L/c " << quarter_wave);
  CHECK(std::abs(p28 / quarter_wave - 1) < 0.012);
  const double p14 = 2 * std::numbers::pi / plant::fixed_top_frequencies(uniform_pipe(14.0))[0];
  INFO("14 m elements: period " << p14 << " s");
  CHECK(std::abs(p14 / quarter_wave - 1) < 0.01);
  // first order: halving the element length halves the error
  CHECK(std::abs(p14 / quarter_wave - 1) < 0.6 * std::abs(p28 / quarter_wave - 1));
}

TEST_CASE("energy balance through stick-slip: work in - dissipation = change of stored energy",
          "[plant][physics]") {
  const plant::Model m = test::preset("thesis-1200m");
  plant::SimOptions o;
  o.rtol = 1e-8;
  o.atol_speed = 1e-8;
  o.atol_twist = 1e-10;
  plant::Simulator sim(m, o);
  sim.reset(std::vector<double>(sim.size(), 0.0), 7.0);
  const double h = 5e-4, T = 10.0;
  const long n = std::lround(T / h);
  std::vector<double> net;  // P_in - P_diss at each sample
  auto sample = [&] {
    const plant::Input in{sim.command(), 0.0};
    net.push_back(plant::power_in(m, sim.state(), in) -
                  plant::power_dissipated(m, m.nominal, sim.state(), in));
  };
  const double e0 = plant::stored_energy(m, sim.state());
  sample();
  double work_in = 0;
  for (long k = 0; k < n; ++k) {
    REQUIRE(sim.step(h, 7.0) == plant::SimStatus::Ok);
    sample();
    work_in += h * plant::power_in(m, sim.state(), plant::Input{7.0, 0});
  }
  const double de = plant::stored_energy(m, sim.state()) - e0;
  // Trapezoid at h and 2h, Richardson-extrapolated (O(h^4)).
  double t1 = 0, t2 = 0;
  for (long k = 0; k < n; ++k) t1 += 0.5 * h * (net[k] + net[k + 1]);
  for (long k = 0; k + 2 <= n; k += 2) t2 += h * (net[k] + net[k + 2]);
  const double integral = (4 * t1 - t2) / 3;
  INFO("stored energy change " << de << " J, integral of net power " << integral
                               << " J, work in " << work_in << " J");
  CHECK(std::abs(de - integral) < 1e-4 * std::abs(work_in));
}

// CVODE's messages are caught and counted, not printed (issue 33): a step it cannot finish
// within max_steps is its error "at t = ..., mxstep steps taken before reaching tout".
TEST_CASE("simulator: CVODE's messages are counted, nothing reaches stderr", "[plant][cvode]") {
  const plant::Model m = plant::load_model(
      ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml").root());
  plant::SimOptions so;
  so.max_steps = 1;
  plant::Simulator sim(m, so);
  sim.reset_rest();
  const plant::IntegratorMessages before = plant::integrator_messages();
  char path[] = "/tmp/stickslip-stderr-XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  std::fflush(stderr);
  const int saved = dup(2);
  dup2(fd, 2);
  const plant::SimStatus st = sim.step(5.0, 7.0);  // far more than one internal step
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  const off_t written = lseek(fd, 0, SEEK_END);
  close(fd);
  unlink(path);
  CHECK(st == plant::SimStatus::SolverFailure);
  const plant::IntegratorMessages after = plant::integrator_messages();
  CHECK(after.errors == before.errors + 1);
  CHECK_FALSE(after.first.empty());
  CHECK(written == 0);
  CHECK_THAT(plant::integrator_note(), Catch::Contains("CVODE"));
}
