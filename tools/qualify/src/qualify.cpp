// The closed-loop stage of commissioning (qualify.hpp): searches, held-out runs, the default law.
#include "stickslip/qualify/qualify.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include <unistd.h>

#include "stickslip/common/error.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/runtime/clock.hpp"
#include "stickslip/tune/search_space.hpp"

namespace stickslip::qualify {

namespace {

// The stage's progress and notes from its threads, one at a time (QualifyOptions::progress). A
// note on a terminal takes the bar's line, and the bar is drawn again below it.
class Progress {
 public:
  explicit Progress(const QualifyOptions& o)
      : f_(o.quiet ? nullptr : o.progress), quiet_(o.quiet), tty_(f_ && ::isatty(2)) {}
  void start(const std::string& stage, int total) {
    std::lock_guard<std::mutex> g(m_);
    stage_ = stage;
    total_ = total;
    done_ = 0;
    if (f_) f_(stage_, 0, total_);
  }
  void step() {
    std::lock_guard<std::mutex> g(m_);
    ++done_;
    if (f_) f_(stage_, std::min(done_, total_), total_);
  }
  void finish() {
    std::lock_guard<std::mutex> g(m_);
    if (f_ && done_ < total_) f_(stage_, total_, total_);  // a search that stopped short
    done_ = total_;
  }
  template <class... A>
  void note(const char* f, A... a) {
    if (quiet_) return;
    std::lock_guard<std::mutex> g(m_);
    if (tty_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, f, a...);
    std::fprintf(stderr, "\n");
    if (tty_ && !stage_.empty()) f_(stage_, std::min(done_, total_), total_);  // the bar again, below the note
  }

 private:
  std::function<void(const std::string&, int, int)> f_;
  bool quiet_, tty_;
  std::mutex m_;
  std::string stage_;
  int done_ = 0, total_ = 0;
};

// The runs of `sets` at the stage's slew limit on the well's targets.
std::vector<eval::ScenarioJob> jobs_of(const std::vector<std::string>& sets, double slew,
                                       const eval::WellTargets& t) {
  eval::SetOptions so;
  so.sets = sets;
  so.slews = {slew};
  so.targets = t;
  return eval::scenario_jobs(so);
}

class Stage {
 public:
  Stage(const plant::CheckedWell& w, const plant::SimOptions& so, const model::Artifact& art,
        const QualifyOptions& o)
      : w_(w), so_(so), o_(o), im_{&art.nonlinear, &art.linear}, targets_(eval::well_targets(w, so)) {}

  const eval::WellTargets& targets() const { return targets_; }

  // One controller's search over the main set (tools/tune), quiet: the stage reports.
  Tuned search(const std::string& c, const control::ControllerSettings& base, int global, int local,
               Progress& p) const {
    tune::TuneOptions t;
    t.on_evaluation = [&p] { p.step(); };
    t.controller = c;
    t.config = w_.config.name;
    t.scenarios.sets = {"main"};
    t.scenarios.slews = {o_.slew};
    t.global_evals = global;
    t.local_evals = local;
    t.quiet = true;
    const tune::TuneInputs in{w_.model, so_, base, im_, control::well_ratios(w_.figures), targets_};
    Tuned r{c, 0, tune::tune(t, in)};
    r.evaluations = static_cast<int>(r.result.history.size());
    p.note("closed loop: %-10s tuned: %d evaluations, %.0f s, objective %.2f -> %.2f", c.c_str(),
         r.evaluations, r.result.seconds, r.result.start.cost, r.result.best.cost);
    if (r.result.nlopt_errors > 0)  // NLopt's own code, in the tool's words
      p.note("closed loop: %-10s NLopt ended %d of its runs on error code %d: the search kept the best point "
             "it had found, from fewer evaluations than its budget", c.c_str(), r.result.nlopt_errors,
             r.result.nlopt_last_code);
    return r;
  }

