// The deadline worker's limits reach the NMPC's solve (issue 33): the job's deadline and its
// cancel flag, on the daemon's one clock (CLOCK_MONOTONIC, runtime::now_ns), stop SLSQP within
// a few evaluations however much of max_time (here 5 s) is left, so an overrunning solve gives
// the worker back. The real OptimizerSolver on the preset's model commissioned now (fixture
// daemon_artifact).
#include <catch2/catch.hpp>

#include <atomic>
#include <memory>
#include <string>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/daemon/controllers.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/runtime/clock.hpp"

using namespace stickslip;

namespace {

struct Fixture {
  control::Nmpc* nmpc = nullptr;  // owned by solver
  std::unique_ptr<daemon::OptimizerSolver> solver;
  Fixture() {
    const std::string src = STICKSLIP_SOURCE_DIR;
    const ConfigDoc doc = ConfigDoc::load(src + "/config/thesis-1200m.toml");
    const plant::Model pm = plant::load_model(doc.root());
    const model::Artifact art = model::load_artifact(
        std::string(DAEMON_TEST_ARTIFACT) + "/reduced_model.toml", model::config_hash(pm));
    control::ControllerSettings cs =
        control::load_well_settings(src + "/config/controllers.toml", plant::load_checked_well(doc.root()).figures)
            .settings;
    cs.nmpc.max_time = 5.0;  // the NMPC's own budget: far beyond any job's
    control::InternalModels im{&art.nonlinear, &art.linear};
    control::Limits lim;
    lim.omega_max = cs.omega_max;
    auto m = control::make_nmpc("nmpc", cs, pm, im, lim);
    nmpc = m.get();
    solver = std::make_unique<daemon::OptimizerSolver>(std::move(m), nullptr, 4);
  }
  // A switch-on in stick-slip (bit far from the top drive): a cold solve of many evaluations.
  daemon::SolveAnswer solve(int64_t deadline_ns, bool cancelled) {
    daemon::SolveJob j;
    j.m.top_drive_speed = 7.0;
    j.m.torque = 4148;
    j.target = 7.0;
    j.setpoint_in_force = j.prev_setpoint_in_force = 7.0;
    j.optimizer = daemon::Optimizer::Nmpc;
    j.reset = true;
    std::atomic<bool> cancel{cancelled};
    daemon::SolveAnswer a;
    solver->solve(j, a, daemon::supervisor::SolveContext{deadline_ns, &cancel});
    return a;
  }
};

}  // namespace

TEST_CASE("solve limits: the job's deadline and cancel flag stop the NMPC's solve", "[daemon][deadline]") {
  Fixture f;
  // Unlimited (the job's deadline 10 s away): how many evaluations the cold solve takes.
  f.solve(runtime::now_ns() + 10 * runtime::kNsPerSec, false);
  const long full = f.nmpc->last_solve().evaluations;
  INFO("unlimited cold solve: " << full << " evaluations");
  REQUIRE(full >= 12);  // room to tell a stopped solve (<= 4) from a full one
  // The deadline already passed: SLSQP is stopped at the first clock read (every 4 evaluations).
  Fixture g;
  const daemon::SolveAnswer late = g.solve(runtime::now_ns(), false);
  INFO("past deadline: " << g.nmpc->last_solve().evaluations << " evaluations");
  CHECK(g.nmpc->last_solve().evaluations <= 4);
  CHECK((late.flags & control::kTimeBudget) != 0);
  CHECK(late.plan.status == daemon::supervisor::PlanStatus::Ok);  // the best feasible point: applied
  // The cancel flag raised (the worker's miss): the same, whatever the deadline.
  Fixture h;
  const daemon::SolveAnswer cancelled = h.solve(runtime::now_ns() + 10 * runtime::kNsPerSec, true);
  INFO("cancelled: " << h.nmpc->last_solve().evaluations << " evaluations");
  CHECK(h.nmpc->last_solve().evaluations <= 4);
  CHECK((cancelled.flags & control::kTimeBudget) != 0);
  // The limit was that step's only: the NMPC stepped directly (no new limit set) runs unlimited.
  control::Measurement m;
  m.top_drive_speed = 7.0;
  m.torque = 4148;
  h.nmpc->reset(m, 7.0, 7.0);
  const control::Command next = h.nmpc->step(m, 0.0);
  CHECK(h.nmpc->last_solve().evaluations > 4);
  CHECK((next.flags & control::kTimeBudget) == 0);
}
