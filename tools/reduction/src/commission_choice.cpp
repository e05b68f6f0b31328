// Commissioning step 5: the choice of perturbation sizes, order and method (commission_steps.hpp).
// Every (sizes, method, order) candidate is reduced and run on the selection cases; the smallest
// feasible order wins.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "commission_steps.hpp"
#include "stickslip/common/error.hpp"

namespace stickslip::reduction::steps {

namespace {

std::vector<std::vector<int>> size_subsets(const CommissionOptions& O, int P) {
  std::vector<std::vector<int>> subsets;
  if (!O.sizes.empty()) {
    std::vector<int> all;
    for (int i = 0; i < P; ++i) all.push_back(i);
    subsets.push_back(all);
  } else {
    // each size alone, and the pool's leading runs {c1, c2}, {c1, c2, c3}, ... (the thesis
    // used {0.1, 0.5, 1}); sizes in the pool are sorted
    for (int i = 0; i < P; ++i) subsets.push_back({i});
    for (int len = 2; len <= P; ++len) {
      std::vector<int> v;
      for (int i = 0; i < len; ++i) v.push_back(i);
      subsets.push_back(v);
    }
  }
  return subsets;
}

std::vector<std::string> candidate_methods(const CommissionOptions& O) {
  if (O.method == "auto") return {"truncation", "residualization"};
  return {O.method};
}

std::vector<int> candidate_orders(const CommissionOptions& O, int n) {
  std::vector<int> orders;
  if (O.order > 0)
    orders = {O.order};
  else
    for (int r = O.min_order; r <= std::min(O.max_order, n); ++r) orders.push_back(r);
  return orders;
}

struct Job {
  size_t si;  // index into the subsets and their balancings
  std::string meth;
  int r;
};

// What the candidate workers share.
struct Search {
  const Well& w;
  const OperatingPoint& op;
  const std::vector<Trace>& sel_full;
  const std::vector<std::vector<int>>& subsets;
  const std::vector<Balancing>& bals;
  std::vector<Job> jobs;
  std::atomic<int> next{0}, done{0}, red_sims{0};
  std::mutex tick_mu;
};

// The candidate's runs on the selection cases: bounded, stick-slip reproduced, mean step fit.
void score_candidate(Search& s, const Reduced& bt, Candidate& cd) {
  const CommissionOptions& O = s.w.O;
  double fit = 0;
  int nf = 0;
  cd.ok = true;
  cd.stick_ok = true;
  for (size_t i = 0; i < O.selection.size(); ++i) {
    const Trace red = simulate_reduced(bt.rm, reduced_start(s.w.m, s.op, bt, s.sel_full[i]), s.sel_full[i]);
    ++s.red_sims;
    const CaseResult cr = compare(O.selection[i], s.sel_full[i], red);
    cd.ok = cd.ok && cr.ok;
    if (cr.stick_full) {
      cd.stick_ok = cd.stick_ok && cr.stick_red && cr.period_full > 0 &&
                    std::abs(cr.period_red / cr.period_full - 1.0) < 0.3 &&
                    cr.fit_bit >= O.stick_fit;
      cd.fit_stick = cr.fit_bit;
    } else {
      fit += cr.fit_bit;
      ++nf;
    }
  }
  cd.fit_selection = nf ? fit / nf : 0;
  if (!cd.ok) cd.fit_selection = -1e9;
}

void evaluate_candidate(Search& s, const Job& jb, Candidate& cd) {
  cd.subset = s.subsets[jb.si];
  cd.method = jb.meth;
  cd.order = jb.r;
  if (jb.r > s.bals[jb.si].rank) return;
  try {
    score_candidate(s, build_reduced(s.op, s.bals[jb.si], jb.r, jb.meth), cd);
  } catch (const std::exception&) {
    cd.ok = false;  // e.g. a singular A22: this candidate is out
    cd.fit_selection = -1e9;
  }
}

// Every candidate on the selection runs, on O.threads workers (this thread one of them).
void evaluate_candidates(Search& s, CommissionResult& R, const Progress& tick) {
  const int total = static_cast<int>(s.jobs.size());
  R.candidates.assign(s.jobs.size(), Candidate{});
  auto worker = [&] {
    for (;;) {
      const int j = s.next.fetch_add(1);
      if (j >= total) break;
      evaluate_candidate(s, s.jobs[static_cast<size_t>(j)], R.candidates[static_cast<size_t>(j)]);
      const int d = ++s.done;
      std::lock_guard<std::mutex> lk(s.tick_mu);
      tick("choosing sizes and order", d, total);
    }
  };
  std::vector<std::thread> th;
  for (int i = 1; i < std::max(1, s.w.O.threads); ++i) th.emplace_back(worker);
  worker();
  for (auto& x : th) x.join();
  R.validation_sims += s.red_sims.load();
  tick("choosing sizes and order", total, total);
}

}  // namespace

Balancing choose_model(const Well& w, const OperatingPoint& op, const Gramians& g,
                       const std::vector<Trace>& sel_full, CommissionResult& R, const Progress& tick) {
  const std::vector<std::vector<int>> subsets = size_subsets(w.O, static_cast<int>(g.pool_rad.size()));
  const std::vector<std::string> methods = candidate_methods(w.O);
  const std::vector<int> orders = candidate_orders(w.O, R.full_order);
  std::vector<Balancing> bals;
  for (const auto& s : subsets) bals.push_back(balance(g.empirical.Wc(s), g.empirical.Wo(s), "empirical Gramian"));
  Search s{w, op, sel_full, subsets, bals, {}, {}, {}, {}, {}};
  for (size_t si = 0; si < subsets.size(); ++si)
    for (const auto& meth : methods)
      for (int r : orders) s.jobs.push_back({si, meth, r});
  evaluate_candidates(s, R, tick);
  predict_solve_costs(w, op, bals, subsets, R);
  const Candidate* best = choose_candidate(R.candidates, w.O.target_fit, w.O.solve_budget_ms);
  const Candidate* unbudgeted = choose_candidate(R.candidates, w.O.target_fit, 0);
  R.unbudgeted_order = unbudgeted ? unbudgeted->order : 0;
  R.budget_unmet = best && w.O.solve_budget_ms > 0 && !(best->solve_p99_ms <= w.O.solve_budget_ms);
  if (!best)
    throw InputError(w.config_path, "no reduced model stays bounded on the selection trajectories; "
                                    "try other [commission] sizes or orders");
  R.chosen = *best;
  size_t chosen_si = 0;
  for (size_t si = 0; si < subsets.size(); ++si)
    if (subsets[si] == best->subset) chosen_si = si;
  const Balancing& bch = bals[chosen_si];
  R.hankel_empirical.assign(bch.sigma.data(), bch.sigma.data() + bch.sigma.size());
  return bch;
}

}  // namespace stickslip::reduction::steps
