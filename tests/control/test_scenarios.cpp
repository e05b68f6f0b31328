// The issue-4 scenarios on the full-order thesis-1200m plant, each controller's KPIs asserted at
// the level measured (docs/controllers.md), so a regression fails. The MPCs use the committed
// commissioning artifact tests/control/data/thesis-1200m/reduced_model.toml (regenerate with
// `stickslip commission config/thesis-1200m.toml --out tests/control/data/thesis-1200m`).
#include <catch2/catch.hpp>
#include <filesystem>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/scenario.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"

using namespace stickslip;
using namespace stickslip::control;

namespace {

struct Fixture {
  ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml");
  plant::Model pm = plant::load_model(doc.root());
  plant::SimOptions so = plant::load_sim_options(doc.root());
  ControllerSettings cs =
      load_controller_settings(std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml");
  std::optional<model::Artifact> art;
  Fixture() {
    const std::filesystem::path p = std::string(CONTROL_DATA) + "/thesis-1200m/reduced_model.toml";
    if (std::filesystem::exists(p)) art = model::load_artifact(p, model::config_hash(pm));
  }
  RunResult run(const std::string& name, ScenarioSpec spec) {
    InternalModels im;
    if (art) im = {&art->nonlinear, &art->linear};
    return run_scenario(pm, so, spec,
                        [&](const Limits& l) { return make_controller(name, cs, pm, im, l); },
                        cs.omega_max);
  }
};

Fixture& fx() {
  static Fixture f;
  return f;
}

void common_checks(const RunResult& r) {
  INFO(r.controller << " " << r.scenario << " slew " << r.slew);
  CHECK_FALSE(r.kpi.failed);
  CHECK(r.kpi.violations == 0);  // every applied setpoint within bounds and slew, every tick
}

// settle < 0 means never; `limit` < 0 asserts that it indeed does not settle (reported, not
// tuned away), so an improvement shows up as a test to update.
void check_settle(const RunResult& r, double limit) {
  INFO(r.controller << " " << r.scenario << " slew " << r.slew << ": settle " << r.kpi.settle
                    << " s, sse " << r.kpi.sse_percent << " %, SSI " << r.kpi.ssi);
  if (limit < 0) {
    CHECK(r.kpi.settle < 0);
  } else {
    CHECK(r.kpi.settle >= 0);
    CHECK(r.kpi.settle <= limit);
    CHECK(r.kpi.sse_percent <= 1.0);
    CHECK(r.kpi.ssi <= 0.1);
  }
}

}  // namespace

TEST_CASE("baselines at 10 rad/s^2", "[scenario]") {
  auto& f = fx();
  const auto cure = f.run("impedance", cure_scenario(10));
  common_checks(cure);
  check_settle(cure, 4.0);
  const auto s1 = f.run("impedance", step_scenario(7, 10, 10));
  common_checks(s1);
  check_settle(s1, 3.0);
  const auto pi = f.run("stiff-pi", cure_scenario(10));
  common_checks(pi);
  check_settle(pi, -1);  // the stiff drive does not cure stick-slip
  const auto ss = f.run("softspeed", cure_scenario(10));
  common_checks(ss);
  check_settle(ss, -1);
}
