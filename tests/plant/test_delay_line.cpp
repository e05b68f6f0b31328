// The rig's loop delays (plant/delay_line.hpp), shared by plant_sim and eval: what a status
// frame reports, and when a setpoint takes effect.
#include <catch2/catch.hpp>

#include "stickslip/plant/delay_line.hpp"

using namespace stickslip::plant;

TEST_CASE("sensor delay: the samples of `delay` before, interpolated between plant steps", "[delay]") {
  SensorDelay<1> d(0.02, 0.01);
  for (int i = 0; i <= 10; ++i) d.push(0.01 * i, {static_cast<double>(i)});
  CHECK(d.at(0.10)[0] == Approx(8.0));   // 20 ms = two steps back
  CHECK(d.at(0.095)[0] == Approx(7.5));  // between two samples: linear
  SensorDelay<1> none(0.0, 0.01);
  none.push(0.0, {1.0});
  none.push(0.01, {2.0});
  CHECK(none.at(0.01)[0] == 2.0);  // no delay: the newest sample, exactly
}

TEST_CASE("sensor delay: before enough history, the oldest sample kept", "[delay]") {
  SensorDelay<2> d(0.05, 0.01);
  d.push(0.0, {3.0, 4.0});
  CHECK(d.at(0.0)[1] == 4.0);
  d.push(0.01, {5.0, 6.0});
  CHECK(d.at(0.01)[0] == 3.0);
  // The ring holds delay / step + 3 samples: a long run reads back exactly `delay` before.
  for (int i = 2; i < 1000; ++i) d.push(0.01 * i, {static_cast<double>(i), 0.0});
  CHECK(d.at(9.99)[0] == Approx(994.0));
}

TEST_CASE("actuation delay: a setpoint takes effect `delay` after it arrives", "[delay]") {
  ActuationDelay a(0.02, 100);
  double v = -1, te = -1;
  a.push(0.00, 7.0);
  CHECK_FALSE(a.due(0.01, v, te));
  a.push(0.01, 8.0);
  REQUIRE(a.due(0.02, v, te));
  CHECK(v == 7.0);
  CHECK(te == Approx(0.02));
  REQUIRE(a.due(0.05, v, te));  // several come due at once: the newest wins
  CHECK(v == 8.0);
  CHECK(a.pending() == 0);
  ActuationDelay now(0.0, 100);
  now.push(1.0, 3.0);
  REQUIRE(now.due(1.0, v, te));  // no delay: at once, at its arrival time
  CHECK(te == 1.0);
}

TEST_CASE("actuation delay: a full queue drops its oldest, never the newest", "[delay]") {
  ActuationDelay a(0.01, 100);  // sized for 1 + 4 entries
  for (int i = 0; i < 50; ++i) a.push(0.0001 * i, static_cast<double>(i));
  double v = 0, te = 0;
  REQUIRE(a.due(1.0, v, te));
  CHECK(v == 49.0);
}

TEST_CASE("loop delays out of range are refused, naming the key", "[delay]") {
  CHECK_THROWS_WITH(check_delay("sensor_delay", -0.01), Catch::Contains("sensor_delay"));
  CHECK_THROWS_WITH(check_delay("actuation_delay", 0.6), Catch::Contains("[0, 0.5"));
  CHECK_NOTHROW(check_delay("actuation_delay", 0.5));
}
