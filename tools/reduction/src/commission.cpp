#include "stickslip/reduction/commission.hpp"
// The sequence of the eight steps (commission_steps.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "commission_steps.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/simulator.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::reduction {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void check_operating_point_holds(const plant::Model& m, const plant::SimOptions& so,
                                 const Eigen::VectorXd& x_op, double w, const std::string& where) {
  plant::Simulator sim(m, so);
  sim.reset(plant::from_thesis_order(m, x_op), w);
  double dev = 0;
  for (int k = 0; k < 200; ++k) {
    if (sim.step(0.01, w) != plant::SimStatus::Ok)
      throw InputError(where, "the simulation from the steady state at the operating point fails");
    dev = std::max(dev, std::abs(sim.outputs().bit_speed - w));
  }
  if (dev > 1e-3 * std::max(1.0, w))
    throw InputError(where + ": commission.omega",
                     "the operating point does not converge: the bit speed drifts by " + std::to_string(dev) +
                         " rad/s from the computed steady state within 2 s");
}

namespace {

// The selection's stick-slip run (from rest), where the NMPC's solves are hardest; else the last.
const Trace& stick_run(const CommissionOptions& O, const std::vector<Trace>& sel_full) {
  for (std::size_t i = 0; i < O.selection.size(); ++i)
    if (O.selection[i].from_rest) return sel_full[i];
  return sel_full.back();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

CommissionResult commission(const std::string& config_path, const Progress& progress,
                            double bit_depth) {
  const auto t_start = std::chrono::steady_clock::now();
  const Progress tick = [&](const std::string& s, int d, int t) {
    if (progress) progress(s, d, t);
  };
  CommissionResult R;
  R.config_path = config_path;
  steps::Well w = steps::load_well(config_path, bit_depth, R);                // 1. config, defaults
  const steps::OperatingPoint op = steps::operating_point(w, R, tick);       // 2. modes, operating point
  const steps::Gramians g = steps::gramians(w, op, R, tick);                 // 3. Gramians
  const std::vector<Trace> sel_full = steps::full_model_runs(w, R, tick);    // 4. full-model runs
  const auto v0 = std::chrono::steady_clock::now();
  const Balancing bch = steps::choose_model(w, op, g, sel_full, R, tick);   // 5. sizes, order, method
  const steps::Reduced chosen = steps::validate_models(w, op, g, bch, R, tick);  // 6. validation
  R.solve_bench = steps::solve_bench(w, chosen.rm, stick_run(w.O, sel_full));   // its solve cost
  R.validation_seconds = seconds_since(v0);
  steps::linear_mpc_model(w, R, tick);                                       // 7. linear-MPC model
  steps::fill_artifact(w, op, g, chosen, R);                                 // 8. the artifact
  R.total_seconds = seconds_since(t_start);
  R.cpu_seconds = runtime::process_cpu_s();
  return R;
}

}  // namespace stickslip::reduction
