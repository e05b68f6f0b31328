// `stickslip commission`: a well's config -> validated reduced-model artifact, report and plots;
// then the controllers in closed loop (tools/qualify): tuned for the well, proven on the
// full-order plant, the well's default law, into the same directory.
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "command.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/reduction/bank.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/floor/floor.hpp"
#include "stickslip/qualify/qualify.hpp"
#include "stickslip/reduction/commission.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  std::string config, out, json, depths;
  std::string controllers = std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml";
  bool bank = false;  // --depths given (even empty: refused by parse_depths)
  bool quiet = false, no_plots = false;
  bool closed_loop = true, floor = false;
  qualify::QualifyOptions q;
};

// The physical floor of the main cases (tools/floor), warm-started from the fastest of every
// controller shipped and tuned (the directory's artifact and controllers.toml, just written).
void add_floor(const Args& a, const std::string& dir, qualify::QualifyResult& q) {
  floor::FloorOptions fo;
  fo.config = a.config;
  fo.controllers = a.controllers;
  fo.artifact = dir;
  fo.tuned = dir + "/controllers.toml";
  fo.scenarios.sets = {"main"};
  fo.scenarios.slews = {a.q.slew};
  fo.solve_time = a.q.solve_time;
  const floor::FloorReport fr = floor::compute_floor(fo, [&](const std::string& line, bool detail) {
    if (!a.quiet && !detail) std::fprintf(stderr, "floor: %s\n", line.c_str());
  });
  for (const auto& c : fr.cases) q.floor.emplace_back(c.job.spec.name, c.oracle.run.kpi.settle);
  char note[200];
  std::snprintf(note, sizeof note,
                "the best top-drive profile found for the full plant from the same switch-on state "
                "(`stickslip floor`, %.0f s CPU; DIR/floor.md)", fr.cpu_seconds);
  q.floor_note = note;
  write_file_atomic(dir + "/floor.md", floor::report_markdown(fo, fr));
  write_file_atomic(dir + "/floor.json", floor::report_json(fo, fr));
}

// The closed-loop stage on the model just made: writes controllers.toml (every controller's
// settings for this well, the tuned ones and the default law) and closed_loop.md/json.
std::string closed_loop(const Args& a, const reduction::CommissionResult& r, const std::string& dir,
                        const reduction::Progress& progress) {
  const ConfigDoc doc = ConfigDoc::load(a.config);
  const plant::CheckedWell well = plant::load_checked_well(doc.root());
  const control::ControllerSettings shipped =
      control::load_well_settings(a.controllers, well.figures).settings;
  qualify::QualifyOptions o = a.q;
  o.quiet = a.quiet;
  o.progress = progress;
  qualify::QualifyResult q =
      qualify::qualify(well, plant::load_sim_options(doc.root()), r.artifact, shipped, o);
  control::ControllerSettings out = q.tuned;
  out.default_law = q.default_law;
  write_file_atomic(dir + "/controllers.toml",
                    "# The controllers of " + well.figures.name + ", commissioned in closed loop by "
                    "`stickslip commission` (closed_loop.md): " + a.controllers +
                    " derived for the well, each tuned one's best point in place; default law " +
                    q.default_law + ".\n" + control::controller_settings_toml(out));
  if (a.floor) add_floor(a, dir, q);
  write_file_atomic(dir + "/closed_loop.md", qualify::report_markdown(q));
  write_file_atomic(dir + "/closed_loop.json", qualify::report_json(q));
  char b[1024];
  std::snprintf(b, sizeof b, "%-30s %s (%s)\n%-30s %.1f s wall, %.1f s CPU; %s/closed_loop.md, controllers.toml\n",
                "default law", q.default_law.c_str(), q.default_reason.c_str(), "closed loop", q.seconds,
                q.cpu_seconds, a.out.c_str());
  return b;
}

