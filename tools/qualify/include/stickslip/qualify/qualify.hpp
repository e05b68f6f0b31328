#pragma once
// The controllers commissioned in closed loop, for one well and its reduced model: the stage of
// `stickslip commission` after the model (docs/commissioning.md "In closed loop").
//  1. The NMPC's well-dependent weights (tune/search_space.hpp, "nmpc") and every baseline's
//     parameters are searched over the main set (the cure and the two steps at one slew limit)
//     with tools/tune's DIRECT-L + BOBYQA. Fair by construction: the NMPC's budget counts every
//     closed-loop run that shapes it; each baseline gets at least that budget, and never less
//     than `stickslip tune`'s default (60 + 25).
//  2. Every controller, shipped (derived for the well) and tuned, through the main, robust and
//     phase sets on the full-order plant. Tuning sees the main set only: robust and phases are
//     held out and reported as such.
//  3. The well's default law: the NMPC where it cures every main case and no tuned baseline
//     beats it in one (by more than one control period); else the tuned baseline with the
//     lowest main-set objective, marked as such.
// Runs on every core given (the NMPC's search beside the baselines'); throws InputError before
// any run on a bad input.
#include <functional>
#include <string>
#include <vector>

#include "stickslip/eval/kpis.hpp"
#include "stickslip/eval/scenario_sets.hpp"
#include "stickslip/eval/well_targets.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/well_figures.hpp"
#include "stickslip/tune/tune.hpp"

namespace stickslip::qualify {

struct QualifyOptions {
  std::vector<std::string> baselines{"softspeed", "impedance", "linear-mpc"};
  int nmpc_global = 60, nmpc_local = 25;     // the NMPC's search budget [evaluations]
  int min_global = 60, min_local = 25;       // a baseline's at least (today's tune default)
  double slew = 10;                          // [rad/s^2] of every set
  double solve_time = 0.1;                   // [s] the MPCs' budget: runs are lockstep
  int threads = 2;
  bool quiet = false;
  // Progress by stage: (stage, done, total), called under a lock from the stage's threads;
  // "tuning" counts evaluations against the budgets' sum (a search may stop short of its
  // budget), "sets" the runs of the main, robust and phase sets.
  std::function<void(const std::string&, int, int)> progress;
};

// One controller's run of one scenario.
struct Cell {
  std::string controller;
  bool tuned = false;
  eval::Kpis kpi;
};

struct Row {
  std::string set, scenario;
  double t_ref = 0;
  std::vector<Cell> cells;   // per controller: shipped, then tuned
  std::string winner;        // the fastest settled (ties within a period go to the first)
};

struct Tuned {
  std::string controller;
  int evaluations = 0;       // closed-loop evaluations of the main set that shaped it
  tune::TuneResult result;
};

struct QualifyResult {
  plant::WellFigures well;
  eval::WellTargets targets;                   // the scenarios' targets and times
  control::ControllerSettings shipped, tuned;  // derived for the well; and with every search's best
  std::vector<Tuned> searches;                 // nmpc first
  std::vector<Row> rows;                       // main, robust, phases
  std::string default_law = "nmpc";
  std::string default_reason;
  double seconds = 0;                          // wall
  double cpu_seconds = 0;                      // process CPU over the stage
  int threads = 0;
  // The physical floor of the main cases (`stickslip floor`, set by the caller: scenario name ->
  // settle [s], -1 never; empty: not computed) and how it was made.
  std::vector<std::pair<std::string, double>> floor;
  std::string floor_note;
};

QualifyResult qualify(const plant::CheckedWell& well, const plant::SimOptions& so,
                      const model::Artifact& art, const control::ControllerSettings& shipped,
                      const QualifyOptions& o);

std::string report_markdown(const QualifyResult& r);
std::string report_json(const QualifyResult& r);

}  // namespace stickslip::qualify
