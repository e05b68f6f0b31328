// The oracle of one scenario (oracle.hpp): goals bisected, a local NLopt search per goal.
#include "stickslip/floor/oracle.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>

#include "stickslip/common/error.hpp"
#include "stickslip/floor/playback.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::floor {

double settle_or_inf(const eval::Kpis& k) {
  return (k.failed || k.settle < 0) ? INFINITY : k.settle;
}

bool admissible(const eval::Kpis& k, double torque_cap) {
  return !k.failed && k.violations == 0 && k.max_torque <= torque_cap * (1 + 1e-12);
}

namespace {

nlopt_algorithm algorithm_of(const std::string& name) {
  if (name == "slsqp") return NLOPT_LD_SLSQP;
  if (name == "bobyqa") return NLOPT_LN_BOBYQA;
  if (name == "cobyla") return NLOPT_LN_COBYLA;
  if (name == "sbplx") return NLOPT_LN_SBPLX;
  throw InputError("--algorithm", "'" + name + "' is not one of slsqp, bobyqa, cobyla, sbplx");
}

// The profile's knots: t0 + j * spacing, j = 0..n; slope j on [t_j, t_j+1); held after t_n.
struct Knots {
  double t0 = 0, spacing = 0.1;
  int n = 1;
  double end() const { return t0 + spacing * n; }
};

Knots make_knots(const eval::ScenarioSpec& spec, const eval::Kpis& warm, const OracleOptions& o) {
  Knots k;
  k.t0 = spec.t_ref();
  double h = o.horizon > 0 ? o.horizon : std::clamp(settle_or_inf(warm) + 1.5, 1.5, 6.0);
  h = std::min(h, spec.t_end - k.t0 - 5.0);  // the KPI's last 5 s in band stay in the run
  if (!(h > 0)) throw InputError("floor", "scenario '" + spec.name + "' leaves no time after t_ref");
  k.n = std::clamp(static_cast<int>(std::ceil(h / o.knot_spacing - 1e-9)), 1, std::max(1, o.max_knots));
  k.spacing = h / k.n;
  return k;
}

// The ticks of a run a goal constrains: [first, last] (indices into the trace).
struct Window {
  std::size_t first = 0, last = 0;
  std::size_t size() const { return last >= first ? last - first + 1 : 0; }
};

class Search {
 public:
  Search(const plant::Model& model, const plant::SimOptions& sim, const eval::ScenarioSpec& spec,
         double omega_max, const eval::RunResult& warm, double period, const OracleOptions& o,
         const OracleProgress& progress)
      : model_(model), sim_(sim), spec_(spec), omega_max_(omega_max), period_(period), o_(o),
        progress_(progress), base_(warm.trace.setpoint), knots_(make_knots(spec, warm.kpi, o)),
        windowed_(spec), schedule_(base_.size()) {
    windowed_.t_end = std::min(spec.t_end, knots_.end() + 5.5);  // a settle within the horizon fits its 5 s
    target_ = spec.target_end();
    slew_ = spec.slew;
  }

  OracleResult solve() {
    OracleResult res;
    schedule_ = base_;  // the warm start replayed: the first candidate
    res.warm = full_run(true).kpi;
    x_best_ = fit_warm_start();
    fill_schedule(x_best_);
    res.warm_fit = full_run(false).kpi;
    search_goals(res);
    polish(res);
    res.run = best_run_;
    res.schedule = best_schedule_;
    res.from_search = from_search_;
    for (int j = 0; j <= knots_.n; ++j) res.knot_times.push_back(knots_.t0 + j * knots_.spacing);
    res.runs = runs_;
    return res;
  }

 private:
  // Goals below the best settle time so far: a step of 10 % of it, grown by half after a goal
  // met, halved after one missed, down to one tick.
  void search_goals(OracleResult& res) {
    const double latest = spec_.t_end - spec_.t_ref() - 5.0;
    double step = std::max(2 * period_, 0.1 * std::min(best_settle_, latest));
    for (int g = 0; g < o_.goals && step >= period_ - 1e-9; ++g) {
      const double hi = std::min(best_settle_, latest);
      round_ = {hi - step, best_settle_, 0};
      if (round_.goal <= 0) break;
      local_search(o_.algorithm);
      round_.best_settle = best_settle_;
      res.rounds.push_back(round_);
      step *= best_settle_ <= round_.goal + 1e-9 ? 1.5 : 0.5;
    }
  }