void run_bank(const Args& a, const reduction::Progress& progress) {
  if (!a.json.empty())
    throw InputError("--json", "not with --depths: each depth's commission.json is in its directory");
  const std::vector<double> depths = reduction::parse_depths(a.depths);  // before any work
  const reduction::BankResult b = reduction::commission_bank(a.config, depths, progress);
  if (!a.quiet && ::isatty(2)) std::fprintf(stderr, "\n");
  AtomicDir dir(a.out);
  std::string warn;
  const bool plots = reduction::write_bank_outputs(b, dir.staging().string(), &warn, !a.no_plots);
  dir.commit();
  if (!plots) std::fprintf(stderr, "stickslip: warning: %s\n", warn.c_str());
  std::printf("%-10s %-14s %6s %6s %12s %10s\n", "depth [m]", "directory", "states", "order",
              "period [s]", "fit [%]");
  const model::Bank idx = reduction::bank_index(b);
  for (size_t i = 0; i < idx.models.size(); ++i) {
    const auto& e = idx.models[i];
    std::printf("%-10.0f %-14s %6d %6d %12.2f %10.1f\n", e.depth, e.dir.c_str(),
                b.members[i].result.full_order, e.order, e.period, e.fit);
  }
  std::printf("%-30s %.1f s wall\n%-30s %s/%s (+ bank.md, one report.md per depth)\n", "total",
              b.total_seconds, "bank", a.out.c_str(), model::kBankFileName);
}

