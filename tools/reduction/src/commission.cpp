#include "stickslip/reduction/commission.hpp"
// The [commission] options and the sequence of the eight steps (commission_steps.hpp).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "commission_steps.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::reduction {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::vector<Case> parse_cases(const ConfigTable& t, const char* key) {
  std::vector<Case> out;
  for (const ConfigTable& c : t.tables(key)) {
    Case k;
    k.name = c.string("name");
    k.from_rest = c.choice("start", {"steady", "rest"}, "steady") == "rest";
    k.u0 = c.number_in("u0", 0.0, 100.0);
    k.u1 = c.number_in_or("u1", 0.0, 100.0, k.u0);
    k.t_step = c.nonnegative_or("t_step", 1.0);
    k.duration = c.number_in_or("duration", 0.5, 600.0, 10.0);
    c.reject_unknown();
    out.push_back(k);
  }
  return out;
}

}  // namespace

CommissionOptions load_commission_options(const ConfigTable& root) {
  CommissionOptions o;
  o.selection = {{"select: step 10->12", false, 10, 12, 1.0, 8.0},
                 {"select: step 10->20", false, 10, 20, 1.0, 8.0},
                 {"select: stick-slip at 6 from rest", true, 6, 6, 0.0, 15.0}};
  o.validation = {{"step 10->15 (Fig. 3.7)", false, 10, 15, 1.0, 10.0},
                  {"step 10->25 (Fig. 3.9)", false, 10, 25, 1.0, 10.0},
                  {"stick-slip at 5 from rest (Fig. 3.8)", true, 5, 5, 0.0, 20.0}};
  const auto t = root.table("commission");
  if (!t) return o;
  o.omega = t->number_in_or("omega", 0.5, 100.0, o.omega);
  if (t->has("size_pool")) o.size_pool = t->numbers("size_pool");
  if (t->has("sizes")) o.sizes = t->numbers("sizes");
  for (const auto* v : {&o.size_pool, &o.sizes})
    for (double x : *v)
      if (!(x > 0) || !std::isfinite(x)) t->fail(v == &o.sizes ? "sizes" : "size_pool", "sizes must be positive [rad/s]");
  if (o.size_pool.empty()) t->fail("size_pool", "must not be empty");
  std::sort(o.size_pool.begin(), o.size_pool.end());
  if (t->has("order")) o.order = static_cast<int>(t->integer_in("order", 1, 200));
  o.min_order = static_cast<int>(t->integer_in_or("min_order", 1, 200, o.min_order));
  o.max_order = static_cast<int>(t->integer_in_or("max_order", o.min_order, 200, o.max_order));
  o.method = t->choice("method", {"auto", "truncation", "residualization"}, o.method);
  o.target_fit = t->number_in_or("target_fit", 0.0, 100.0, o.target_fit);
  o.torque_weight = t->number_in_or("torque_weight", 1e-6, 1e6, o.torque_weight);
  o.stick_fit = t->number_in_or("stick_fit", -1e9, 100.0, o.stick_fit);
  o.horizon = t->number_in_or("horizon", 0.1, 600.0, o.horizon);
  o.dt_max = t->number_in_or("dt_max", 1e-4, 1.0, o.dt_max);
  o.threads = static_cast<int>(t->integer_in_or("threads", 1, 8, o.threads));
  o.linear_omega = t->number_in_or("linear_omega", 0.1, 100.0, o.linear_omega);
  o.linear_order = static_cast<int>(t->integer_in_or("linear_order", 1, 200, o.linear_order));
  if (t->has("selection")) o.selection = parse_cases(*t, "selection");
  if (t->has("validation")) o.validation = parse_cases(*t, "validation");
  if (t->has("stability_speeds")) o.stability_speeds = t->numbers("stability_speeds");
  o.solve_budget_ms = t->number_in_or("solve_budget_ms", 0.0, 1e4, o.solve_budget_ms);
  o.merge_wall_channels = t->number_in_or("merge_wall_channels", 0.0, 1.0, o.merge_wall_channels);
  t->reject_unknown();
  return o;
}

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

double process_cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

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
  steps::Well w = steps::load_well(config_path, R);                           // 1. config
  if (bit_depth > 0) {  // the model bank's member at that depth (bank.cpp)
    w.m = plant::well_at_depth(w.wc)->at(bit_depth);
    R.full_order = w.m.states();
  }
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
  R.cpu_seconds = process_cpu_seconds();
  return R;
}

}  // namespace stickslip::reduction
