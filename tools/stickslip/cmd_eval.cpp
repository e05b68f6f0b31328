// `stickslip eval`: every controller on the full-order plant through the issue-4 scenarios
// (cure, steps 7->10 and 10->15 at two slew limits, the slew sweep, robustness cases, the cure
// at ten switch-on phases); prints one
// table, writes CSV traces, a JSON summary and PNG plots (tools/eval/plot_eval.py).
// The runs and their summaries are tools/eval (stickslip/eval/evaluation.hpp).
#include "command.hpp"
#include "plot.hpp"
#include "stickslip/eval/evaluation.hpp"
#include "stickslip/eval/scenario_sets.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  Args() { eval.controllers = std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml"; }
  eval::EvalOptions eval;
  bool plots = true;
  double delay_ms = 0, sensor_ms = -1, actuation_ms = -1;
};

// --delay splits evenly; --sensor-delay / --actuation-delay set one side each.
void set_delays(Args& a) {
  a.eval.sensor_delay = 1e-3 * (a.sensor_ms >= 0 ? a.sensor_ms : 0.5 * a.delay_ms);
  a.eval.actuation_delay = 1e-3 * (a.actuation_ms >= 0 ? a.actuation_ms : 0.5 * a.delay_ms);
}

void run(Args& a) {
  set_delays(a);
  eval::evaluate(a.eval);
  if (!a.eval.out.empty() && a.plots) run_plot_script("tools/eval/plot_eval.py", shell_quote(a.eval.out));
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  eval::EvalOptions& o = a->eval;
  auto* sub = app.add_subcommand(
      "eval", "run every controller through the issue-4 scenarios on the full-order plant");
  add_config(*sub, o.config);
  sub->add_option("--controllers", o.controllers, "controller settings (TOML)")
      ->check(CLI::ExistingFile);
  sub->add_option("--artifact", o.artifact,
                  "commissioning artifact (file or the directory of `stickslip commission --out`); "
                  "without it the MPCs are skipped");
  sub->add_option("--only", o.only, "controllers to run (stiff-pi softspeed impedance linear-mpc nmpc)");
  sub->add_option("--set", o.scenarios.sets, "scenario sets: main sweep robust phases model-error all")
      ->default_str("main")
      ->check(CLI::IsMember(eval::scenario_set_names()));
  sub->add_option("--slews", o.scenarios.slews, "slew limits of the main set [rad/s^2]")->default_str("10 1");
  sub->add_option("--sweep", o.scenarios.sweep, "slew limits of the sweep [rad/s^2]");
  sub->add_option("--t-end", o.scenarios.t_end, "minimum simulated time per run [s]");
  sub->add_option("--error-phase", o.scenarios.error_phase,
                  "the model-error set also switched on at this time [s] (the worst phase of the phase sweep)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--out", o.out, "directory for traces (CSV), summary.csv/json and plots");
  sub->add_option("--json", o.json, "write the summary as JSON");
  sub->add_flag("!--no-plots", a->plots, "do not draw PNGs");
  sub->add_option("--delay", a->delay_ms,
                  "total loop delay [ms], half sensor and half actuation (plant_sim's [rig] delays)");
  sub->add_option("--sensor-delay", a->sensor_ms, "status frames report the state this long before [ms]");
  sub->add_option("--actuation-delay", a->actuation_ms, "a setpoint takes effect this long after it is sent [ms]");
  sub->add_flag("!--no-delay-compensation", o.compensate,
                "the MPCs keep their configured [controller] delay instead of the rig's");
  sub->add_flag("--guarded", o.guarded,
                "the MPCs behind stickslipd's speed guard, as the daemon runs them: a stall or runaway "
                "of more than 1 s hands over to --guard-baseline");
  sub->add_option("--guard-baseline", o.guard_baseline, "the baseline the guard falls back to (default impedance)");
  sub->add_option("--solve-time", o.solve_time,
                  "the MPCs' solve budget [s] in place of max_time (runs are lockstep: 0.1 makes "
                  "the figures independent of the machine's load); 0: the config's");
  sub->footer(
      "Examples:\n"
      "  stickslip commission config/thesis-1200m.toml --out build/thesis-artifact\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --set all "
      "--out docs/eval\n"
      "  stickslip eval config/thesis-1200m.toml --only impedance softspeed --set sweep\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --set phases\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --only nmpc "
      "--slews 10 --json nmpc.json\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --set main robust "
      "--slews 10 --controllers config/controllers-tuned-thesis-1200m.toml --solve-time 0.1\n"
      "  stickslip eval config/field-1200m.toml --set main robust\n"
      "  stickslip eval config/deviated-3000m.toml --artifact DIR --set robust --slews 10 --guarded\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --only nmpc "
      "--slews 10 --delay 40\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --slews 10 "
      "--delay 40 --no-delay-compensation");
  sub->callback([a] { run(*a); });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
