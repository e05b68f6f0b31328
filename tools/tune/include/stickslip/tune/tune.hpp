#pragma once
// `stickslip tune CONTROLLER CONFIG`: the baseline's parameters (search_space.hpp) searched over
// eval's main scenario set (cure, 7->10, 10->15 at the given slew limits) with NLopt's DIRECT-L
// (global, deterministic, in the box) and then BOBYQA from its best point; for SoftSpeed once
// with the period fixed and once estimated online, keeping the better. The linear MPC runs on
// the artifact's models (its EKF on the reduced model, its prediction on the tangent). The objective, per run:
//   settle time                                  if the run settles,
//   time left in the run + 5 * min(SSI, 2)       if it never does,
// summed over the runs: any settled run is better than any unsettled one, and among unsettled
// ones the one with less stick-slip is better (a slope for the search where no setting settles).
// The best point replaces the shipped setting only if it improves the objective by more than one
// control period a run (the settle time's resolution).
#include <functional>
#include <string>
#include <vector>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/eval/kpis.hpp"
#include "stickslip/eval/scenario_sets.hpp"
#include "stickslip/tune/search_space.hpp"

namespace stickslip::tune {

struct TuneOptions {
  std::string controller, config, controllers, out;
  std::string artifact;        // commissioning artifact (file or directory): the linear MPC's models
  std::vector<std::string> keep;  // parameters left out of the search, at their shipped values
  eval::SetOptions scenarios;  // sets {"main"}, slews {10}
  int global_evals = 60, local_evals = 25;
  bool try_estimated_period = true;  // SoftSpeed: search again with the period estimated online
  double sensor_delay = 0, actuation_delay = 0;  // [s] the rig's, as `eval --delay`
  std::string host;  // the machine, for the report
  bool quiet = false;  // no progress lines
  // After each evaluation (quiet or not; from the thread that runs the search).
  std::function<void()> on_evaluation;
};

// One evaluation of the objective.
struct Sample {
  std::vector<double> x;
  bool estimate_period = false;
  double cost = 0;
  std::string phase;  // "start", "global", "local"
};

struct RunKpis {
  std::string scenario;
  double slew = 0;
  eval::Kpis kpi;
};

struct TuneResult {
  SearchSpace space;
  std::vector<Sample> history;
  Sample start, best;
  std::vector<RunKpis> start_runs, best_runs;
  double seconds = 0;  // wall time of the search
  // NLopt runs that ended on an error code (the best point so far is kept), and the last code.
  int nlopt_errors = 0, nlopt_last_code = 0;
};

// The objective's term for one run (the header's formula).
double run_cost(const eval::ScenarioSpec& spec, const eval::Kpis& k);

// What a search runs on, loaded: the plant, the settings it starts from (derived for the well),
// the internal models (into an artifact the caller owns) and the well's ratios to the reference.
struct TuneInputs {
  plant::Model pm;
  plant::SimOptions so;
  control::ControllerSettings base;
  control::InternalModels im;
  control::WellRatios well;
  eval::WellTargets targets;  // the scenarios' (eval/well_targets.hpp)
};

// Throws InputError on a bad controller or config before any run; prints progress on stderr
// (o.quiet: none). The first reads o's files; the second runs on inputs loaded by the caller
// (o.config, o.controllers, o.artifact are then only named in the report).
TuneResult tune(const TuneOptions& o);
TuneResult tune(const TuneOptions& o, const TuneInputs& in);

// The controllers TOML text with the tuned keys of `r` set in their section (comments and every
// other line kept). Throws InputError if the text has no such section.
std::string tuned_toml(const std::string& controllers_text, const TuneResult& r);
// What `stickslip tune` writes: a layered controllers file, `base = "<base>"` (the settings the
// search started from, `started_from`, as a path from the written file's folder) and the tuned
// keys only, each with the value it replaces. Loads as started_from with the tuned keys set.
std::string tuned_layer(const ConfigDoc& started_from, const std::string& base, const TuneResult& r);
// Markdown: the objective, the box, the shipped and the tuned settings with their KPIs.
std::string report_markdown(const TuneOptions& o, const TuneResult& r);

}  // namespace stickslip::tune
