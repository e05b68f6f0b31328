// The preset facts, measured with SSI over the last 20 s of bit speed and the period.
#include <catch2/catch.hpp>
#include <span>

#include "helpers.hpp"
#include "stickslip/plant/metrics.hpp"

using namespace stickslip;

namespace {
struct Run {
  double ssi, period, peak;
};
Run run(const std::string& preset, double omega, double T = 60) {
  const auto m = test::preset(preset);
  const auto w = test::bit_speed_from_rest(m, test::preset_options(preset), omega, T);
  REQUIRE(w.size() == static_cast<size_t>(std::lround(T / 0.01)));
  std::span<const double> last(w.data() + w.size() - 2000, 2000);
  return {plant::stick_slip_index(last), plant::oscillation_period(last, 0.01),
          *std::max_element(last.begin(), last.end())};
}
}  // namespace

TEST_CASE("thesis-1200m has 86 states", "[plant][preset]") {
  CHECK(test::preset("thesis-1200m").states() == 86);
}

TEST_CASE("thesis-1200m: stick-slip from rest at 5 and 7 rad/s", "[plant][preset]") {
  for (double w : {5.0, 7.0}) {
    const Run r = run("thesis-1200m", w);
    INFO(w << " rad/s: SSI " << r.ssi << ", period " << r.period << " s, peak " << r.peak);
    CHECK(r.ssi >= 0.9);
    CHECK(r.period == Approx(1.8).epsilon(0.05));
    CHECK(r.peak > 1.8 * w);  // the bit overspeeds to about twice the top drive
  }
}

TEST_CASE("thesis-1200m: steady rotation from rest at 10 and 15 rad/s", "[plant][preset]") {
  for (double w : {10.0, 15.0}) {
    const Run r = run("thesis-1200m", w, 80);
    INFO(w << " rad/s: SSI " << r.ssi);
    CHECK(r.ssi <= 0.05);
  }
}

TEST_CASE("field-1200m: stick-slip at 7 rad/s with a ~3.8 s period", "[plant][preset]") {
  const Run r = run("field-1200m", 7.0);
  INFO("SSI " << r.ssi << ", period " << r.period);
  CHECK(r.ssi >= 0.9);
  CHECK(r.period == Approx(3.8).epsilon(0.05));
}

TEST_CASE("deviated-3000m: 62 states, wall contact from its survey, stick-slip at 7 rad/s",
          "[plant][preset]") {
  const auto m = test::preset("deviated-3000m");
  CHECK(m.states() == 62);  // 30 elements of ~100 m and the PI drive
  // The vertical part down to the kickoff at 800 m (elements 0..6, to 708 m) has no wall
  // contact; the 65 deg tangent from 1450 m has.
  for (int i = 0; i < 7; ++i) CHECK(m.nominal.wall_normal[i] == Approx(0).margin(1e-6));
  for (int i = 15; i < 30; ++i) CHECK(m.nominal.wall_normal[i] > 0);
  // A 3000 m string: the 4.7 s first period (top fixed), full stick-slip from rest at 7 rad/s.
  const Run r = run("deviated-3000m", 7.0);
  INFO("SSI " << r.ssi << ", period " << r.period << ", peak " << r.peak);
  CHECK(r.ssi >= 0.8);
  CHECK(r.period == Approx(4.7).epsilon(0.05));
  CHECK(r.peak > 1.8 * 7.0);
}
