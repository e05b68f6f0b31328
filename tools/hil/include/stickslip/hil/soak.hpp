#pragma once
// `stickslip soak`: plant_sim and stickslipd in real time on vcan0 for a duration, then the
// timing figures: deadline misses, loop lateness, solve time and status-to-setpoint latency
// percentiles with histograms, frames lost (alive-counter gaps in the candump log), worst
// lateness; plant_sim's own lateness too.
#include <string>

namespace stickslip::hil {

struct SoakOptions {
  double duration = 60;
  std::string controller = "nmpc", out = "out/soak", json, bin_dir;
  std::string daemon_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/stickslipd.toml";
  std::string plant_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/plant_sim.toml";
  double speed = 7.0;
  long max_misses = -1;           // < 0: misses are reported, not judged
  int fifo = 0;                   // SCHED_FIFO priority for stickslipd (0: none)
  double skip_if_stalled_ms = 0;  // 0: off
  std::string host;               // the machine's description, for the report
};

enum class SoakOutcome { Passed, Skipped };

// A deadline check means nothing on a machine that is already saturated. Waits up to wait_s for
// the 1-minute load average to fall below 0.75 per CPU; false (saying so) if it does not.
bool wait_until_idle(double wait_s);
// Inside vcan: the run, the report on stdout and OUT/soak.json. Throws std::runtime_error when
// the setpoint guarantee, the solver heap or --max-misses fails; Skipped when the misses are
// the VM's (it stalled), not stickslipd's.
SoakOutcome run_soak(const SoakOptions& o);

}  // namespace stickslip::hil
