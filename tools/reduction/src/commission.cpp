#include "stickslip/reduction/commission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <sys/resource.h>

#include <atomic>
#include <mutex>
#include <numbers>
#include <thread>

#include "stickslip/common/error.hpp"
#include "stickslip/model/reduced_dynamics.hpp"
#include "stickslip/plant/dynamics.hpp"
#include "stickslip/plant/simulator.hpp"
#include "stickslip/reduction/balance.hpp"
#include "stickslip/reduction/empirical.hpp"
#include "stickslip/reduction/plant_reduce.hpp"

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
  t->reject_unknown();
  return o;
}

namespace {

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

// Reduced model's linearization at steady input u: its equilibrium by Newton, then max Re eig.
double reduced_max_re(const model::ReducedModel& rm, double u, bool* found) {
  VectorXd x = VectorXd::Zero(rm.order()), f(rm.order()), Ju(rm.order());
  MatrixXd J(rm.order(), rm.order());
  *found = false;
  for (int it = 0; it < 60; ++it) {
    model::rhs(rm, x, u, f);
    model::jacobian(rm, x, u, J, Ju);
    if (f.norm() < 1e-10 * (1 + x.norm())) {
      *found = true;
      break;
    }
    VectorXd dx = J.partialPivLu().solve(-f);
    if (!dx.allFinite()) break;
    const double lim = 1.0 + x.norm();
    if (dx.norm() > lim) dx *= lim / dx.norm();
    x += dx;
  }
  model::jacobian(rm, x, u, J, Ju);
  return max_real_eig(J);
}

}  // namespace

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

