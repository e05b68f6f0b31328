// Code-to-code verification (the thesis's method): CVODE against an independent fixed-step RK4
// with a small step, on a stick-slip run and on speed steps.
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"
#include "stickslip/plant/rk4.hpp"

using namespace stickslip;

namespace {
plant::SimOptions tight() {
  plant::SimOptions o;
  o.rtol = 1e-8;
  o.atol_speed = 1e-8;
  o.atol_twist = 1e-10;
  return o;
}

struct Compare {
  double max_err = 0, range = 0;
};

template <class Setpoint>
Compare compare(const plant::Model& m, const std::vector<double>& x0, double cmd0, double T,
                Setpoint sp, plant::SimOptions o = tight()) {
  plant::Simulator cv(m, o);
  cv.reset(x0, cmd0);
  plant::Rk4Simulator rk(m, 2e-5);
  rk.reset(x0, cmd0);
  Compare c;
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < std::lround(T / 0.01); ++k) {
    const double s = sp(k * 0.01);
    REQUIRE(cv.step(0.01, s) == plant::SimStatus::Ok);
    rk.step(0.01, s);
    const double a = cv.outputs().bit_speed, b = rk.outputs().bit_speed;
    c.max_err = std::max(c.max_err, std::abs(a - b));
    lo = std::min(lo, b);
    hi = std::max(hi, b);
  }
  c.range = hi - lo;
  return c;
}
}  // namespace

TEST_CASE("CVODE matches RK4 through stick-slip", "[plant][verification]") {
  const plant::Model m = test::preset("thesis-1200m");
  const auto c = compare(m, std::vector<double>(m.states(), 0.0), 7.0, 12.0,
                         [](double) { return 7.0; });
  INFO("max |bit speed difference| " << c.max_err << " rad/s over a range of " << c.range);
  CHECK(c.range > 10.0);        // it is a stick-slip run
  CHECK(c.max_err < 1e-4 * c.range);
  // and with the preset's own (looser) tolerances, what users run
  const auto p = compare(m, std::vector<double>(m.states(), 0.0), 7.0, 12.0,
                         [](double) { return 7.0; }, test::preset_options("thesis-1200m"));
  INFO("preset tolerances: max error " << p.max_err << " rad/s");
  CHECK(p.max_err < 2e-3 * p.range);
}

TEST_CASE("CVODE matches RK4 through speed steps, with the PI drive too", "[plant][verification]") {
  for (bool drive : {false, true}) {
    plant::Model m = test::preset("thesis-1200m");
    if (drive) {
      m.drive.kind = plant::DriveKind::PI;
      m.drive.kp = 29000;
      m.drive.ki = 58000;
    }
    const auto x0 = plant::steady_state(m, m.nominal, 10.0);
    const auto c = compare(m, x0, 10.0, 8.0, [](double t) { return t < 4 ? 15.0 : 10.0; });
    INFO("drive " << drive << ": max error " << c.max_err << " rad/s, range " << c.range);
    CHECK(c.max_err < 1e-4 * c.range);
  }
}
