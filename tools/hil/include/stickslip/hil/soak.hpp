#pragma once
// `stickslip soak`: plant_sim and stickslipd in real time on vcan0 for a duration, with the
// driller panel cycling the controller through its work (tools/hil/src/soak_cycle.hpp: disable
// and stick-slip, enable and cure, target steps across the well's range (7 -> 10 -> 15 -> 5 -> 7
// on thesis-1200m), a WOB step, over and over). Then per-episode KPIs from plant_sim's truth (cure time distribution, worst episode),
// the safety guarantees per tick, misses by cause, FAULT episodes with their reason, and the
// timing figures: deadline misses, loop lateness, solve time and status-to-setpoint latency
// percentiles with histograms, frames lost (alive-counter gaps in the candump log), plant_sim's
// own lateness too.
#include <string>

#include "stickslip/hil/rig_well.hpp"

namespace stickslip::hil {

struct SoakOptions {
  double duration = 60;
  std::string controller = "nmpc", out = "out/soak", json, bin_dir;
  RigWell well;  // the well, its artifact (resolve_rig_well) and a controllers override
  std::string daemon_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/stickslipd.toml";
  std::string plant_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/plant_sim.toml";
  long max_misses = 0;            // the goal: no miss; < 0: misses are reported, not judged
  long max_solver_failures = 0;   // < 0: reported, not judged
  // An episode's settle time bound [s of plant time]; 0: the well's goal (well_goal.hpp). Each
  // episode lasts the bound + 5 s (the band's tail eval's settle time asks for).
  double max_cure_s = 0;
  int fifo = 0;                   // SCHED_FIFO priority for stickslipd (0: none)
  double skip_if_stalled_ms = 0;  // 0: off
  bool loaded = false;            // the machine was busy (--skip-if-loaded): timing not judged
  bool report_only = false;       // judge the run already in `out` again (no processes)
  std::string inject_solver;      // test only: stickslipd --inject-solver KIND@T
  // Drilling as it happens: the bit drills at rop m/h of rig time, time_compression rig seconds
  // per second, from the start; each cycle's disabled phase stops the top drive (a connection's
  // stop; the depth does not hold through it).
  double rop = 0, time_compression = 1;  // m/h (0: the depth stays), -
  std::string host;               // the machine's description, for the report
};

enum class SoakOutcome { Passed, Skipped };

// The shortest soak accepted: the first cure ends kBuild + hold into the cycle (15 s on
// thesis-1200m with the 4 s bound; longer on a well with a longer goal, whose shorter soak then
// has no episode to judge).
inline constexpr double kSoakMinDuration = 16.0;

// A deadline check means nothing on a machine that is already saturated. Waits up to wait_s for
// the 1-minute load average to fall below 0.75 per CPU; false (saying so) if it does not.
bool wait_until_idle(double wait_s);
// Inside vcan: the run, the report on stdout and OUT/soak.json. Throws std::runtime_error when
// a safety guarantee fails (an engaged tick without a setpoint, a setpoint while not engaged, an
// unexplained FAULT), an episode is not cured within max_cure_s, the solver failed more than
// max_solver_failures times, the solver heap or --max-misses fails; Skipped when only timing
// fails (the misses, or episodes late with deadline misses or late wake-ups in them) and the VM
// stalled or the machine was loaded: then it is theirs, not stickslipd's.
SoakOutcome run_soak(const SoakOptions& o);

}  // namespace stickslip::hil