CommissionResult commission(const std::string& config_path, const Progress& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  CommissionResult R;
  R.config_path = config_path;
  // 1. config
  const ConfigDoc doc = ConfigDoc::load(config_path);
  const ConfigTable root = doc.root();
  const plant::Model m = plant::load_model(root);
  const plant::SimOptions so = plant::load_sim_options(root);
  const CommissionOptions O = load_commission_options(root);
  R.options = O;
  const plant::Params& p = m.nominal;
  const int n = m.states();
  R.full_order = n;
  const double w = O.omega;
  auto tick = [&](const std::string& s, int d, int t) {
    if (progress) progress(s, d, t);
  };
  // 2. modal analysis and operating point
  tick("operating point", 0, 1);
  const plant::LinearModel lin = plant::linearize(m, p, w);
  R.modes = plant::modes(lin.A);
  R.fixed_top = plant::fixed_top_frequencies(m);
  R.expected_period = 2 * std::numbers::pi / R.fixed_top[0];
  R.steady_torque = plant::steady_torque(m, p, w);
  R.max_re_op = max_real_eig(lin.A);
  if (!(R.max_re_op < 0))
    throw InputError(config_path + ": commission.omega",
                     "steady rotation at " + std::to_string(w) + " rad/s is not a stable operating point "
                     "(largest real part of the linearization's eigenvalues " + std::to_string(R.max_re_op) +
                     " >= 0: the string falls into stick-slip there); the Gramians must be centred on a "
                     "stable steady state: choose a higher speed");
  // the linearization's operating point must be a steady state of the full simulation too
  check_operating_point_holds(m, so, lin.x0, w, config_path);
  const PlantAffine pa = decompose(m, p);
  Scaling sc = make_scaling(m, p, w);
  sc.y(1) /= O.torque_weight;
  R.scale_replaced = sc.replaced;
  const VectorXd& x_ss = lin.x0;
  const double u_ss = w;
  const Eigen::Vector2d y_ss = lin.y0;
  const MatrixXd Sx = sc.x.asDiagonal(), Sxi = sc.x.cwiseInverse().asDiagonal();
  const Eigen::Matrix2d Sy = sc.y.asDiagonal();
  const MatrixXd At = Sxi * lin.A * Sx;
  const VectorXd Bt = Sxi * lin.B.col(0) * sc.u;
  const MatrixXd Ct = Sy.inverse() * lin.C * Sx;
  // 3. Gramians
  tick("linear Gramians", 0, 1);
  const Balancing blin = balance(controllability_gramian(At, Bt), observability_gramian(At, Ct),
                                 "Lyapunov Gramian of the linearization");
  R.hankel_linear.assign(blin.sigma.data(), blin.sigma.data() + blin.sigma.size());
  EmpiricalOptions eo;
  const std::vector<double> pool_rad = O.sizes.empty() ? O.size_pool : O.sizes;
  eo.sizes.clear();
  for (double c : pool_rad) eo.sizes.push_back(c / u_ss);  // rad/s -> scaled
  eo.horizon = O.horizon;
  eo.dt_max = std::min(O.dt_max, so.output_step);
  eo.threads = O.threads;
  eo.tail_A = &At;
  eo.tail_C = &Ct;
  eo.progress = [&](int d, int t) { tick("empirical Gramians", d, t); };
  const SourceFactory make = [&]() -> std::unique_ptr<TrajectorySource> {
    return plant_source(m, so, sc, x_ss, u_ss, y_ss)();
  };
  const EmpiricalGramians eg = empirical_gramians(make, Bt, eo);
  R.simulations = eg.simulations;
  R.sim_seconds = eg.sim_seconds;
  R.gramian_wall = eg.wall_seconds;
  R.tail_c = eg.tail_fraction_c;
  R.tail_o = eg.tail_fraction_o;

  // 4. full-model runs (selection + validation)
  tick("full-model runs", 0, 1);
  std::vector<Trace> sel_full;
  for (const Case& c : O.selection) sel_full.push_back(simulate_full(m, so, c));
  R.cases = O.validation;
  for (const Case& c : O.validation) R.full_traces.push_back(simulate_full(m, so, c));
  for (size_t i = 0; i < sel_full.size(); ++i)
    if (!sel_full[i].ok) throw InputError(config_path, "full simulation failed: " + O.selection[i].name);

  auto z0_of = [&](const MatrixXd& W, const Trace& full) {
    const VectorXd x0 = plant::to_thesis_order(m, full.x0.data());
    return VectorXd(W * (x0 - x_ss));
  };
  struct Built {
    model::ReducedModel rm;
    MatrixXd V, W;
    double loop = 0;
  };
  auto build = [&](const Balancing& b, int r, const std::string& method) {
    Built out;
    const MatrixXd Tp = Sx * b.T, Tip = b.Tinv * Sxi;
    out.V = Tp.leftCols(r);
    out.W = Tip.topRows(r);
    if (method == "truncation")
      out.rm = project_truncation(pa, out.V, out.W, x_ss, u_ss);
    else
      out.rm = project_residualization(pa, Tp, Tip, r, x_ss, u_ss, &out.loop);
    return out;
  };
  const auto v0 = std::chrono::steady_clock::now();
  auto evaluate = [&](const Built& bt, const std::vector<Case>& cases, const std::vector<Trace>& full,
                      std::vector<Trace>* traces) {
    std::vector<CaseResult> res;
    for (size_t i = 0; i < cases.size(); ++i) {
      const Trace red = simulate_reduced(bt.rm, z0_of(bt.W, full[i]), full[i]);
      ++R.validation_sims;
      res.push_back(compare(cases[i], full[i], red));
      if (traces) traces->push_back(red);
    }
    return res;
  };

  // 5. choice of sizes, order and method
  std::vector<std::vector<int>> subsets;
  const int P = static_cast<int>(pool_rad.size());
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
  std::vector<std::string> methods;
  if (O.method == "auto")
    methods = {"truncation", "residualization"};
  else
    methods = {O.method};
  std::vector<int> orders;
  if (O.order > 0)
    orders = {O.order};
  else
    for (int r = O.min_order; r <= std::min(O.max_order, n); ++r) orders.push_back(r);
  std::vector<Balancing> bals;
  for (const auto& s : subsets) bals.push_back(balance(eg.Wc(s), eg.Wo(s), "empirical Gramian"));
  // every (sizes, method, order) candidate on the selection runs, on O.threads workers
  struct Job {
    size_t si;
    std::string meth;
    int r;
  };
  std::vector<Job> cjobs;
  for (size_t si = 0; si < subsets.size(); ++si)
    for (const auto& meth : methods)
      for (int r : orders) cjobs.push_back({si, meth, r});
  const int total = static_cast<int>(cjobs.size());
  R.candidates.assign(cjobs.size(), Candidate{});
  std::atomic<int> next{0}, done{0}, red_sims{0};
  std::mutex tick_mu;
  std::string worker_error;
  auto cworker = [&] {
    for (;;) {
      const int j = next.fetch_add(1);
      if (j >= total) break;
      const Job& jb = cjobs[static_cast<size_t>(j)];
      Candidate& cd = R.candidates[static_cast<size_t>(j)];
      cd.subset = subsets[jb.si];
      cd.method = jb.meth;
      cd.order = jb.r;
      if (jb.r <= bals[jb.si].rank) {
        try {
          const Built bt = build(bals[jb.si], jb.r, jb.meth);
          double fit = 0;
          int nf = 0;
          cd.ok = true;
          cd.stick_ok = true;
          for (size_t i = 0; i < O.selection.size(); ++i) {
            const Trace red = simulate_reduced(bt.rm, z0_of(bt.W, sel_full[i]), sel_full[i]);
            ++red_sims;
            const CaseResult cr = compare(O.selection[i], sel_full[i], red);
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
        } catch (const std::exception&) {
          cd.ok = false;  // e.g. a singular A22: this candidate is out
          cd.fit_selection = -1e9;
        }
      }
      const int d = ++done;
      std::lock_guard<std::mutex> lk(tick_mu);
      tick("choosing sizes and order", d, total);
    }
  };
  {
    std::vector<std::thread> th;
    for (int i = 1; i < std::max(1, O.threads); ++i) th.emplace_back(cworker);
    cworker();
    for (auto& x : th) x.join();
  }
  R.validation_sims += red_sims.load();
  tick("choosing sizes and order", total, total);
  // feasible: ok, stick-slip reproduced, fit >= target; smallest order, then best fit
  const Candidate* best = nullptr;
  for (const auto& c : R.candidates) {
    if (!(c.ok && c.stick_ok && c.fit_selection >= O.target_fit)) continue;
    if (!best || c.order < best->order || (c.order == best->order && c.fit_selection > best->fit_selection))
      best = &c;
  }
  if (!best)
    for (const auto& c : R.candidates) {
      if (!c.ok) continue;
      auto score = [](const Candidate& k) { return k.fit_selection + (k.stick_ok ? 50.0 : 0.0); };
      if (!best || score(c) > score(*best)) best = &c;
    }
  if (!best)
    throw InputError(config_path, "no reduced model stays bounded on the selection trajectories; "
                                  "try other [commission] sizes or orders");
  R.chosen = *best;
  size_t chosen_si = 0;
  for (size_t si = 0; si < subsets.size(); ++si)
    if (subsets[si] == best->subset) chosen_si = si;
  const Balancing& bch = bals[chosen_si];
  R.hankel_empirical.assign(bch.sigma.data(), bch.sigma.data() + bch.sigma.size());

  // 6. validation on the reported cases: the chosen model, plus comparisons
  tick("validation", 0, 1);
  const Built chosen = build(bch, best->order, best->method);
  R.residual_loop_gain = chosen.loop;
  auto report_model = [&](const Built& bt, const std::string& label, const std::string& meth) {
    ModelReport mr;
    mr.label = label;
    mr.method = meth;
    mr.order = bt.rm.order();
    mr.cases = evaluate(bt, O.validation, R.full_traces, &mr.traces);
    bool f;
    mr.max_real_eig = reduced_max_re(bt.rm, u_ss, &f);
    R.models.push_back(std::move(mr));
  };
  char lab[160];
  std::snprintf(lab, sizeof lab, "chosen: empirical, %s, r = %d", best->method.c_str(), best->order);
  report_model(chosen, lab, best->method);
  for (int r : {1, 4, 10})
    for (const char* meth : {"truncation", "residualization"}) {
      if (r > bch.rank || (r == best->order && best->method == meth)) continue;
      std::snprintf(lab, sizeof lab, "empirical, %s, r = %d", meth, r);
      report_model(build(bch, r, meth), lab, meth);
    }
  for (int r : {4, 10}) {
    if (r > blin.rank) continue;
    std::snprintf(lab, sizeof lab, "linear Gramians, truncation, r = %d", r);
    report_model(build(blin, r, "truncation"), lab, "truncation");
  }
  // stability of the chosen model from 3 to 30 rad/s
  for (double u : O.stability_speeds) {
    StabilityPoint sp;
    sp.omega = u;
    sp.full_max_re = max_real_eig(plant::linearize(m, p, u).A);
    bool found = false;
    sp.red_max_re = reduced_max_re(chosen.rm, u, &found);
    Trace in;
    for (int k = 0; k <= 2000; ++k) {
      in.t.push_back(0.01 * k);
      in.u.push_back(k == 0 ? u_ss : u);
    }
    const Trace red = simulate_reduced(chosen.rm, VectorXd::Zero(chosen.rm.order()), in);
    ++R.validation_sims;
    sp.red_bounded = red.ok;
    sp.red_bit_final = red.bit.empty() ? NAN : red.bit.back();
    R.stability.push_back(sp);
  }
  R.validation_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - v0).count();

  // 7. the linear-MPC model
  tick("linear MPC model", 0, 1);
  model::Artifact& a = R.artifact;
  {
    const plant::LinearModel l7 = plant::linearize(m, p, O.linear_omega);
    R.linear_max_re = max_real_eig(l7.A);
    Scaling s7 = make_scaling(m, p, O.linear_omega);
    s7.y(1) /= O.torque_weight;
    const MatrixXd S7 = s7.x.asDiagonal(), S7i = s7.x.cwiseInverse().asDiagonal();
    const Eigen::Matrix2d Y7 = s7.y.asDiagonal();
    StateSpace ss{S7i * l7.A * S7, S7i * l7.B * s7.u, Y7.inverse() * l7.C * S7, Y7.inverse() * l7.D * s7.u};
    VectorXd hk;
    const StateSpace red = reduce_linear(ss, O.linear_order, &hk, &R.linear_unstable_kept);
    a.linear.A = red.A;
    a.linear.B = red.B / s7.u;
    a.linear.C = Y7 * red.C;
    a.linear.D = Y7 * red.D / s7.u;
    a.linear.u_op = O.linear_omega;
    a.linear.y_op = l7.y0;
    a.linear_omega = O.linear_omega;
    a.linear_hankel.assign(hk.data(), hk.data() + hk.size());
  }
  // 8. the artifact
  a.tool_version = STICKSLIP_VERSION;
  a.config_name = m.name;
  a.config_hash = model::config_hash(m);
  a.created_utc = utc_now();
  a.method = best->method;
  a.omega_op = w;
  a.full_order = n;
  for (int i : best->subset) a.sizes.push_back(pool_rad[static_cast<size_t>(i)]);
  a.hankel = R.hankel_empirical;
  a.state_scale = sc.x;
  a.input_scale = sc.u;
  a.output_scale = sc.y;
  a.x_ss = x_ss;
  a.W = chosen.W;
  a.V = chosen.V;
  a.nonlinear = chosen.rm;
  double fit = 0;
  int nf = 0;
  for (const auto& c : R.models[0].cases)
    if (!c.stick_full) {
      fit += c.fit_bit;
      ++nf;
    }
  a.fit_percent = nf ? fit / nf : 0;
  R.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  R.cpu_seconds = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                  1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  return R;
}

}  // namespace stickslip::reduction
