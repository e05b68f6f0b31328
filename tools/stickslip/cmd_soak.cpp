// `stickslip soak --duration D`: plant_sim and stickslipd in real time on vcan for D, the driller
// panel cycling the controller through its work (disable/stick-slip/cure, target steps, a WOB
// step), then per-episode KPIs, the safety guarantees, misses by cause, FAULT episodes with their
// reason and the timing figures (tools/hil/include/stickslip/hil/soak.hpp). Deadline misses are
// judged against `--max-misses` (default 0, the goal; -1 reports them only). The harness is tools/hil.
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "command.hpp"
#include "machine.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/hil/soak.hpp"
#include "stickslip/hil/vcan.hpp"
#include "well_options.hpp"

namespace stickslip::cli {
namespace {

constexpr const char* kLoadedEnv = "STICKSLIP_SOAK_LOADED";

struct Args {
  hil::SoakOptions o;
  bool skip_if_loaded = false;
  double wait_for_idle = 0;  // s, with --skip-if-loaded
};

void run(Args a) {
  if (!(a.o.duration >= hil::kSoakMinDuration))
    throw InputError("--duration", "must be at least " + std::to_string(static_cast<int>(hil::kSoakMinDuration)) +
                                       " s (the first episode of the cycle, the cure, ends 15 s in)");
  if (a.o.max_cure_s < 0) throw InputError("--max-cure", "must be > 0 s (or 0: the well's goal)");
  if (a.o.rop != 0 && a.o.rop < 0.1) throw InputError("--rop", std::to_string(a.o.rop) + " m/h; give 0 (no drilling) or 0.1 to 500");
  if (a.o.rop == 0 && a.o.time_compression != 1)
    throw InputError("--time-compression", "only with --rop (nothing is drilled without it)");
  // A deadline check means nothing on a machine that is already saturated: the soak runs all the
  // same and judges the guarantees and the episodes, but over-limit misses are a skip (exit 77,
  // ctest's SKIP_RETURN_CODE) instead of a failure. Inside vcan the flag comes from outside.
  if (a.o.report_only) {  // the files are there: no vcan, no waiting
    a.o.host = describe_host();
    if (hil::run_soak(a.o) == hil::SoakOutcome::Skipped) std::exit(77);
    return;
  }
  a.o.well = hil::resolve_rig_well(a.o.well);  // before vcan: a missing or stale artifact says so at once
  if (a.skip_if_loaded && !hil::inside_vcan() && !hil::wait_until_idle(a.wait_for_idle))
    setenv(kLoadedEnv, "1", 1);
  if (!hil::inside_vcan()) {
    const int rc = hil::reexec_in_vcan(a.o.duration + 180, describe_host());
    if (rc != 0) throw std::runtime_error("soak failed (status " + std::to_string(rc) + ")");
    return;
  }
  a.o.host = describe_host();
  const char* loaded = std::getenv(kLoadedEnv);
  a.o.loaded = a.skip_if_loaded && loaded && std::string(loaded) == "1";
  if (hil::run_soak(a.o) == hil::SoakOutcome::Skipped) std::exit(77);
}

void setup(CLI::App& app) {
  auto* sub = app.add_subcommand("soak", "real-time soak on vcan: deadline misses, latency percentiles");
  auto a = std::make_shared<Args>();
  hil::SoakOptions& o = a->o;
  sub->add_option("--duration", o.duration, "seconds of real time")->required();
  sub->add_option("--controller", o.controller, "controller (default nmpc)");
  sub->add_option("--max-misses", o.max_misses, "fail if more deadline misses than this (default 0, the goal; -1: report them only)");
  sub->add_option("--max-solver-failures", o.max_solver_failures,
                  "fail if the solver answered with a failed status more often (default 0; -1: report only)");
  sub->add_option("--max-cure", o.max_cure_s,
                  "fail if an episode (cure, target step, WOB step) is not settled within this many "
                  "seconds of plant time (default: the well's goal, max(2 T1, 1.5 x commissioning's in-process cure); "
                  "each episode lasts it + 5 s)");
  sub->add_flag("--skip-if-loaded", a->skip_if_loaded,
                "if the 1-minute load average is above 0.75 per CPU, over-limit misses exit 77 "
                "(skipped) instead of failing; the guarantees and episodes are judged all the same");
  sub->add_option("--wait-for-idle", a->wait_for_idle,
                  "with --skip-if-loaded: wait up to this many seconds for the load to fall first");
  sub->add_option("--skip-if-stalled", o.skip_if_stalled_ms,
                  "with --max-misses: exit 77 (skipped) instead of failing on misses if plant_sim's "
                  "p99.9 loop lateness was over this many ms (the VM stalled)");
  sub->add_option("--inject-solver", o.inject_solver,
                  "test only: stickslipd --inject-solver KIND@T (hang|nan|slow|fail|...), to see the soak fail");
  sub->add_flag("--report-only", o.report_only,
                "judge the run already in --out again, without running (give the run's --duration "
                "and --controller; the machine is not judged loaded)");
  sub->add_option("--rop", o.rop, "drill as it happens: rate of penetration [m/h of rig time] (0: the depth stays)")
      ->check(CLI::Range(0.0, 500.0));
  sub->add_option("--time-compression", o.time_compression,
                  "rig seconds per simulated second while drilling (30 m/h x 60 = 0.5 m/s)")
      ->check(CLI::Range(1.0, 10000.0));
  sub->add_option("--fifo", o.fifo, "run stickslipd with SCHED_FIFO at this priority (+ mlockall)");
  add_well_options(*sub, o.well);
  sub->add_option("--daemon-config", o.daemon_config, "stickslipd's rig and daemon settings (default config/stickslipd.toml)")
      ->check(CLI::ExistingFile);
  sub->add_option("--plant-config", o.plant_config, "plant_sim's rig settings (default config/plant_sim.toml)")
      ->check(CLI::ExistingFile);
  sub->add_option("--out", o.out, "output directory (default out/soak)");
  sub->add_option("--json", o.json, "also write the JSON here");
  sub->add_option("--bin-dir", o.bin_dir, "where stickslipd and plant_sim are");
  sub->footer(
      "Runs inside tools/vcan-run for the duration plus start-up. The driller panel (plant_sim)\n"
      "repeats a cycle at the well's speeds: the law disabled (the driller's speed 3 rad/s, then the\n"
      "cure target: stick-slip builds), enabled (the cure), targets to a stable speed, the range's\n"
      "top and bottom and back (7 -> 10 -> 15 -> 5 -> 7 on thesis-1200m, 60 s with --max-cure 4),\n"
      "WOB +30 %; its scenario is\n"
      "OUT/soak_scenario.toml. The report has each kind of episode's settle times and the worst\n"
      "episode, the safety guarantees, misses by cause, FAULT episodes with their reason, and the\n"
      "percentiles and histograms of loop lateness, solve time and status-to-setpoint latency.\n\n"
      "Examples (from the repository root, after `stickslip commission WELL --out out/commission/NAME`):\n"
      "  build/tools/stickslip soak --well config/thesis-1200m.toml --duration 120 --out out/soak\n"
      "  build/tools/stickslip soak --well config/deviated-3000m.toml --duration 600 --fifo 40 --out out/soak-deviated\n"
      "  build/tools/stickslip soak --well config/thesis-1200m.toml --duration 120 --controller nmpc --max-misses -1 \\\n"
      "      --fifo 40 --artifact build/tests/system/vcan/commission --bin-dir build/bin\n"
      "  build/tools/stickslip soak --well config/thesis-1200m.toml --duration 3600 --controller nmpc --fifo 40 --json soak.json\n"
      "  build/tools/stickslip soak --well config/thesis-1200m.toml --duration 120 --fifo 40 --inject-solver fail@0   # must fail\n"
      "  build/tools/stickslip soak --well config/thesis-1200m.toml --duration 3600 --report-only --out out/soak   # judge it again\n"
      "  build/tools/stickslip soak --well config/thesis-1200m.toml --duration 600 --controller softspeed --out out/soak-softspeed\n"
      "  build/tools/stickslip soak --well config/thesis-1200m.toml --artifact out/bank --duration 3600 --rop 30 \\\n"
      "      --time-compression 12 --out out/soak-drilling   # drilling 1204 -> 1564 m on a bank (commission --depths 1400,1600)");
  sub->callback([a] { run(*a); });
}

}  // namespace
STICKSLIP_COMMAND(setup);
}  // namespace stickslip::cli