void run(const Args& a) {
  const bool tty = ::isatty(2);
  std::string last_stage;
  int last_total = 0;
  const auto bar = [](const std::string& stage, int done, int total) {
    const int width = 30;
    const int fill = total > 0 ? width * done / total : width;
    std::fprintf(stderr, "\r%-26s [%.*s%*s] %d/%d", stage.c_str(), fill,
                 "##############################", width - fill, "", done, total);
  };
  auto progress = [&](const std::string& stage, int done, int total) {
    if (a.quiet || (stage == last_stage && !tty)) return;
    if (!tty) {  // a log or a pipe: one line a stage, no bar redrawn into it
      std::fprintf(stderr, "commission: %s (%d)\n", stage.c_str(), total);
      last_stage = stage;
      return;
    }
    if (stage != last_stage) {  // the stage before is done: its bar full, on a line of its own
      if (!last_stage.empty()) {
        bar(last_stage, last_total, last_total);
        std::fprintf(stderr, "\n");
      }
      last_stage = stage;
    }
    last_total = total;
    bar(stage, done, total);
    std::fflush(stderr);
  };
  if (a.bank) return run_bank(a, progress);
  reduction::CommissionResult r = reduction::commission(a.config, progress);
  // everything is computed: write the directory atomically (a failure leaves no artifact)
  AtomicDir dir(a.out);
  std::string warn;
  const bool plots = reduction::write_outputs(r, dir.staging().string(), &warn, !a.no_plots);
  const std::string loop_summary = a.closed_loop ? closed_loop(a, r, dir.staging().string(), progress) : "";
  if (!a.quiet && tty) {  // the last stage done: its bar full, its line ended before any summary
    bar(last_stage, last_total, last_total);
    std::fprintf(stderr, "\n");
  }
  std::fputs(loop_summary.c_str(), stdout);
  dir.commit();
  if (!plots) std::fprintf(stderr, "stickslip: warning: %s\n", warn.c_str());
  if (!a.json.empty()) write_file_atomic(a.json, reduction::json_summary(r));
  const auto& art = r.artifact;
  std::printf("%-30s %s (%d states, hash %s)\n", "config", a.config.c_str(), r.full_order,
              art.config_hash.c_str());
  std::printf("%-30s %.3f rad/s (expected stick-slip period %.2f s)\n", "operating point",
              art.omega_op, r.expected_period);
  std::printf("%-30s", "Hankel values (empirical)");
  for (size_t i = 0; i < std::min<size_t>(8, r.hankel_empirical.size()); ++i)
    std::printf(" %.4g", r.hankel_empirical[i]);
  std::printf(" ...\n%-30s", "perturbation sizes [rad/s]");
  for (double s : art.sizes) std::printf(" %g", s);
  std::printf("\n%-30s %s, %d states\n", "reduced model", art.method.c_str(), art.nonlinear.order());
  const auto& m0 = r.models.at(0);
  for (const auto& c : m0.cases)
    std::printf("  %-40s fit %6.1f %%  bias %7.3f rad/s  SSI %.2f / %.2f\n", c.name.c_str(),
                c.fit_bit, c.bias_bit, c.ssi_full, c.ssi_red);
  std::printf("%-30s %d states at %.1f rad/s (%d unstable kept)\n", "linear MPC model",
              art.linear.order(), art.linear_omega, r.linear_unstable_kept);
  std::printf("%-30s %d simulations, %.2f s summed, %.2f s wall\n", "Gramian simulations",
              r.simulations, r.sim_seconds, r.gramian_wall);
  std::printf("%-30s %.2f s wall, %.2f s CPU (before plots; %d reduced-model runs)\n", "total",
              r.total_seconds, r.cpu_seconds, r.validation_sims);
  std::printf("%-30s %s/%s (+ report.md, plots)\n", "artifact", a.out.c_str(),
              model::kArtifactFileName);
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "commission",
      "reduce the string model by balancing empirical Gramians; validate; write the artifact");
  add_config(*sub, a->config);
  sub->add_option("--out", a->out, "output directory (replaced atomically)")->required();
  sub->add_option("--json", a->json, "also write the summary figures as JSON");
  sub->add_option("--depths", a->depths,
                  "a model bank over bit depth: FROM:TO:STEP or D1,D2,... [m] (the config's own "
                  "depth is added; docs/commissioning.md, \"Model bank\")");
  sub->add_flag("-q,--quiet", a->quiet, "no progress bar");
  sub->add_flag("--no-plots", a->no_plots, "write the numbers only (CSV, report), no PNG plots");
  sub->add_flag("!--no-closed-loop", a->closed_loop,
                "the model only: no tuning of the controllers for the well, no closed-loop report");
  sub->add_option("--controllers", a->controllers, "the controller settings to derive for the well and tune from")
      ->check(CLI::ExistingFile);
  sub->add_option("--global-evals", a->q.nmpc_global, "the NMPC's DIRECT-L evaluations (each baseline gets at least as many)");
  sub->add_option("--local-evals", a->q.nmpc_local, "the NMPC's BOBYQA evaluations (each baseline gets at least as many)");
  sub->add_option("--threads", a->q.threads, "closed-loop runs at a time");
  sub->add_flag("--floor", a->floor,
                "also the physical floor of the main cases (stickslip floor): NMPC / floor in the report");
  sub->footer(
      "Options of the reduction are in the config's [commission] table (docs/commissioning.md).\n"
      "Exit status: 0 the artifact is written; 2 a mistake in the input (named); 3 the well is refused\n"
      "(no stable steady state below the drive's top speed: no model to make); 1 another failure.\n"
      "Examples:\n"
      "  stickslip commission config/thesis-1200m.toml --out build/commission/thesis-1200m\n"
      "  stickslip commission config/deviated-3000m.toml --out out/commission/deviated-3000m --threads 2\n"
      "  stickslip commission config/field-1200m.toml --out out/commission/field-1200m --floor\n"
      "  stickslip commission config/thesis-1200m.toml --out /tmp/model-only --no-closed-loop\n"
      "  stickslip commission config/field-1200m.toml --out /tmp/field --json field.json\n"
      "  stickslip commission config/thesis-1200m.toml --depths 1000:3000:250 --out out/bank/thesis");
  sub->callback([a, sub] {
    a->bank = sub->count("--depths") > 0;
    run(*a);
  });
}
STICKSLIP_COMMAND(setup);

}  // namespace
}  // namespace stickslip::cli
