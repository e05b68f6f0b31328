// `stickslip soak --duration D`: plant_sim and stickslipd in real time on vcan for D, then the
// timing figures: deadline misses, loop lateness, solve time and status-to-setpoint latency
// percentiles with histograms, frames lost (alive-counter gaps in the candump log), worst
// lateness; plant_sim's own lateness too. `--max-misses N` makes it a pass/fail check. The
// harness is tools/hil.
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "command.hpp"
#include "machine.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/hil/soak.hpp"
#include "stickslip/hil/vcan.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  hil::SoakOptions o;
  bool skip_if_loaded = false;
  double wait_for_idle = 0;  // s, with --skip-if-loaded
};

void run(Args a) {
  if (!(a.o.duration > 0)) throw InputError("--duration", "must be > 0");
  // A deadline check means nothing on a machine that is already saturated: skip (exit 77,
  // ctest's SKIP_RETURN_CODE) instead of failing.
  if (a.skip_if_loaded && !hil::inside_vcan() && !hil::wait_until_idle(a.wait_for_idle)) std::exit(77);
  if (!hil::inside_vcan()) {
    const int rc = hil::reexec_in_vcan(a.o.duration + 180, describe_host());
    if (rc != 0) throw std::runtime_error("soak failed (status " + std::to_string(rc) + ")");
    return;
  }
  a.o.host = describe_host();
  if (hil::run_soak(a.o) == hil::SoakOutcome::Skipped) std::exit(77);
}

void setup(CLI::App& app) {
  auto* sub = app.add_subcommand("soak", "real-time soak on vcan: deadline misses, latency percentiles");
  auto a = std::make_shared<Args>();
  hil::SoakOptions& o = a->o;
  sub->add_option("--duration", o.duration, "seconds of real time")->required();
  sub->add_option("--controller", o.controller, "controller (default nmpc)");
  sub->add_option("--speed", o.speed, "target and start speed [rad/s] (default 7)");
  sub->add_option("--max-misses", o.max_misses, "fail if more deadline misses than this");
  sub->add_flag("--skip-if-loaded", a->skip_if_loaded,
                "exit 77 (skipped) if the 1-minute load average is above 0.75 per CPU");
  sub->add_option("--wait-for-idle", a->wait_for_idle,
                  "with --skip-if-loaded: wait up to this many seconds for the load to fall first");
  sub->add_option("--skip-if-stalled", o.skip_if_stalled_ms,
                  "with --max-misses: exit 77 (skipped) instead of failing on misses if plant_sim's "
                  "p99.9 loop lateness was over this many ms (the VM stalled)");
  sub->add_option("--fifo", o.fifo, "run stickslipd with SCHED_FIFO at this priority (+ mlockall)");
  sub->add_option("--daemon-config", o.daemon_config, "stickslipd config")->check(CLI::ExistingFile);
  sub->add_option("--plant-config", o.plant_config, "plant_sim config")->check(CLI::ExistingFile);
  sub->add_option("--out", o.out, "output directory (default out/soak)");
  sub->add_option("--json", o.json, "also write the JSON here");
  sub->add_option("--bin-dir", o.bin_dir, "where stickslipd and plant_sim are");
  sub->footer(
      "Runs inside tools/vcan-run for the duration plus start-up; the report has the percentiles\n"
      "and histograms of loop lateness, solve time and status-to-setpoint latency.\n\n"
      "Examples (from the repository root, after `stickslip commission` wrote the model):\n"
      "  build/tools/stickslip soak --duration 60 --out out/soak\n"
      "  build/tools/stickslip soak --duration 120 --controller nmpc --max-misses 300 \\\n"
      "      --daemon-config build/tests/system/vcan/stickslipd.toml --bin-dir build/bin\n"
      "  build/tools/stickslip soak --duration 3600 --controller softspeed --speed 10 --json soak.json");
  sub->callback([a] { run(*a); });
}

}  // namespace
STICKSLIP_COMMAND(setup);
}  // namespace stickslip::cli
