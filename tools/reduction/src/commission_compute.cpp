// Commissioning's compute check (commission_steps.hpp): what the NMPC's solve costs on a
// candidate model, and the order choice within [commission] solve_budget_ms.
//
// The prediction: a solve is at most its budget (max_eval within max_steps: 21 on the thesis
// grid with the shipped settings, NmpcProblem::max_eval) of evaluations of the cost with its gradient,
// and on the thesis grid the cost with gradient alone, hot, is what one evaluation costs inside
// a solve ("tail cost", docs/controllers.md "Benchmark"). So predicted p99 = that budget x the hot
// evaluation time, the fastest of several batches (robust to a busy machine: it can only be
// slowed, never sped up). It is per order: with the exponential RK4 the steps do not depend on
// the model's poles, and the kernel is the order's fixed-size one.
// The short bench: the chosen model's NMPC stepped on the measurements of the full model's
// stick-slip selection run (replayed at the control period; its commands are not applied), for
// the thesis grid and the configured grid: p50 / p99 of real solves in stick-slip, the hardest
// ones of a cure.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>

#include "commission_steps.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/nmpc_bench.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::reduction::steps {

namespace {

// The controllers' settings the prediction and the bench use: the project's controllers.toml
// (as `stickslip bench nmpc`) derived for this well, with the grid given (empty: the configured one).
control::ControllerSettings bench_settings(const Well& w, const std::vector<double>& blocks) {
  control::ControllerSettings s = control::load_well_settings(
      std::filesystem::path(STICKSLIP_SOURCE_DIR) / "config" / "controllers.toml",
      plant::well_figures(w.wc, w.m)).settings;
  if (!blocks.empty()) s.nmpc.blocks = blocks;
  return s;
}

std::unique_ptr<control::Nmpc> bench_nmpc(const Well& w, const model::ReducedModel& rm,
                                          const control::ControllerSettings& s) {
  control::Limits l;
  l.slew = w.m.drive.slew_limit;
  l.omega_max = s.omega_max;
  l.torque_max = s.torque_max;
  control::InternalModels im{&rm, nullptr};
  return control::make_nmpc("nmpc", s, w.m, im, l);
}

const std::vector<double> kThesisGrid{1.5, 1.5, 1.5};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

SolveCost predicted_solve_cost(const Well& w, const model::ReducedModel& rm) {
  const control::ControllerSettings s = bench_settings(w, kThesisGrid);
  auto nm = bench_nmpc(w, rm, s);
  // 8 batches of 20 calls: enough for the fastest to be a hot one, short for every order tried
  const double evaluation = control::hot_evaluation_seconds(*nm, {rm.u_op, 8, 10});
  SolveCost c;
  c.order = rm.order();
  c.kernel = nm->kernel_shape();
  c.evaluation_s = evaluation;
  c.max_eval = nm->problem().max_eval;  // within [nmpc] max_steps on the thesis grid
  c.predicted_p99_ms = 1e3 * c.max_eval * c.evaluation_s;
  return c;
}

SolveBench solve_bench(const Well& w, const model::ReducedModel& rm, const Trace& stick) {
  SolveBench out;
  for (int grid = 0; grid < 2; ++grid) {
    const control::ControllerSettings s = bench_settings(w, grid == 0 ? kThesisGrid : std::vector<double>{});
    auto nm = bench_nmpc(w, rm, s);
    std::vector<double> times, cpu;
    std::size_t k = 0;
    for (double t = 0; t <= stick.t.back() + 1e-9; t += s.period) {
      while (k + 1 < stick.t.size() && stick.t[k + 1] <= t) ++k;
      control::Measurement m;
      m.top_drive_speed = stick.u[k];
      m.torque = stick.torque[k];
      if (t == 0) nm->reset(m, m.top_drive_speed, m.top_drive_speed);
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = runtime::thread_cpu_s();
      nm->step(m, t);
      cpu.push_back(runtime::thread_cpu_s() - c0);
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    SolveBench::Grid& g = grid == 0 ? out.thesis : out.configured;
    g.blocks = s.nmpc.blocks;
    g.solves = static_cast<int>(times.size());
    g.p50_ms = 1e3 * percentile(times, 0.5);
    g.p99_ms = 1e3 * percentile(times, 0.99);
    g.max_ms = 1e3 * *std::max_element(times.begin(), times.end());
    g.cpu_p50_ms = 1e3 * percentile(cpu, 0.5);
    g.cpu_p99_ms = 1e3 * percentile(cpu, 0.99);
  }
  return out;
}

void predict_solve_costs(const Well& w, const OperatingPoint& op, const std::vector<Balancing>& bals,
                         const std::vector<std::vector<int>>& subsets, CommissionResult& R) {
  std::map<int, SolveCost> by_order;
  for (Candidate& c : R.candidates) {
    if (!c.ok) continue;
    auto it = by_order.find(c.order);
    if (it == by_order.end()) {
      const std::size_t si = static_cast<std::size_t>(
          std::find(subsets.begin(), subsets.end(), c.subset) - subsets.begin());
      try {
        it = by_order.emplace(c.order, predicted_solve_cost(w, build_reduced(op, bals[si], c.order, c.method).rm)).first;
      } catch (const std::exception&) {
        continue;  // a model the NMPC cannot take: no prediction, so it never fits a budget
      }
    }
    c.solve_p99_ms = it->second.predicted_p99_ms;
  }
  R.solve_costs.clear();
  for (const auto& [order, cost] : by_order) R.solve_costs.push_back(cost);
}

}  // namespace stickslip::reduction::steps

namespace stickslip::reduction {

namespace {
bool feasible(const Candidate& c, double target_fit) {
  return c.ok && c.stick_ok && c.fit_selection >= target_fit;
}
bool within(const Candidate& c, double budget_ms) {
  return budget_ms <= 0 || (std::isfinite(c.solve_p99_ms) && c.solve_p99_ms <= budget_ms);
}
}  // namespace

const Candidate* choose_candidate(const std::vector<Candidate>& candidates, double target_fit,
                                  double solve_budget_ms) {
  // feasible: ok, stick-slip reproduced, fit >= target; smallest order, then best fit
  const Candidate* best = nullptr;
  for (const auto& c : candidates) {
    if (!feasible(c, target_fit) || !within(c, solve_budget_ms)) continue;
    if (!best || c.order < best->order || (c.order == best->order && c.fit_selection > best->fit_selection))
      best = &c;
  }
  if (best) return best;
  // else the best bounded one (stick-slip reproduced first) within the budget
  auto score = [](const Candidate& k) { return k.fit_selection + (k.stick_ok ? 50.0 : 0.0); };
  for (const auto& c : candidates) {
    if (!c.ok || !within(c, solve_budget_ms)) continue;
    if (!best || score(c) > score(*best)) best = &c;
  }
  if (best || solve_budget_ms <= 0) return best;
  // nothing fits the budget: the cheapest bounded one (the caller reports it)
  for (const auto& c : candidates) {
    if (!c.ok || !std::isfinite(c.solve_p99_ms)) continue;
    if (!best || c.solve_p99_ms < best->solve_p99_ms ||
        (c.solve_p99_ms == best->solve_p99_ms && score(c) > score(*best)))
      best = &c;
  }
  return best;
}

}  // namespace stickslip::reduction
