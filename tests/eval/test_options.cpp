// `stickslip eval`'s options: validated before any run, and named in the timing every table prints.
#include <catch2/catch.hpp>
#include <cmath>

#include "stickslip/common/error.hpp"
#include "stickslip/eval/evaluation.hpp"

using namespace stickslip;

TEST_CASE("eval options: a bad solve budget is refused naming the option, before any run",
          "[eval][options]") {
  eval::EvalOptions o;
  o.config = std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml";
  o.controllers = std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml";
  o.only = {"impedance"};
  for (double bad : {-1e-3, 61.0, std::nan("")}) {
    o.solve_time = bad;
    CHECK_THROWS_WITH(eval::evaluate(o), Catch::Contains("--solve-time"));
  }
}

TEST_CASE("eval options: the solve budget is part of the timing a table names", "[eval][options]") {
  eval::EvalOptions o;
  CHECK(eval::timing_mode(o, 0) == "in-process, no delay");
  o.solve_time = 0.1;
  CHECK(eval::timing_mode(o, 0) == "in-process, no delay, MPC solve budget 100 ms");
}