  // The best schedule polished: BOBYQA on a piecewise-linear correction to it (0 at the
  // horizon's end; the playback keeps the limits), for one tick better at a time.
  void polish(OracleResult& res) {
    if (!std::isfinite(best_settle_) || o_.polish_runs <= 0) return;
    for (int g = 0; g < 3; ++g) {
      polish_base_ = best_schedule_;
      mode_ = Mode::Correction;
      x_best_.assign(static_cast<std::size_t>(knots_.n), 0.0);
      round_ = {best_settle_ - period_, best_settle_, 0};
      const double before = best_settle_;
      local_search("bobyqa", o_.polish_runs);
      mode_ = Mode::Slopes;
      round_.best_settle = best_settle_;
      res.rounds.push_back(round_);
      if (!(best_settle_ < before)) break;
    }
  }

  // Slopes that follow the warm start's setpoints at the knots as closely as the slew allows.
  std::vector<double> fit_warm_start() const {
    std::vector<double> s(static_cast<std::size_t>(knots_.n));
    double u = spec_.r0;
    for (int j = 0; j < knots_.n; ++j) {
      const double want = base_at(knots_.t0 + (j + 1) * knots_.spacing);
      s[static_cast<std::size_t>(j)] = std::clamp((want - u) / knots_.spacing, -slew_, slew_);
      u += s[static_cast<std::size_t>(j)] * knots_.spacing;
    }
    return s;
  }
  double base_at(double t) const {
    const long k = std::clamp(std::lround(t / period_), 0L, static_cast<long>(base_.size()) - 1);
    return base_[static_cast<std::size_t>(k)];
  }

  void fill_schedule(const std::vector<double>& x) {
    if (mode_ == Mode::Slopes) fill_slopes(x);
    else fill_correction(x);
  }

  // The polish's setpoints: its base plus x interpolated on the knots (0 at and after t_n).
  void fill_correction(const std::vector<double>& x) {
    for (std::size_t k = 0; k < schedule_.size(); ++k) {
      const double t = static_cast<double>(k) * period_;
      double c = 0;
      if (t >= knots_.t0 - 1e-9 && t < knots_.end() - 1e-9) {
        const double s = (t - knots_.t0) / knots_.spacing;
        const int j = std::clamp(static_cast<int>(std::floor(s + 1e-9)), 0, knots_.n - 1);
        const double f = std::clamp(s - j, 0.0, 1.0);
        const double next = j + 1 < knots_.n ? x[static_cast<std::size_t>(j + 1)] : 0.0;
        c = (1 - f) * x[static_cast<std::size_t>(j)] + f * next;
      }
      schedule_[k] = c == 0 ? polish_base_[k] : polish_base_[k] + c;
    }
  }

  // The setpoints of slopes x: r0 until t0, then the pieces, then held.
  void fill_slopes(const std::vector<double>& x) {
    for (std::size_t k = 0; k < schedule_.size(); ++k) {
      const double t = static_cast<double>(k) * period_;
      double u = spec_.r0;
      if (t > knots_.t0) {
        const double s = std::min((t - knots_.t0) / knots_.spacing, static_cast<double>(knots_.n));
        const int whole = std::min(static_cast<int>(std::floor(s + 1e-9)), knots_.n);
        for (int j = 0; j < whole; ++j) u += x[static_cast<std::size_t>(j)] * knots_.spacing;
        if (whole < knots_.n) u += x[static_cast<std::size_t>(whole)] * (s - whole) * knots_.spacing;
      }
      schedule_[k] = u;
    }
  }

  eval::RunResult play(const eval::ScenarioSpec& spec) {
    eval::RunResult r = eval::run_scenario(model_, sim_, spec, playback_factory(period_, schedule_), omega_max_);
    ++runs_;
    ++round_.runs;
    if (progress_) progress_(round_, runs_, std::isfinite(best_settle_) ? best_settle_ : -1);
    return r;
  }

  // The whole scenario on schedule_; kept if it is the best admissible candidate so far.
  eval::RunResult full_run(bool replay) {
    eval::RunResult r = play(spec_);
    const double s = settle_or_inf(r.kpi);
    if (best_schedule_.empty() || (admissible(r.kpi, o_.torque_cap) && s < best_settle_)) {
      if (admissible(r.kpi, o_.torque_cap)) best_settle_ = s;
      best_schedule_ = schedule_;
      best_run_ = r;
      from_search_ = !replay;
    }
    return r;
  }

