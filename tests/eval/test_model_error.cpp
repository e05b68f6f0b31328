// The model-error set (issue 32): the plant a case describes, and the set's scenarios.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/eval/scenario_sets.hpp"
#include "stickslip/plant/dynamics.hpp"
#include "stickslip/plant/linearize.hpp"

using namespace stickslip;

namespace {
plant::Model preset(const char* name) {
  return plant::load_model(
      ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/" + name + ".toml").root());
}
double t1(const plant::Model& m) { return 2.0 * M_PI / plant::fixed_top_frequencies(m).at(0); }
}  // namespace

TEST_CASE("model error: a longer string has a longer first period, a stiffer one a shorter",
          "[eval][model-error]") {
  const plant::Model m = preset("deviated-3000m");
  eval::PlantError e;
  e.length = 1.2;
  const plant::Model longer = eval::apply_plant_error(m, e);
  // a uniform string's T1 scales with its length; the lumped one within its discretisation
  CHECK(t1(longer) / t1(m) == Approx(1.2).epsilon(0.01));
  CHECK(longer.string_length == Approx(1.2 * m.string_length));
  CHECK(longer.elements() == m.elements());
  REQUIRE(!m.nominal.wall_normal.empty());
  CHECK(longer.nominal.wall_normal[3] == Approx(1.2 * m.nominal.wall_normal[3]));
  e = {};
  e.stiffness = 1.1;
  CHECK(t1(eval::apply_plant_error(m, e)) / t1(m) == Approx(1.0 / std::sqrt(1.1)).epsilon(1e-6));
}

TEST_CASE("model error: friction, bit law, WOB and drive change as the case says",
          "[eval][model-error]") {
  const plant::Model m = preset("deviated-3000m");
  eval::PlantError e;
  e.wall_friction = 1.3;
  e.bit_p = 3.0;
  e.wob = 0.7;
  e.drive_gain = 0.5;
  e.drive_inertia = 1.5;
  REQUIRE(m.drive.kp > 0);  // a PI drive: its gains are there to halve
  const plant::Model p = eval::apply_plant_error(m, e);
  CHECK(p.nominal.wall_normal[0] == Approx(1.3 * m.nominal.wall_normal[0]));
  CHECK(p.nominal.bit.p == 3.0);
  CHECK(p.nominal.bit.normal == Approx(0.7 * m.nominal.bit.normal));
  CHECK(p.drive.kp == Approx(0.5 * m.drive.kp));
  CHECK(p.drive.ki == Approx(0.5 * m.drive.ki));
  CHECK(p.drive.inertia == Approx(1.5 * m.drive.inertia));
  CHECK(p.k == m.k);
  const plant::Model same = eval::apply_plant_error(m, eval::PlantError{});
  CHECK(same.k == m.k);
  CHECK(same.j == m.j);
  CHECK(same.nominal.bit.p == m.nominal.bit.p);
}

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
