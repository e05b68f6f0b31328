// `stickslip bench nmpc`: wall time of the NMPC's step (estimator + SLSQP solve) at 50 Hz over
// the cure and step scenarios on the full-order plant: p50/p99/max, deadline misses, evaluations.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "command.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/scenario.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  std::string config, artifact, json;
  std::string controllers = std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml";
  std::vector<int> moves{0, 3, 30};  // 0: the grid of controllers.toml
  double horizon = 4.5;
  double slew = 10;
};

double pct(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

void run(const Args& a) {
  const ConfigDoc doc = ConfigDoc::load(a.config);
  const plant::Model pm = plant::load_model(doc.root());
  const plant::SimOptions so = plant::load_sim_options(doc.root());
  std::filesystem::path ap = a.artifact;
  if (std::filesystem::is_directory(ap)) ap /= model::kArtifactFileName;
  const model::Artifact art = model::load_artifact(ap, model::config_hash(pm));
  const control::ControllerSettings base = control::load_controller_settings(a.controllers);
  std::printf("NMPC step time (EKF update + SLSQP solve) on %s, reduced order %d, period %.0f ms, "
              "slew %g rad/s^2; scenarios cure, step 7-10, step 10-15\n",
              pm.name.c_str(), art.nonlinear.order(), 1e3 * base.period, a.slew);
  std::printf("  %-26s %8s %8s %8s | %8s %8s %8s %7s %9s\n", "grid", "p50_ms", "p99_ms",
              "max_ms", "cpu_p50", "cpu_p99", "cpu_max", "misses", "flagged%");
  JsonWriter j;
  j.begin_object().field("config", a.config).field("artifact", a.artifact);
  j.field("order", art.nonlinear.order()).field("period_s", base.period);
  j.key("grids").begin_array();
  for (int mv : a.moves) {
    control::ControllerSettings cs = base;
    if (mv > 0) cs.nmpc.blocks.assign(static_cast<size_t>(mv), a.horizon / mv);
    std::vector<double> times, cpu, evals;
    long misses = 0, budget = 0, ticks = 0;
    for (const auto& spec : {control::cure_scenario(a.slew), control::step_scenario(7, 10, a.slew),
                             control::step_scenario(10, 15, a.slew)}) {
      control::Nmpc* nm = nullptr;
      control::InternalModels im{&art.nonlinear, &art.linear};
      // The runner times each step; the factory keeps a handle for the solver statistics.
      auto factory = [&](const control::Limits& l) {
        auto c = control::make_controller("nmpc", cs, pm, im, l);
        nm = dynamic_cast<control::Nmpc*>(c.get());
        return c;
      };
      const auto r = control::run_scenario(pm, so, spec, factory, cs.omega_max);
      for (double s : r.step_seconds) {
        times.push_back(s);
        if (s > cs.period) ++misses;
      }
      cpu.insert(cpu.end(), r.step_cpu_seconds.begin(), r.step_cpu_seconds.end());
      ticks += static_cast<long>(r.step_seconds.size());
      budget += r.kpi.flagged;
      if (nm) evals.push_back(nm->last_solve().evaluations);
    }
    char name[64];
    std::snprintf(name, sizeof name, "%zu moves (%s)", cs.nmpc.blocks.size(),
                  mv > 0 ? "uniform" : "controllers.toml");
    const double p50 = pct(times, 0.5), p99 = pct(times, 0.99);
    const double mx = times.empty() ? 0 : *std::max_element(times.begin(), times.end());
    const double flagged = 100.0 * static_cast<double>(budget) / static_cast<double>(std::max(1L, ticks));
    const double c50 = pct(cpu, 0.5), c99 = pct(cpu, 0.99);
    const double cmx = cpu.empty() ? 0 : *std::max_element(cpu.begin(), cpu.end());
    std::printf("  %-26s %8.3f %8.3f %8.3f | %8.3f %8.3f %8.3f %7ld %9.1f\n", name, 1e3 * p50,
                1e3 * p99, 1e3 * mx, 1e3 * c50, 1e3 * c99, 1e3 * cmx, misses, flagged);
    j.begin_object()
        .field("grid", name)
        .field("moves", static_cast<long>(cs.nmpc.blocks.size()))
        .field("p50_s", p50)
        .field("p99_s", p99)
        .field("max_s", mx)
        .field("cpu_p50_s", c50)
        .field("cpu_p99_s", c99)
        .field("cpu_max_s", cmx)
        .field("deadline_misses", misses)
        .field("ticks", ticks)
        .field("flagged_percent", flagged)
        .end_object();
  }
  j.end_array().end_object();
  std::printf("  (wall and thread-CPU time of step(); misses: wall time longer than the period; "
              "flagged: ticks with a solver flag, e.g. the time budget max_time = %.1f ms)\n",
              1e3 * base.nmpc.max_time);
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) == 3) std::printf("  load average during the run: %.2f\n", load[0]);
  if (!a.json.empty()) write_file_atomic(a.json, j.str() + "\n");
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = group(app, "bench", "benchmarks (repeated runs, medians and percentiles)")
                  ->add_subcommand("nmpc", "NMPC solve time over the cure and step scenarios");
  add_config(*sub, a->config);
  sub->add_option("--artifact", a->artifact, "commissioning artifact (file or directory)")
      ->required();
  sub->add_option("--controllers", a->controllers, "controller settings (TOML)")
      ->check(CLI::ExistingFile);
  sub->add_option("--moves", a->moves,
                  "grids: number of uniform moves over --horizon (0: the grid of the settings)");
  sub->add_option("--horizon", a->horizon, "horizon of the uniform grids [s]");
  sub->add_option("--slew", a->slew, "slew limit [rad/s^2]");
  sub->add_option("--json", a->json, "write the figures as JSON");
  sub->footer(
      "Examples:\n"
      "  stickslip bench nmpc config/thesis-1200m.toml --artifact tests/control/data/thesis-1200m\n"
      "  stickslip bench nmpc config/thesis-1200m.toml --artifact build/thesis-artifact "
      "--moves 3 30 --json bench-nmpc.json");
  sub->callback([a] { run(*a); });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