  // A search run of slopes x on the window; a run that may beat the best is run whole.
  eval::RunResult search_run(const std::vector<double>& x) {
    fill_schedule(x);
    eval::RunResult r = play(windowed_);
    // The window's settle is at most the whole run's: only a shorter one can be a better candidate.
    if (admissible(r.kpi, o_.torque_cap) && settle_or_inf(r.kpi) < best_settle_) {
      const double before = best_settle_;
      full_run(false);
      if (best_settle_ < before) x_best_ = x;
    }
    return r;
  }

  Window window() const {
    Window w;
    const double dt = period_;
    w.first = static_cast<std::size_t>(std::ceil((spec_.t_ref() + round_.goal) / dt - 1e-9));
    w.last = static_cast<std::size_t>(std::floor(windowed_.t_end / dt + 1e-9));
    return w;
  }

  // ---- slsqp: constraints per tick, gradients by forward differences ----
  struct Point {
    std::vector<double> x, c, dc;  // constraints and their Jacobian (row per constraint)
    double f = 0;
    std::vector<double> df;
    bool has_grad = false;
  };

  // Constraints of a run: the band at each tick of the window, then the torque cap.
  void constraints_of(const eval::RunResult& r, std::vector<double>& c, double& f) const {
    const Window w = window();
    const double b = 0.05 * std::abs(target_);
    c.assign(w.size() + (std::isfinite(o_.torque_cap) ? 1 : 0), 1.0);
    const auto& tr = r.trace;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::size_t k = w.first + i;
      if (r.kpi.failed || k >= tr.t.size()) continue;  // a failed run: every constraint broken
      const double e = tr.bit[k] - target_;
      c[i] = (e * e - b * b) / (2 * b * std::abs(target_));  // ~ (|e| - b) / r at the band's edge
    }
    if (std::isfinite(o_.torque_cap)) c.back() = r.kpi.failed ? 1.0 : (r.kpi.max_torque - o_.torque_cap) / o_.torque_cap;
    f = 0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const double tau = tr.t[k] - spec_.t_ref();
      if (tau < 0) continue;
      const double e = (tr.bit[k] - target_) / target_;
      f += tau * e * e * period_;
    }
    if (r.kpi.failed) f = 1e3;
  }

  const Point& point(const double* x, unsigned n, bool grad) {
    const std::vector<double> xv(x, x + n);
    if (pt_.x == xv && (pt_.has_grad || !grad)) return pt_;
    if (pt_.x != xv) {
      pt_ = Point{};
      pt_.x = xv;
      constraints_of(search_run(xv), pt_.c, pt_.f);
    }
    if (grad) {
      const std::size_t m = pt_.c.size();
      pt_.dc.assign(m * n, 0.0);
      pt_.df.assign(n, 0.0);
      std::vector<double> xp = xv, cp;
      for (unsigned j = 0; j < n; ++j) {
        // forward inside the box, backward at its upper edge
        const double h = xv[j] + o_.fd_step <= slew_ ? o_.fd_step : -o_.fd_step;
        xp[j] = xv[j] + h;
        double fp = 0;
        constraints_of(search_run(xp), cp, fp);
        xp[j] = xv[j];
        for (std::size_t i = 0; i < m; ++i) pt_.dc[i * n + j] = (cp[i] - pt_.c[i]) / h;
        pt_.df[j] = (fp - pt_.f) / h;
      }
      pt_.has_grad = true;
    }
    return pt_;
  }

  static double slsqp_objective(unsigned n, const double* x, double* grad, void* data) {
    auto* s = static_cast<Search*>(data);
    s->stop_if_spent();
    const Point& p = s->point(x, n, grad != nullptr);
    if (grad) std::copy(p.df.begin(), p.df.end(), grad);
    return p.f;
  }
  static void slsqp_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
    auto* s = static_cast<Search*>(data);
    const Point& p = s->point(x, n, grad != nullptr);
    std::copy(p.c.begin(), p.c.begin() + m, result);
    if (grad) std::copy(p.dc.begin(), p.dc.begin() + static_cast<long>(m) * n, grad);
  }

  // ---- derivative-free: the band excursion after the goal and the torque excess ----
  static double free_objective(unsigned n, const double* x, double*, void* data) {
    auto* s = static_cast<Search*>(data);
    s->stop_if_spent();
    std::vector<double> c;
    double f = 0;
    s->constraints_of(s->search_run(std::vector<double>(x, x + n)), c, f);
    double j = 0;
    for (double ci : c) j += std::max(0.0, ci) * std::max(0.0, ci);
    return j;
  }

  void stop_if_spent() {
    if (round_.runs >= budget_ && opt_) nlopt_force_stop(opt_);
  }

  // One local search for the round's goal, from the best profile so far.
  void local_search(const std::string& algorithm, int runs = 0) {
    const unsigned n = static_cast<unsigned>(x_best_.size());
    const nlopt_algorithm alg = algorithm_of(algorithm);
    budget_ = runs > 0 ? runs : o_.runs_per_goal;
    opt_ = nlopt_create(alg, n);
    if (!opt_) throw std::runtime_error("nlopt_create failed");
    // slopes within the slew; corrections within the speed range (the playback keeps the limits)
    const double box = mode_ == Mode::Slopes ? slew_ : omega_max_;
    const std::vector<double> lo(n, -box), hi(n, box);
    nlopt_set_lower_bounds(opt_, lo.data());
    nlopt_set_upper_bounds(opt_, hi.data());
    if (alg == NLOPT_LD_SLSQP) {
      pt_ = Point{};
      const unsigned m = static_cast<unsigned>(window().size() + (std::isfinite(o_.torque_cap) ? 1 : 0));
      const std::vector<double> tol(m, 1e-6);
      nlopt_set_min_objective(opt_, &Search::slsqp_objective, this);
      nlopt_add_inequality_mconstraint(opt_, m, &Search::slsqp_constraints, this, tol.data());
      nlopt_set_xtol_abs1(opt_, 1e-4);
    } else {
      const std::vector<double> step(n, mode_ == Mode::Slopes ? 0.2 * slew_ : 0.3);
      nlopt_set_initial_step(opt_, step.data());
      nlopt_set_min_objective(opt_, &Search::free_objective, this);
      nlopt_set_stopval(opt_, 0.0);  // the goal met
      nlopt_set_xtol_abs1(opt_, 1e-4);
    }
    nlopt_set_maxeval(opt_, budget_);
    std::vector<double> x = x_best_;
    double f = 0;
    const nlopt_result rc = nlopt_optimize(opt_, x.data(), &f);
    nlopt_destroy(opt_);
    opt_ = nullptr;
    if (rc < 0 && rc != NLOPT_ROUNDOFF_LIMITED && rc != NLOPT_FORCED_STOP && rc != NLOPT_FAILURE)
      std::fprintf(stderr, "floor: %s stopped with NLopt code %d; the best profile so far is kept\n",
                   algorithm.c_str(), static_cast<int>(rc));
  }

  enum class Mode { Slopes, Correction };
  Mode mode_ = Mode::Slopes;
  std::vector<double> polish_base_;
  int budget_ = 0;
  const plant::Model& model_;
  const plant::SimOptions& sim_;
  const eval::ScenarioSpec& spec_;
  const double omega_max_, period_;
  const OracleOptions& o_;
  const OracleProgress& progress_;
  const std::vector<double> base_;
  const Knots knots_;
  eval::ScenarioSpec windowed_;  // the scenario cut after the window: the search's runs
  double target_ = 0, slew_ = 0;
  std::vector<double> schedule_, x_best_, best_schedule_;
  eval::RunResult best_run_;
  double best_settle_ = INFINITY;
  bool from_search_ = false;
  GoalRound round_;
  Point pt_;
  nlopt_opt opt_ = nullptr;
  int runs_ = 0;
};

}  // namespace

void check_algorithm(const std::string& name) { (void)algorithm_of(name); }

OracleResult solve_oracle(const plant::Model& model, const plant::SimOptions& sim,
                          const eval::ScenarioSpec& spec, double omega_max,
                          const eval::RunResult& warm, double period, const OracleOptions& o,
                          const OracleProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = runtime::thread_cpu_s();
  check_algorithm(o.algorithm);
  if (warm.trace.setpoint.empty()) throw InputError("floor", "the warm start '" + warm.controller + "' has no trace");
  Search s(model, sim, spec, omega_max, warm, period, o, progress);
  OracleResult r = s.solve();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_seconds = runtime::thread_cpu_s() - c0;
  return r;
}

}  // namespace stickslip::floor
