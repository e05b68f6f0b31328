#pragma once
// `stickslip hil`: each scenario for each controller with plant_sim and stickslipd as processes
// on vcan0, the KPIs of `eval` from their CSVs, the processes' own bus logs checked against
// candump's, and in lockstep the distance from the in-process eval of the same scenario.
#include <filesystem>
#include <string>
#include <vector>

#include "stickslip/hil/rig_well.hpp"

namespace stickslip::hil {

struct HilOptions {
  std::vector<std::string> scenarios, controllers;
  RigWell well;  // the well, its artifact (resolve_rig_well) and a controllers override
  std::string daemon_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/stickslipd.toml";
  std::string plant_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/plant_sim.toml";
  std::string out = "out/hil", json, bin_dir;
  bool realtime = false, compare = true, trace_only = false;
  double tolerance = 0.05;  // rad/s: max |bit speed (HIL) - bit speed (eval)|, lockstep
  double timeout = 1800;
  std::string wrap_daemon;  // e.g. "valgrind --error-exitcode=99": stickslipd runs under it
  std::string host;         // the machine's description, for the report
  // The rig's loop delay [ms], half sensor and half actuation (plant_sim --sensor-delay,
  // --actuation-delay), and the MPCs told it (stickslipd --loop-delay); < 0: the configs' own.
  double delay_ms = -1;
  bool compensate = true;   // false: stickslipd --no-delay-compensation
  double max_settle = -1;   // s: a run that settles later (or never) fails; < 0: not checked
  long excuse_misses = -1;  // real time: timing verdicts of a run with more misses excused; < 0: never
  // Real time: also run eval in process given the loop delay and tick phase the run measured
  // (loop_delay.hpp), and fail if the bit speed is further than `tolerance` from it, or (if
  // settle_tolerance > 0) the settle times are further apart (or one never settles).
  bool compare_lockstep = false;
  double settle_tolerance = -1;  // s; -1: not judged
  int repeat = 1;                  // runs of each scenario and controller
  // Test only: stickslipd --inject-solver SPEC (needs --no-compare: eval has no such fault).
  std::string inject_solver;
  // "": any speed-guard trip fails the run (the shipped path); "stall" / "runaway": the run
  // fails unless the guard trips on it and the baseline takes over in time (guard_check.hpp).
  std::string expect_guard;
  // The plant unlike the well (plant_sim --model-error, plant/model_error.hpp): eval, compared
  // with, runs the same plant. "": the well's.
  std::string model_error;
};

// Passed; Failed; or Excused: every failure was a real-time timing verdict of a run with more
// than --excuse-misses solver misses (its guarantees held).
enum class HilVerdict { Passed, Failed, Excused };

// Refuses contradicting options (InputError).
void check_hil_options(const HilOptions& o);
// Inside vcan: every run, the table on stdout, OUT/summary.csv, summary.json and traces/.
// Passed if every run passed (ran, kept the setpoint invariant, within the tolerance).
HilVerdict run_hil(const HilOptions& o);

}  // namespace stickslip::hil
