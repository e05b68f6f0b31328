// `stickslip tune CONTROLLER CONFIG`: a baseline's own parameters searched over eval's main
// scenario set with NLopt's derivative-free methods; writes the tuned controllers TOML, a report
// and the search's history and plot (tools/tune, stickslip/tune/tune.hpp).
#include <cstdio>
#include <iterator>
#include <filesystem>
#include <sstream>

#include "command.hpp"
#include "machine.hpp"
#include "plot.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/tune/tune.hpp"

namespace stickslip::cli {
namespace {
namespace fs = std::filesystem;

struct Args {
  Args() {
    o.controllers = std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml";
    o.scenarios.slews = {10};
  }
  tune::TuneOptions o;
  bool plots = true;
  double delay_ms = 0;
};

// The settings tune started from, as the tuned layer names its base: a path from the output
// folder where both are in one tree (out/tune/X -> ../../config/controllers.toml), else absolute.
std::string base_path(const fs::path& controllers, const fs::path& out) {
  const fs::path from = fs::weakly_canonical(controllers), dir = fs::weakly_canonical(out);
  const bool one_tree = std::distance(from.begin(), from.end()) > 1 &&
                        std::distance(dir.begin(), dir.end()) > 1 &&
                        *std::next(from.begin()) == *std::next(dir.begin());
  return (one_tree ? from.lexically_relative(dir) : from).generic_string();
}

std::string history_csv(const tune::TuneResult& r) {
  std::ostringstream c;
  c << "evaluation,phase,estimate_period,cost";
  for (const auto& p : r.space.params) c << "," << p.key;
  c << "\n";
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    const auto& h = r.history[i];
    c << i + 1 << "," << h.phase << "," << (h.estimate_period ? 1 : 0) << "," << h.cost;
    for (double v : h.x) c << "," << v;
    c << "\n";
  }
  return c.str();
}

void run(Args& a) {
  tune::TuneOptions& o = a.o;
  if (o.out.empty()) o.out = "out/tune/" + o.controller;
  o.sensor_delay = o.actuation_delay = 0.5e-3 * a.delay_ms;
  o.host = describe_host();
  const ConfigDoc from = ConfigDoc::load_layered(o.controllers);  // before the search: a bad file fails now
  const tune::TuneResult r = tune::tune(o);
  const fs::path out = o.out;
  fs::create_directories(out);
  const std::string base = base_path(o.controllers, out);
  write_file_atomic(out / "controllers.toml", tune::tuned_layer(from, base, r));
  write_file_atomic(out / "report.md", tune::report_markdown(o, r));
  write_file_atomic(out / "history.csv", history_csv(r));
  std::printf("%s", tune::report_markdown(o, r).c_str());
  std::printf("\nwrote %s/controllers.toml (tuned), report.md, history.csv%s\n", out.c_str(),
              a.plots ? ", search.png" : "");
  if (a.plots) run_plot_script("tools/tune/plot_tune.py", shell_quote(out.string()));
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  tune::TuneOptions& o = a->o;
  auto* sub = app.add_subcommand("tune", "search a baseline's parameters over the main scenarios (NLopt DIRECT-L + BOBYQA)");
  sub->add_option("CONTROLLER", o.controller, "softspeed, impedance or linear-mpc")->required();
  add_config(*sub, o.config);
  sub->add_option("--artifact", o.artifact,
                  "commissioning artifact (file or the directory of `stickslip commission --out`); linear-mpc needs it");
  sub->add_option("--controllers", o.controllers, "controller settings to start from (TOML)")
      ->check(CLI::ExistingFile);
  sub->add_option("--keep", o.keep, "parameters to leave at their shipped values (not searched)");
  sub->add_option("--out", o.out, "directory for controllers.toml, report.md, history.csv, search.png (default out/tune/CONTROLLER)");
  sub->add_option("--slews", o.scenarios.slews, "slew limits of the main set [rad/s^2]")->default_str("10");
  sub->add_option("--global-evals", o.global_evals, "DIRECT-L evaluations (each runs every scenario)")->default_str("60");
  sub->add_option("--local-evals", o.local_evals, "BOBYQA evaluations from DIRECT-L's best")->default_str("25");
  sub->add_option("--delay", a->delay_ms, "the rig's loop delay [ms], as `eval --delay`");
  sub->add_flag("!--no-plots", a->plots, "do not draw search.png");
  sub->footer(
      "Examples:\n"
      "  stickslip tune softspeed config/thesis-1200m.toml --out out/tune/softspeed\n"
      "  stickslip tune impedance config/thesis-1200m.toml --global-evals 40 --local-evals 15\n"
      "  stickslip commission config/thesis-1200m.toml --out out/commission/thesis-1200m\n"
      "  stickslip tune linear-mpc config/thesis-1200m.toml --artifact out/commission/thesis-1200m "
      "--out out/tune/linear-mpc --global-evals 150 --local-evals 50\n"
      "  stickslip tune linear-mpc config/thesis-1200m.toml --artifact out/commission/thesis-1200m "
      "--keep q_torque q_wave   # the thesis's cost: bit-speed error and moves only\n"
      "  stickslip eval config/thesis-1200m.toml --controllers out/tune/softspeed/controllers.toml "
      "--only softspeed --slews 10");
  sub->callback([a] { run(*a); });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