  // Every (scenario, controller) run, `threads` at a time.
  std::vector<Row> runs(const control::ControllerSettings& shipped, const control::ControllerSettings& tuned,
                        const std::vector<std::string>& names, Progress& p) const {
    const auto jobs = jobs_of({"main", "robust", "phases"}, o_.slew, targets_);
    std::vector<Row> rows(jobs.size());
    struct Task {
      std::size_t row, cell;
    };
    std::vector<Task> tasks;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      rows[j].set = jobs[j].set;
      rows[j].scenario = jobs[j].spec.name;
      rows[j].t_ref = jobs[j].spec.t_ref();
      for (bool t : {false, true})
        for (const auto& n : names) {
          rows[j].cells.push_back({n, t, {}});
          tasks.push_back({j, rows[j].cells.size() - 1});
        }
    }
    p.start("closed loop: sets", static_cast<int>(tasks.size()));
    std::atomic<std::size_t> next{0};
    std::mutex failed_mutex;
    std::string failed;
    auto work = [&] {
      for (std::size_t k; (k = next++) < tasks.size();) {
        Cell& c = rows[tasks[k].row].cells[tasks[k].cell];
        const control::ControllerSettings& s = c.tuned ? tuned : shipped;
        try {
          c.kpi = eval::run_scenario(
                      w_.model, so_, jobs[tasks[k].row].spec,
                      [&](const control::Limits& l) { return control::make_controller(c.controller, s, w_.model, im_, l); },
                      s.omega_max)
                      .kpi;
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> g(failed_mutex);
          failed = c.controller + ": " + e.what();
        }
        p.step();
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < o_.threads; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    if (!failed.empty()) throw std::runtime_error("closed loop: " + failed);
    return rows;
  }

 private:
  const plant::CheckedWell& w_;
  const plant::SimOptions& so_;
  const QualifyOptions& o_;
  control::InternalModels im_;
  eval::WellTargets targets_;
};

// The settings with a search's best point in place.
control::ControllerSettings with_best(const Tuned& t, control::ControllerSettings s) {
  s = tune::with_params(t.result.space, s, t.result.best.x);
  if (t.controller == "softspeed") s.softspeed.estimate_period = t.result.best.estimate_period;
  return s;
}

double settle_of(const Row& r, const std::string& c, bool tuned) {
  for (const auto& x : r.cells)
    if (x.controller == c && x.tuned == tuned) return x.kpi.failed ? -1 : x.kpi.settle;
  return -1;
}

void mark_winners(std::vector<Row>& rows) {
  for (auto& r : rows) {
    double best = -1;
    for (const auto& c : r.cells) {
      const double s = c.kpi.failed ? -1 : c.kpi.settle;
      if (s >= 0 && (best < 0 || s < best - 1e-9)) {
        best = s;
        r.winner = c.controller + (c.tuned ? " (tuned)" : " (shipped)");
      }
    }
    if (best < 0) r.winner = "none";
  }
}

// The NMPC where it cures every main case and no tuned baseline beats it by more than a period;
// else the tuned controller with the lowest main-set objective.
void choose_default(QualifyResult& r, double period) {
  std::string lost;
  for (const auto& row : r.rows) {
    if (row.set != "main") continue;
    const double n = settle_of(row, "nmpc", true);
    if (n < 0) {
      lost = "does not settle in \"" + row.scenario + "\"";
      break;
    }
    for (const auto& c : row.cells) {
      if (!c.tuned || c.controller == "nmpc" || c.kpi.failed || c.kpi.settle < 0) continue;
      if (c.kpi.settle < n - period - 1e-9) {  // a tie within a period is no loss
        char b[160];
        std::snprintf(b, sizeof b, "loses \"%s\" to %s (%.2f s against %.2f s)", row.scenario.c_str(),
                      c.controller.c_str(), c.kpi.settle, n);
        lost = b;
        break;
      }
    }
    if (!lost.empty()) break;
  }
  if (lost.empty()) {
    r.default_law = "nmpc";
    r.default_reason = "the NMPC cures every main case, no tuned baseline faster by more than a period";
    return;
  }
  const Tuned* best = nullptr;
  for (const auto& t : r.searches)
    if (!best || t.result.best.cost < best->result.best.cost) best = &t;
  r.default_law = best->controller;
  r.default_reason = "the NMPC " + lost + "; " + best->controller +
                     " has the lowest main-set objective of the tuned controllers";
}

}  // namespace

QualifyResult qualify(const plant::CheckedWell& well, const plant::SimOptions& so,
                      const model::Artifact& art, const control::ControllerSettings& shipped,
                      const QualifyOptions& o) {
  for (const auto& b : o.baselines)
    if (b == "nmpc" || (!tune::is_mpc(b) && b != "softspeed" && b != "impedance"))
      throw InputError("baselines", "'" + b + "' is not a tunable baseline (softspeed, impedance, linear-mpc)");
  if (o.threads < 1) throw InputError("threads", "must be at least 1");
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = runtime::process_cpu_s();
  QualifyResult r;
  r.well = well.figures;
  r.shipped = shipped;
  r.threads = o.threads;
  const Stage st(well, so, art, o);
  r.targets = st.targets();
  // The runs are lockstep: the MPCs' wall-clock budget raised so no solve is cut by the load.
  control::ControllerSettings base = shipped;
  base.nmpc.max_time = base.linear_mpc.max_time = o.solve_time;
  // The searches, `threads` at a time, the NMPC's first (each baseline at least its budget).
  const int bg = std::max(o.min_global, o.nmpc_global), bl = std::max(o.min_local, o.nmpc_local);
  std::vector<std::string> names{"nmpc"};
  names.insert(names.end(), o.baselines.begin(), o.baselines.end());
  // The budgets' sum: each search also evaluates its starting point and its best one again;
  // SoftSpeed searches twice (period fixed, then estimated) around one start and one best.
  int budget = o.nmpc_global + o.nmpc_local + 2;
  for (const auto& b : o.baselines) budget += b == "softspeed" ? 2 * (bg + bl + 1) : bg + bl + 2;
  Progress progress(o);
  progress.start("closed loop: tuning", budget);
  r.searches.resize(names.size());
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t i; (i = next++) < names.size();) {
      try {
        r.searches[i] = i == 0 ? st.search("nmpc", base, o.nmpc_global, o.nmpc_local, progress)
                               : st.search(names[i], base, bg, bl, progress);
      } catch (...) {
        std::lock_guard<std::mutex> g(error_mutex);
        error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < o.threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  r.tuned = shipped;
  for (const auto& t : r.searches) r.tuned = with_best(t, r.tuned);
  progress.finish();
  progress.note("closed loop: every controller through the main, robust and phase sets (%d threads)", o.threads);
  control::ControllerSettings run_tuned = r.tuned;
  run_tuned.nmpc.max_time = run_tuned.linear_mpc.max_time = o.solve_time;
  r.rows = st.runs(base, run_tuned, names, progress);
  progress.finish();
  mark_winners(r.rows);
  choose_default(r, shipped.period);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_seconds = runtime::process_cpu_s() - c0;
  return r;
}

}  // namespace stickslip::qualify
