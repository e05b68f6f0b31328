#pragma once
// The soak's work (soak.cpp): a cycle of the driller panel's events repeated for the duration,
// written as a plant_sim scenario, and the episodes it makes, each judged from plant_sim's truth
// with eval's KPIs (compute_kpis: settle, overshoot, SSI, peak torque).
//
// One cycle (kBuild + 6 hold; 60 s on thesis-1200m with the 4 s bound), its speeds the well's
// (eval's well_targets: the cure target, a stable speed, the range's top and bottom):
//   the panel disables the law: the drive runs at the driller's own speed, kKickSpeed for kKick
//   s and then the cure target, with the nominal WOB; stick-slip builds (on thesis-1200m at
//   7 rad/s the steady state is unstable but, left alone, grows by only ~0.01 rad/s in 30 s, so
//   the driller's speed change is the kick). At kBuild the law is enabled and cures it  "cure at 7"
//   target cure -> stable, stable -> top, top -> low, low -> cure, each held `hold` s  "7 -> 10" ...
//   weight on bit +30 % at the cure target (as eval's WOB scenario), held `hold` s     "WOB +30 % at 7"
#include <string>
#include <vector>

#include "stickslip/eval/kpis.hpp"
#include "stickslip/eval/well_targets.hpp"
#include "stickslip/hil/logs.hpp"
#include "stickslip/hil/soak.hpp"

namespace stickslip::hil::soak {

// Seconds of plant time and rad/s. kBuild: disabled long enough for full stick-slip (measured
// on thesis-1200m with `stickslip sim --start steady --top-drive-speed 0:7,0.1:3,1:7`: bit speed
// 0.2..13 rad/s from the second second on).
inline constexpr double kBuild = 6.0, kKick = 1.0, kKickSpeed = 3.0, kWobStep = 0.3;
// The settle time eval's KPI needs in the +-5 % band at the end of an episode, after the bound.
inline constexpr double kBandTail = 5.0;

// The cycle's speeds and holds for a well.
struct Cycle {
  double cure = 7;                            // the cure target [rad/s]
  double steps[4] = {10.0, 15.0, 5.0, 7.0};   // the targets after it, the last back to the cure
  double hold = 9;                            // each episode [s]: the bound + kBandTail
  double seconds() const { return kBuild + 6 * hold; }
};
// From the well's targets and the episodes' settle bound [s].
Cycle well_cycle(const eval::WellTargets& t, double max_cure_s);

enum class Kind { Cure, Step, Wob };
const char* to_string(Kind k);

struct Episode {
  Kind kind = Kind::Cure;
  std::string label;      // "cure at 7", "7 -> 10", "WOB +30 % at 7"
  double t = 0, end = 0;  // plant time of its event and of the next one
  double r0 = 0, r = 0;   // target before and after [rad/s]
  int cycle = 0;
};

struct Schedule {
  Cycle cycle;
  std::vector<Episode> episodes;
  std::string scenario;  // the plant_sim scenario (TOML)
};
// The cycle repeated until `duration` (the last event before it), for `controller`;
// `wob_nominal` [N] is the well's weight on bit. With rop > 0 the scenario drills from the
// start ([drilling], rop m/h x time_compression) and each cycle's disabled phase stops the top
// drive for kKick s instead of slowing it to kKickSpeed: the stop of a connection, though the
// depth does not hold through it (the scenario has no connection_every).
Schedule make_schedule(double duration, const std::string& controller, double wob_nominal,
                       const Cycle& cycle = {}, double rop = 0, double time_compression = 1);

// One episode as it ran: its KPIs from the truth, and whether it can be judged.
struct EpisodeResult {
  Episode e;
  eval::Kpis kpi;
  bool complete = false;      // the truth covers the whole episode
  long fault_ticks = 0;       // stickslipd ticks in FAULT during it (the plant stalled)
  long ticks = 0, on_solver = 0;  // engaged ticks during it, and those the solver's plan drove
  long timing_ticks = 0;  // engaged ticks with a deadline miss or a late wake-up (the machine's)
  bool judged() const { return complete && fault_ticks == 0; }
  bool cured(double bound) const { return kpi.settle >= 0 && kpi.settle <= bound + 1e-9; }
};
// KPIs of every episode from plant_sim's truth (plant time); the rest is filled by the caller.
std::vector<EpisodeResult> episode_kpis(const Schedule& s, const Csv& truth);

}  // namespace stickslip::hil::soak
