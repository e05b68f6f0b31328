// The analytic banded Jacobian against finite differences of rhs(), with wall friction on every
// element and the PI drive (every term of the model), and the wall law's effect in steady state.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "helpers.hpp"
#include "stickslip/plant/dynamics.hpp"

using namespace stickslip;

namespace {
const char* kWallString = R"(
[string]
[[string.section]]
elements = 6
stiffness = 35950.0
inertia = 3.2021
damping_time_constant = 0.0271
wall_normal_force = 2000.0
contact_radius = 0.0635
[[string.section]]
elements = 2
stiffness = 204020.0
inertia = 15.848
damping_time_constant = 0.0266
wall_normal_force = 5000.0
contact_radius = 0.1016
[bit]
mu = 0.1
weight_on_bit = 163333.0
radius = 0.108
omega0 = 0.55
p = 1.5
D = -0.28
omega1 = 31.4
[wall]
mu = 0.3
omega0 = 0.55
p = 0.5
[top_drive]
model = "pi"
kp = 29000.0
ki = 58000.0
)";
}  // namespace

TEST_CASE("analytic Jacobian matches finite differences (wall friction, PI drive)",
          "[plant][jacobian]") {
  const plant::Model m = test::model_from_text(kWallString);
  REQUIRE(m.states() == 18);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> speed(0.5, 12.0), twist(-0.05, 0.2);
  const plant::Layout L = plant::Layout::of(m);
  std::vector<double> x(L.size());
  for (int i = 0; i < L.n; ++i) {
    x[L.w(i)] = speed(rng);
    x[L.phi(i)] = twist(rng);
  }
  x[L.w_td()] = 8.0;
  x[L.xi()] = 0.05;  // PI output well inside the torque limit
  const plant::Input in{8.5, 0.0};
  const int n = L.size();
  std::vector<double> J(n * n, 0.0), Jb(n, 0.0);
  plant::jacobian(
      m, m.nominal, x.data(), in, [&](int r, int c, double v) { J[r * n + c] += v; },
      [&](int r, double v) { Jb[r] += v; });
  std::vector<double> f0(n), f1(n), xp = x;
  plant::rhs(m, m.nominal, x.data(), in, f0.data());
  double worst = 0;
  for (int c = 0; c < n; ++c) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[c]));
    xp = x;
    xp[c] += h;
    plant::rhs(m, m.nominal, xp.data(), in, f1.data());
    for (int r = 0; r < n; ++r) {
      const double fd = (f1[r] - f0[r]) / h;
      worst = std::max(worst, std::abs(fd - J[r * n + c]) / (1.0 + std::abs(fd)));
    }
  }
  plant::Input inp = in;
  inp.u += 1e-6;
  plant::rhs(m, m.nominal, x.data(), inp, f1.data());
  for (int r = 0; r < n; ++r)
    worst = std::max(worst, std::abs((f1[r] - f0[r]) / 1e-6 - Jb[r]) / (1.0 + std::abs(Jb[r])));
  INFO("worst relative difference " << worst);
  CHECK(worst < 1e-4);
}

TEST_CASE("wall friction adds its torque to the steady surface torque", "[plant][jacobian]") {
  const plant::Model m = test::model_from_text(kWallString);
  const double w = 10.0;
  double wall = 0;
  for (int i = 0; i < m.elements(); ++i) {
    plant::FrictionLaw law = m.nominal.wall;
    law.normal = m.nominal.wall_normal[i];
    law.radius = m.nominal.wall_radius[i];
    wall += law.torque(w);
  }
  CHECK(wall > 100.0);
  CHECK(plant::steady_torque(m, m.nominal, w) ==
        Approx(m.nominal.bit.torque(w) + wall).epsilon(1e-12));
  // and the steady state is an equilibrium of the dynamics
  const auto xs = plant::steady_state(m, m.nominal, w);
  std::vector<double> f(xs.size());
  plant::rhs(m, m.nominal, xs.data(), plant::Input{w, 0}, f.data());
  for (double v : f) CHECK(std::abs(v) < 1e-9);
}

TEST_CASE("torque_and_slope equals torque() and slope(), and slope is dT/dw", "[plant][friction]") {
  plant::FrictionLaw quadratic{0.1, 163333.3, 0.108, 0.55, 1.5, -0.28, 31.4};  // thesis bit
  plant::FrictionLaw viscous = quadratic;
  viscous.omega1 = INFINITY;
  viscous.D = 0.3;
  for (const auto& law : {quadratic, viscous}) {
    for (double w : {-1e200, -12.0, -0.7, -1e-3, 0.0, 1e-4, 0.3, 0.55, 0.9, 3.0, 7.0, 15.0, 40.0,
                     1e160}) {
      double t = 0, s = 0;
      law.torque_and_slope(w, t, s);
      INFO("w " << w << " omega1 " << law.omega1);
      CHECK(t == Approx(law.torque(w)).epsilon(1e-13).margin(1e-10));
      // Far out (a diverged prediction) the torque may overflow (quadratic term) but must not be
      // NaN; slope() itself overflows to NaN there.
      if (std::abs(w) > 1e100) {
        CHECK_FALSE(std::isnan(t));
        continue;
      }
      CHECK(s == Approx(law.slope(w)).epsilon(1e-13).margin(1e-10));
      const double hd = 1e-6;
      CHECK(s == Approx((law.torque(w + hd) - law.torque(w - hd)) / (2 * hd)).epsilon(1e-5));
    }
  }
}
