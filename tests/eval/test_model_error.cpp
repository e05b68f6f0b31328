// The model-error set (issue 32): the set's scenarios and the sensor error reaching the
// controller (what each case does to the plant: tests/plant/test_model_error.cpp).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/eval/scenario_sets.hpp"
#include "stickslip/plant/dynamics.hpp"

using namespace stickslip;

namespace {
plant::Model preset(const char* name) {
  return plant::load_model(
      ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/" + name + ".toml").root());
}
}  // namespace

TEST_CASE("model error: the set is 19 cures, asked for by name and not part of \"all\"",
          "[eval][model-error]") {
  eval::SetOptions o;
  o.sets = {"model-error"};
  const auto jobs = eval::scenario_jobs(o);
  CHECK(jobs.size() == 19);
  for (const auto& j : jobs) {
    CHECK(j.set == "model-error");
    CHECK(j.spec.t_step < 0);  // cures
  }
  o.sets = {"all"};
  for (const auto& j : eval::scenario_jobs(o)) CHECK(j.set != "model-error");
  o.sets = {"all", "model-error"};
  for (const auto& j : eval::scenario_jobs(o))  // summary.csv's fields are not quoted
    CHECK(j.spec.name.find(',') == std::string::npos);
  o.sets = {"model-error"};
  o.error_phase = 11.26;
  const auto twice = eval::scenario_jobs(o);
  REQUIRE(twice.size() == 38);
  CHECK(twice[1].spec.name == twice[0].spec.name + " (phase)");
  CHECK(twice[1].spec.t_on == 11.26);
  CHECK(twice[1].spec.t_end == Approx(11.26 + eval::WellTargets{}.after));
  CHECK(twice[1].spec.error.length == twice[0].spec.error.length);
  const auto& names = eval::scenario_set_names();
  CHECK(std::find(names.begin(), names.end(), "model-error") != names.end());
}

// The torque sensor's error is on the measurement: a steady run at the cure target reads the
// plant's torque times the scale plus the bias.
TEST_CASE("model error: the torque sensor's bias and scale reach the controller",
          "[eval][model-error]") {
  const plant::Model m = preset("thesis-1200m");
  const double steady = plant::steady_torque(m, m.nominal, 7.0);
  struct Hold final : control::Controller {
    explicit Hold(const control::Limits& l) : control::Controller(0.02, l) {}
    double seen = 0;
    std::string_view name() const override { return "hold"; }
    void reset(const control::Measurement&, double, double) override {}
    control::Command step(const control::Measurement& meas, double) override {
      seen = meas.torque;
      control::Command c;
      c.setpoint = 7.0;
      return c;
    }
  };
  Hold* probe = nullptr;
  auto make = [&](const control::Limits& l) {
    auto h = std::make_unique<Hold>(l);
    probe = h.get();
    return std::unique_ptr<control::Controller>(std::move(h));
  };
  eval::ScenarioSpec sp = eval::cure_scenario(10);
  sp.start_at_rest = false;
  sp.r0 = sp.r1 = 7.0;
  sp.t_on = 1.0;
  sp.t_end = 3.0;
  sp.error.sensor_bias = 0.05;
  sp.error.sensor_scale = 0.97;
  eval::run_scenario(m, plant::SimOptions{}, sp, make, 25.0);
  REQUIRE(probe != nullptr);
  CHECK(probe->seen == Approx(0.97 * steady + 0.05 * std::abs(steady)).epsilon(2e-3));
}
