// `stickslip hil SCENARIO...`: hardware-in-the-loop style runs on a real vcan. Brings up vcan0
// (tools/vcan-run: a private network namespace, or the user-mode-linux kernel where the host
// has no CAN), starts plant_sim and stickslipd as separate processes, runs each scenario for
// each controller, collects the candump log, both processes' own bus logs (checked against it)
// and both telemetry files, and writes the same KPI table, trace CSVs, JSON and plots as
// `stickslip eval`. In lockstep (the default) it also runs the in-process `eval` of the same
// scenario and reports how far the bus run is from it. The harness is tools/hil.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "command.hpp"
#include "machine.hpp"
#include "plot.hpp"
#include "stickslip/hil/hil_run.hpp"
#include "stickslip/hil/vcan.hpp"
#include "well_options.hpp"

namespace fs = std::filesystem;

namespace stickslip::cli {
namespace {

// One figure per scenario: bit speed and setpoint of every controller (HIL).
void plot_scenarios(const hil::HilOptions& o) {
  const fs::path out = o.out;
  for (const auto& sf : o.scenarios) {
    const std::string stem = fs::path(sf).stem().string();
    std::string files, labels;
    for (const auto& tf : fs::directory_iterator(out / "traces")) {
      const std::string n = tf.path().filename().string();
      if (n.rfind(stem + "_", 0) != 0 || n.find("_eval") != std::string::npos) continue;
      files += (files.empty() ? "" : ",") + tf.path().string();
      labels += " --label " + shell_quote(n.substr(stem.size() + 1, n.size() - stem.size() - 5));
    }
    if (files.empty()) continue;
    run_plot_script("plot_timeseries.py",
                    shell_quote(files) + " " + shell_quote((out / (stem + ".png")).string()) +
                        " --title " + shell_quote("HIL " + stem) +
                        " --panel 'bit_speed:rad/s' --panel 'setpoint:rad/s'" + labels);
  }
}

void run(hil::HilOptions o, bool plots) {
  o.well = hil::resolve_rig_well(o.well);  // before vcan: a missing or stale artifact says so at once
  hil::check_hil_options(o);
  if (!hil::inside_vcan()) {
    const int rc = hil::reexec_in_vcan(o.timeout * o.repeat + 120, describe_host());
    if (rc != 0) throw std::runtime_error("hil run failed inside tools/vcan-run (status " + std::to_string(rc) + ")");
    return;
  }
  o.host = describe_host();
  const hil::HilVerdict v = hil::run_hil(o);
  if (plots) plot_scenarios(o);
  std::printf("wrote %s/summary.csv, summary.json, traces/, runs/ (bus.log, <process>.bus.log, telemetry.csv, truth.csv)\n",
              o.out.c_str());
  if (v == hil::HilVerdict::Failed)
    throw std::runtime_error("hil: a run failed, broke the setpoint invariant or left the tolerance");
  if (v == hil::HilVerdict::Excused) {
    std::fprintf(stderr, "hil: skipped (exit 77): a real-time timing verdict was excused by --excuse-misses\n");
    std::exit(77);
  }
}

struct Args {
  hil::HilOptions o;
  bool plots = true;
};

void setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "hil", "HIL runs on vcan: plant_sim and stickslipd as processes, KPIs as `eval`");
  auto a = std::make_shared<Args>();
  hil::HilOptions& o = a->o;
  sub->add_option("SCENARIO", o.scenarios, "scenario files (config/scenarios/*.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--controller", o.controllers,
                  "controller(s) to run (default: the scenario's); repeat or comma-separate")
      ->delimiter(',');
  add_well_options(*sub, o.well);
  sub->add_option("--daemon-config", o.daemon_config, "stickslipd's rig and daemon settings (default config/stickslipd.toml)")
      ->check(CLI::ExistingFile);
  sub->add_option("--plant-config", o.plant_config, "plant_sim's rig settings (default config/plant_sim.toml)")
      ->check(CLI::ExistingFile);
  sub->add_option("--out", o.out, "output directory (default out/hil)");
  sub->add_option("--json", o.json, "also write the JSON summary here");
  sub->add_option("--bin-dir", o.bin_dir, "where stickslipd and plant_sim are (default: the build's bin/)");
  sub->add_flag("--realtime", o.realtime,
                "real time instead of lockstep; reports the loop delay measured (plant time, p50/p99)");
  sub->add_flag("--compare-lockstep", o.compare_lockstep,
                "real time: also run eval in process replaying the run (the controller at the daemon's ticks, on "
                "the frames they read, each predicting over its delay; traces/<run>_eval_ticks.csv); fail if "
                "the bit speed is further than --tolerance from it (and, if given, the settle times by more "
                "than --settle-tolerance)");
  sub->add_option("--settle-tolerance", o.settle_tolerance,
                  "with --compare-lockstep: also fail if |settle (real time) - settle (eval)| exceeds this [s] "
                  "(default: not judged)");
  sub->add_option("--repeat", o.repeat, "run each scenario and controller this many times (runs/<run>_rN)");
  sub->add_option("--tolerance", o.tolerance,
                  "max |bit speed HIL - eval| allowed [rad/s] (default 0.05; lockstep, and real time with "
                  "--compare-lockstep)");
  sub->add_flag("--trace-only", o.trace_only,
                "lockstep: fail unless the bit-speed trace is within --tolerance (no KPI fallback)");
  sub->add_flag("!--no-plots", a->plots, "skip the PNG plots");
  sub->add_flag("!--no-compare", o.compare, "skip the in-process eval comparison");
  sub->add_option("--timeout", o.timeout, "per run [s]");
  sub->add_option("--excuse-misses", o.excuse_misses,
                  "real time: a run with more solver misses than this has its settle and trace verdicts "
                  "excused (exit 77 if that is all that failed); its guarantees are always checked");
  sub->add_option("--max-settle", o.max_settle,
                  "fail a run that settles later than this [s] after its switch-on or step (or never)");
  sub->add_option("--delay", o.delay_ms,
                  "rig loop delay [ms], half sensor, half actuation; the MPCs are told it");
  sub->add_flag("!--no-delay-compensation", o.compensate,
                "the MPCs predict as if there were no loop delay (stickslipd --no-delay-compensation)");
  sub->add_option("--model-error", o.model_error,
                  "plant_sim runs a plant unlike the well, KEY=VALUE[,...] (length, stiffness, wall_mu, bit_mu, "
                  "bit_p, wob, sensor_bias, sensor_gain, drive_gain, drive_inertia); eval, compared with, runs the same");
  sub->add_option("--inject-solver", o.inject_solver,
                  "test only: stickslipd --inject-solver SPEC (e.g. stall@+1: every plan 0 rad/s from 1 s after "
                  "engaging; needs --no-compare)");
  sub->add_option("--expect-guard", o.expect_guard,
                  "stall|runaway: pass only if the speed guard trips so and the baseline takes over within its "
                  "hold + one period (default: any trip fails the run)");
  sub->add_option("--wrap-daemon", o.wrap_daemon,
                  "run stickslipd under this command, e.g. \"valgrind --error-exitcode=99\" (lockstep only: no deadlines)");
  sub->footer(
      "Examples (from the repository root, after `stickslip commission WELL --out out/commission/NAME`):\n"
      "  build/tools/stickslip hil config/scenarios/cure.toml --well config/thesis-1200m.toml --controller nmpc,softspeed\n"
      "  build/tools/stickslip hil config/scenarios/cure.toml --well config/deviated-3000m.toml \\\n"
      "      --artifact out/commission/deviated-3000m --controller nmpc --out out/hil-deviated\n"
      "  build/tools/stickslip hil config/scenarios/step-7-10.toml --well config/thesis-1200m.toml --controller nmpc "
      "--trace-only --tolerance 0.01\n"
      "  build/tools/stickslip hil config/scenarios/step-10-15.toml --well config/thesis-1200m.toml --realtime --controller nmpc\n"
      "  build/tools/stickslip hil config/scenarios/cure.toml --well config/thesis-1200m.toml --controller nmpc --delay 40   "
      "(lockstep with a 40 ms rig delay)\n"
      "  build/tools/stickslip hil config/scenarios/cure.toml --well config/thesis-1200m.toml --controller nmpc --realtime "
      "--no-delay-compensation\n"
      "  build/tools/stickslip hil config/scenarios/cure.toml --well config/thesis-1200m.toml --controller nmpc,impedance "
      "--model-error length=1.3   (the string 30 % longer than the model)\n"
      "  build/tools/stickslip hil tests/system/scenarios/cure-short.toml --well config/thesis-1200m.toml --controller nmpc \\\n"
      "      --realtime --compare-lockstep --max-settle 1.5   (real time against eval replaying its ticks; ctest "
      "daemon_hil_realtime)\n"
      "  build/tools/stickslip hil tests/system/scenarios/cure-short.toml --well config/thesis-1200m.toml --controller nmpc "
      "--realtime --repeat 10 --json rt.json\n"
      "  tools/hil/rt_cure_runs.sh 10   (the cure 10 times with, 10 without the delay compensation: "
      "the table of docs/journal.md, 2026-12-20)\n"
      "  build/tools/stickslip hil tests/system/scenarios/guard.toml --well config/thesis-1200m.toml --controller nmpc \\\n"
      "      --no-compare --inject-solver stall@+1 --expect-guard stall   (a forced stall: ctest daemon_hil_guard_stall)\n"
      "  build/tools/stickslip hil config/scenarios/step-7-10.toml --controller softspeed,nmpc --well config/thesis-1200m.toml \\\n"
      "      --artifact build/tests/system/vcan/commission --bin-dir build/bin --no-plots");
  sub->callback([a] { run(a->o, a->plots); });
}

}  // namespace
STICKSLIP_COMMAND(setup);
}  // namespace stickslip::cli
