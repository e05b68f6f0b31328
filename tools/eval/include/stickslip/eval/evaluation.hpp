#pragma once
// `stickslip eval`: every controller on the full-order plant through the chosen scenario sets;
// prints one table (and the phases summary), writes CSV traces, summary.csv/json.
#include <string>
#include <vector>

#include "stickslip/eval/scenario_sets.hpp"

namespace stickslip::eval {

struct EvalOptions {
  std::string config;       // the well
  std::string controllers;  // controller settings (TOML)
  std::string artifact;     // commissioning artifact (file or directory); empty: MPCs skipped
  std::string out;          // directory for traces/ and summary.csv/json; empty: none
  std::string json;         // file for the JSON summary; empty: none
  std::vector<std::string> only;  // controllers to run; empty: all, in control::controller_names() order
  SetOptions scenarios;
  // The rig's loop delays [s] in every run (plant/delay_line.hpp), and whether the MPCs are told
  // their sum (their configured [controller] delay is replaced by it) or left at the config's.
  double sensor_delay = 0, actuation_delay = 0;
  bool compensate = true;
  // The MPCs' solve time budget [s] in place of their configured max_time; 0: the config's.
  // The runs are lockstep, so a budget only cuts solves when the machine is busy: 0.1 s (what
  // the scenario tests use) makes a run's figures independent of the load.
  double solve_time = 0;
  // The MPCs behind stickslipd's speed guard (guarded.hpp), falling back to `guard_baseline`:
  // the shipped daemon path in process.
  bool guarded = false;
  std::string guard_baseline = "impedance";
};

// "in-process, no delay" or "in-process, delay 40 ms (sensor 20 + actuation 20), MPCs
// compensate 40 ms": the timing every table of `stickslip eval` names.
std::string timing_mode(const EvalOptions& o, double compensated_delay);

// Throws InputError / ConfigError on bad input (before any run).
void evaluate(const EvalOptions& o);

}  // namespace stickslip::eval
