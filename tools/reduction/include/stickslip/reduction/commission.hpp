#pragma once
// `stickslip commission`: from a well's config to a validated reduced-model artifact.
// Steps: validate the config; modal analysis; operating point; linear and empirical Gramians
// (scaled, section 3.2); balancing; automatic choice of perturbation sizes, order and
// truncation/residualization by validation error on selection trajectories; validation on the
// thesis's cases (Fig. 3.7-3.9); the linear-MPC model; the artifact, report and plots.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/linearize.hpp"
#include "stickslip/plant/well_figures.hpp"
#include "stickslip/reduction/validate.hpp"

namespace stickslip::reduction {

// The well's figures commissioning derives its defaults from (commission_options.cpp).
struct CommissionFigures {
  double t1 = 0;                                // first torsional period, top fixed [s]
  double drilling_lo = 0, drilling_hi = 0;      // the drilling range [rad/s]
  double speed_max = 0;                         // the drive's top speed [rad/s]
  double slew = 0;                              // the drive's slew limit [rad/s^2]
  // Steady rotation is stable (every eigenvalue of the full linearization in the left half
  // plane) from `threshold` up to speed_max, and not just below it (bisected to 0.01 rad/s;
  // 0: stable at every speed scanned, down to kScanFloor).
  double threshold = 0;
  double max_re_below = 0;                      // largest real part just below the threshold [1/s]
  int linearizations = 0;                       // of the scan
  double scan_seconds = 0;                      // its wall time
  // The lowest target of the drilling range (0.25 rad/s grid) where steady rotation is not
  // stable: the string stick-slips from rest there (0: none, the range is stable).
  double stick_lo = 0;
  double cure_target = 0;                       // [rad/s] eval's (eval/well_targets.hpp): the linear model's point
  std::string cure_rule;                        // how eval derived it, or why the fallback
  int wall_channels = 0;                        // elements in wall contact
  static constexpr double kScanStep = 0.25, kScanFloor = 0.25;  // [rad/s]
};
// Scans the full model's linearization over the speeds; throws InputError naming
// top_drive.speed_max if steady rotation is not stable at the drive's top speed.
CommissionFigures commission_figures(const plant::CheckedWell& w, const plant::SimOptions& so,
                                     const std::string& where);

// One commissioning setting: its value, the rule it follows and the figures it came from, or
// given in [commission] (which overrides the rule).
struct CommissionChoice {
  std::string key;      // e.g. "omega"
  std::string value;    // as text
  std::string rule;     // the formula
  std::string source;   // the well's figures it used
  bool given = false;
};

// The [commission] table of a well config: every key is optional; the speeds, times and sizes
// it leaves out are derived from the well (docs/commissioning.md "Defaults from the well").
struct CommissionOptions {
  double omega = 10.0;                      // operating point [rad/s]
  std::vector<double> size_pool{0.1, 0.5, 1.0, 2.0};  // candidate perturbation sizes [rad/s]
  std::vector<double> sizes;                // fixed sizes (empty: choose from the pool)
  int order = 0;                            // fixed order (0: choose)
  int min_order = 4, max_order = 12;
  std::string method = "auto";              // auto | truncation | residualization
  double target_fit = 90.0;                 // [%] selection: smallest order reaching this
  // Weight of the surface torque against the bit speed in the observability Gramian: outputs
  // are scaled by (omega, steady torque / torque_weight). 0.1: the bit speed leads (the NMPC's
  // objective) and a 4-state cut does not split a mode pair (docs/commissioning.md).
  double torque_weight = 0.1;
  double stick_fit = 60.0;                  // [%] bit-speed fit required on stick-slip cases
  double horizon = 2.0;                     // Gramian simulation horizon [s] (+ tail closure)
  double dt_max = 0.01;                     // Gramian sampling: coarsest step [s]
  int threads = 2;
  double linear_omega = 7.0;                // linear-MPC model operating point [rad/s]
  int linear_order = 4;
  std::vector<Case> selection;              // trajectories the choice is made on
  std::vector<Case> validation;             // trajectories reported (thesis Fig. 3.7-3.9)
  std::vector<double> stability_speeds{3, 5, 7, 10, 15, 20, 25, 30};
  // [ms] the NMPC solve's predicted p99 (thesis grid) the chosen order must fit: the best
  // candidate within it is taken (0: no bound). commission_compute.cpp.
  double solve_budget_ms = 0;
  // Wall-friction channels merged where their speed maps agree within this relative tolerance
  // (channel_merge.hpp; 0: every element in wall contact keeps its own channel).
  double merge_wall_channels = 0.25;
  CommissionFigures figures;                // what the defaults came from
  std::vector<CommissionChoice> choices;    // every derived or given setting, for the report
};
// Reads [commission] (if any) and derives what it leaves out from the well (its model and figures).
// Throws InputError naming the key, or top_drive.speed_max for a well without a stable steady
// state below the drive's top speed.
// `where` (the config's path) prefixes the errors.
CommissionOptions load_commission_options(const ConfigTable& root, const plant::CheckedWell& w,
                                          const plant::SimOptions& so, const std::string& where);
// The [commission] table's own keys, validated, nothing derived yet (the first half of
// load_commission_options).
CommissionOptions read_commission_table(const ConfigTable& root);

struct Candidate {
  std::vector<int> subset;   // indices into the size pool
  std::string method;
  int order = 0;
  double fit_selection = -1e9;   // mean bit-speed fit on the selection steps [%]
  bool stick_ok = false;         // reproduces the selection stick-slip case (SSI, period, fit)
  double fit_stick = 0;          // bit-speed fit on the selection stick-slip case(s) [%]
  bool ok = false;               // all selection runs bounded
  double solve_p99_ms = NAN;     // predicted NMPC solve p99 of its order (SolveCost) [ms]
};

// The NMPC's predicted solve cost for one order (commission_compute.cpp): max_eval evaluations
// of the thesis grid's cost with gradient, each timed hot (the fastest of 8 batches of 20).
struct SolveCost {
  int order = 0;
  std::string kernel;            // the cost kernel's shape, e.g. "7x3"
  double evaluation_s = NAN;     // one evaluation with gradient [s]
  int max_eval = 0;
  double predicted_p99_ms = NAN; // max_eval * evaluation_s [ms]
};

// The chosen model's NMPC stepped on the full model's stick-slip selection run (measurements
// replayed at the control period, commands not applied): wall and thread-CPU time per step.
struct SolveBench {
  struct Grid {
    std::vector<double> blocks;
    int solves = 0;
    double p50_ms = NAN, p99_ms = NAN, max_ms = NAN;  // wall
    double cpu_p50_ms = NAN, cpu_p99_ms = NAN;        // thread CPU
  };
  Grid thesis, configured;       // 3 x 1.5 s, and config/controllers.toml's grid
};

struct ModelReport {
  std::string label;             // e.g. "empirical, truncation, r = 4"
  std::string method;
  int order = 0;
  std::vector<CaseResult> cases;
  std::vector<Trace> traces;     // reduced, per validation case
  double max_real_eig = 0;       // of the reduced linearization at omega
};

struct StabilityPoint {
  double omega = 0;
  double full_max_re = 0, red_max_re = 0;  // linearizations at steady rotation
  bool red_bounded = false;                // 20 s at constant u from the operating point
  double red_bit_final = 0;
};

struct CommissionResult {
  model::Artifact artifact;
  CommissionOptions options;
  std::string config_path;
  int full_order = 0;
  // modal analysis
  std::vector<plant::Mode> modes;
  std::vector<double> fixed_top;       // [rad/s]
  double expected_period = 0;          // 2 pi / lowest fixed-top frequency [s]
  double steady_torque = 0;
  double max_re_op = 0;
  // Gramians
  std::vector<double> hankel_linear;   // Lyapunov Gramians of the scaled linearization
  std::vector<double> hankel_empirical;// with the chosen sizes
  std::vector<int> scale_replaced;     // thesis indices with zero steady value
  int simulations = 0;
  double sim_seconds = 0, gramian_wall = 0, tail_c = 0, tail_o = 0;
  int validation_sims = 0;
  double validation_seconds = 0;
  std::vector<Candidate> candidates;
  Candidate chosen;
  std::vector<SolveCost> solve_costs;  // per order of the bounded candidates
  SolveBench solve_bench;              // of the chosen model
  int unbudgeted_order = 0;            // the order chosen without solve_budget_ms
  bool budget_unmet = false;           // no candidate fits solve_budget_ms: the cheapest taken
  double residual_loop_gain = 0;
  int channels_before_merge = 0;       // friction channels of the chosen model before merging
  // validation
  std::vector<Case> cases;
  std::vector<Trace> full_traces;
  std::vector<ModelReport> models;     // [0] = the chosen one, then comparisons
  std::vector<StabilityPoint> stability;
  double linear_max_re = 0;            // of the full linearization at linear_omega
  int linear_unstable_kept = 0;
  double total_seconds = 0;
  double cpu_seconds = 0;              // user + system CPU of the process (both threads)
};

using Progress = std::function<void(const std::string& stage, int done, int total)>;

// The order choice (commission_compute.cpp): among the candidates whose solve_p99_ms fits
// solve_budget_ms (<= 0: all), the smallest feasible order (bounded, stick-slip reproduced, fit
// >= target_fit) with the best fit; else the best bounded one. If none fits the budget, the
// cheapest bounded one. nullptr if none is bounded.
const Candidate* choose_candidate(const std::vector<Candidate>& candidates, double target_fit,
                                  double solve_budget_ms);

// Simulates the full model for 2 s from the operating point x_op (thesis order) with the top
// drive at w; throws InputError naming `where` and commission.omega if the bit speed drifts from
// w by more than 1e-3 * max(1, w): the Gramians would be centred on a point that is not steady.
void check_operating_point_holds(const plant::Model& m, const plant::SimOptions& so,
                                 const Eigen::VectorXd& x_op, double w, const std::string& where);

// Throws InputError (config, operating point, Gramians) before anything is written.
// bit_depth > 0: the config's string moved to that bit depth first (plant::well_at_depth).
CommissionResult commission(const std::string& config_path, const Progress& progress,
                            double bit_depth = 0);

// Writes DIR/{reduced_model.toml, report.md, commission.json, *.csv} (+ plots if possible).
// The caller wraps it in an AtomicDir. Returns false if the plots could not be drawn.
// plots = false: the numbers only (no python run).
bool write_outputs(const CommissionResult& r, const std::string& dir, std::string* plot_warning,
                   bool plots = true);
std::string json_summary(const CommissionResult& r);

}  // namespace stickslip::reduction
