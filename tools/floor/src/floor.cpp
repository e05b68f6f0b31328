// `stickslip floor` (floor.hpp): the controllers' runs and the oracle of each case.
#include "stickslip/floor/floor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "stickslip/runtime/clock.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/eval/evaluation.hpp"
#include "stickslip/eval/well_targets.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/well_figures.hpp"

namespace stickslip::floor {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// One controller to compare: its name for the factory, its settings, its label in the tables.
struct Contender {
  std::string name, label;
  control::ControllerSettings settings;
};

bool is_mpc(const std::string& name) { return name.find("mpc") != std::string::npos; }

// The plant, the internal models and every controller to run. Not copyable: the internal models
// point into the artifact.
class Bench {
 public:
  explicit Bench(const FloorOptions& o) {
    const ConfigDoc doc = ConfigDoc::load(o.config);
    const plant::CheckedWell well = plant::load_checked_well(doc.root());
    pm = well.model;
    figures = well.figures;
    so = plant::load_sim_options(doc.root());
    targets = eval::well_targets(well, so);  // eval's scenarios follow the well
    if (!(o.solve_time >= 0 && o.solve_time <= 60))
      throw InputError("--solve-time", "must be in [0, 60] s, got " + std::to_string(o.solve_time));
    settings = load(o.controllers, o.solve_time);
    if (!o.artifact.empty()) {
      std::filesystem::path p = o.artifact;
      if (std::filesystem::is_directory(p)) p /= model::kArtifactFileName;
      art.emplace(model::load_artifact(p, model::config_hash(pm)));
      im.nonlinear = &art->nonlinear;
      im.linear = &art->linear;
    }
    const auto& names = o.only.empty() ? control::controller_names() : o.only;
    for (const auto& n : names) add(n, n, settings);
    if (!o.tuned.empty()) {
      const control::ControllerSettings t = load(o.tuned, o.solve_time);
      same_limits(o.tuned, t);
      for (const auto& n : names) add(n, n + " tuned", t);
    }
    for (const auto& [name, file] : o.extra) {
      const control::ControllerSettings s = load(file, o.solve_time);
      same_limits(file, s);
      add(name, name + " (" + std::filesystem::path(file).stem().string() + ")", s);
    }
    if (contenders.empty()) throw InputError("--only", "no controller to run");
  }
  Bench(const Bench&) = delete;

  plant::Model pm;
  plant::WellFigures figures;
  plant::SimOptions so;
  eval::WellTargets targets;
  control::ControllerSettings settings;
  std::optional<model::Artifact> art;
  control::InternalModels im;
  std::vector<Contender> contenders;

 private:
  void same_limits(const std::string& file, const control::ControllerSettings& s) const {
    if (s.omega_max != settings.omega_max)
      throw InputError(file, "omega_max " + std::to_string(s.omega_max) + " differs from --controllers' " +
                                 std::to_string(settings.omega_max) + ": the limits must be the same");
  }
  // A controllers file as eval reads it: what it leaves out derived for the well, then checked.
  control::ControllerSettings load(const std::string& file, double solve_time) const {
    control::ControllerSettings s = control::load_well_settings(file, figures).settings;
    if (solve_time > 0) s.nmpc.max_time = s.linear_mpc.max_time = solve_time;
    return s;
  }
  void add(const std::string& name, const std::string& label, const control::ControllerSettings& s) {
    if (is_mpc(name) && !art) {
      std::fprintf(stderr, "floor: %s skipped: no --artifact\n", label.c_str());
      return;
    }
    if (std::find(control::controller_names().begin(), control::controller_names().end(), name) ==
        control::controller_names().end())
      throw InputError("--only/--extra", "'" + name + "' is not a controller (stiff-pi softspeed impedance linear-mpc nmpc)");
    contenders.push_back({name, label, s});
  }
};

std::string case_name(const eval::ScenarioJob& j) {
  char b[96];
  std::snprintf(b, sizeof b, "%s (%s, %g rad/s^2)", j.spec.name.c_str(), j.set.c_str(), j.spec.slew);
  return b;
}

std::string settle_text(double s) {
  char b[32];
  if (std::isfinite(s) && s >= 0) std::snprintf(b, sizeof b, "%.2f s", s);
  else std::snprintf(b, sizeof b, "never");
  return b;
}

// Every contender's run of the case; the oracle from the fastest admissible ones (or the one
// asked for), the best of them kept.
CaseFloor run_case(const Bench& b, const FloorOptions& o, const eval::ScenarioJob& job,
                   const FloorProgress& progress) {
  CaseFloor c;
  c.job = job;
  const std::string name = case_name(job);
  const auto t0 = Clock::now();
  std::vector<std::pair<std::string, eval::RunResult>> starts;  // admissible runs
  for (const auto& k : b.contenders) {
    auto factory = [&](const control::Limits& lim) {
      return control::make_controller(k.name, k.settings, b.pm, b.im, lim);
    };
    eval::RunResult r = eval::run_scenario(b.pm, b.so, job.spec, factory, b.settings.omega_max);
    c.runs.push_back({k.label, r.kpi});
    if (progress) progress(name + ": " + k.label + " settles " + settle_text(r.kpi.settle), false);
    const bool wanted = o.warm_start.empty() || k.label == o.warm_start;
    if (!r.kpi.failed && r.kpi.violations == 0 && wanted) starts.emplace_back(k.label, std::move(r));
  }
  c.controllers_seconds = since(t0);
  if (starts.empty())
    throw std::runtime_error("floor: " + name + ": " +
                             (o.warm_start.empty() ? "no controller ran within its limits"
                                                   : "no run of '" + o.warm_start + "' within its limits"));
  std::stable_sort(starts.begin(), starts.end(), [](const auto& x, const auto& y) {
    return settle_or_inf(x.second.kpi) < settle_or_inf(y.second.kpi);
  });
  starts.resize(std::min<std::size_t>(starts.size(), static_cast<std::size_t>(std::max(1, o.starts))));
  const eval::RunResult& fastest = starts.front().second;
  OracleOptions oo = o.oracle;
  c.torque_cap = std::max(b.settings.torque_max, fastest.kpi.max_torque);
  c.cap_from_warm_start = fastest.kpi.max_torque > b.settings.torque_max;
  oo.torque_cap = c.torque_cap;
  for (const auto& [label, warm] : starts) {
    auto on_eval = [&, lbl = label](const GoalRound& g, int runs, double best) {
      if (!progress) return;
      char line[200];
      std::snprintf(line, sizeof line, "%s: oracle from %s, goal %.2f s, plant run %d, best %s", name.c_str(),
                    lbl.c_str(), g.goal, runs, settle_text(best).c_str());
      progress(line, true);
    };
    const double period = warm.trace.t.size() > 1 ? warm.trace.t[1] - warm.trace.t[0] : b.settings.period;
    OracleResult r = solve_oracle(b.pm, b.so, job.spec, b.settings.omega_max, warm, period, oo, on_eval);
    c.starts.push_back({label, r.warm.settle, r.run.kpi.settle, r.runs, r.cpu_seconds});
    if (progress) {
      char line[240];
      std::snprintf(line, sizeof line, "%s: from %s (%s, its fit %s): %s, %d plant runs, %.1f s wall, %.1f s CPU",
                    name.c_str(), label.c_str(), settle_text(r.warm.settle).c_str(),
                    settle_text(r.warm_fit.settle).c_str(), settle_text(r.run.kpi.settle).c_str(), r.runs,
                    r.seconds, r.cpu_seconds);
      progress(line, false);
    }
    const bool better = c.starts.size() == 1 ||
                        (admissible(r.run.kpi, c.torque_cap) && settle_or_inf(r.run.kpi) < settle_or_inf(c.oracle.run.kpi));
    if (better) {
      c.oracle = std::move(r);
      c.warm_start = label;
    }
  }
  if (progress) progress(name + ": floor " + settle_text(c.oracle.run.kpi.settle) + " (from " + c.warm_start + ")", false);
  return c;
}

}  // namespace

double settle_ratio(double settle, double floor_settle) {
  const double s = settle < 0 ? INFINITY : settle, f = floor_settle < 0 ? INFINITY : floor_settle;
  if (!std::isfinite(f)) return NAN;
  if (!std::isfinite(s)) return INFINITY;
  if (f <= 0) return s <= 0 ? 1.0 : INFINITY;
  return s / f;
}

namespace {

void check_options(const FloorOptions& o, const Bench& b) {
  const OracleOptions& a = o.oracle;
  check_algorithm(a.algorithm);
  auto positive = [](const char* key, double v) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError(key, "must be > 0, got " + std::to_string(v));
  };
  positive("--knot-spacing", a.knot_spacing);
  positive("--fd-step", a.fd_step);
  positive("--max-knots", a.max_knots);
  positive("--runs-per-goal", a.runs_per_goal);
  if (a.goals < 0) throw InputError("--goals", "must be >= 0, got " + std::to_string(a.goals));
  if (a.polish_runs < 0) throw InputError("--polish-runs", "must be >= 0, got " + std::to_string(a.polish_runs));
  if (a.horizon < 0) throw InputError("--horizon", "must be >= 0 (0: from the warm start), got " + std::to_string(a.horizon));
  if (o.warm_start.empty()) return;
  std::string labels;
  for (const auto& k : b.contenders) {
    if (k.label == o.warm_start) return;
    labels += (labels.empty() ? "" : ", ") + k.label;
  }
  throw InputError("--warm-start", "'" + o.warm_start + "' is not among the controllers run (" + labels + ")");
}

}  // namespace

FloorReport compute_floor(const FloorOptions& o, const FloorProgress& progress) {
  const auto t0 = Clock::now();
  const double c0 = runtime::thread_cpu_s();
  const Bench b(o);
  check_options(o, b);
  FloorReport r;
  r.well = b.pm.name;
  r.config = o.config;
  r.t1 = b.figures.t1;
  r.torque_max = b.settings.torque_max;
  eval::EvalOptions eo;
  eo.solve_time = o.solve_time;
  r.timing = eval::timing_mode(eo, 0);
  eval::SetOptions sets = o.scenarios;
  sets.targets = b.targets;
  r.scenarios = b.targets.rule;
  if (progress) progress("scenarios from the well: " + r.scenarios, false);
  for (const auto& job : eval::scenario_jobs(sets)) r.cases.push_back(run_case(b, o, job, progress));
  r.seconds = since(t0);
  r.cpu_seconds = runtime::thread_cpu_s() - c0;
  return r;
}

std::vector<std::string> slower_cases(const FloorReport& r) {
  std::vector<std::string> out;
  for (const auto& c : r.cases) {
    const double f = settle_or_inf(c.oracle.run.kpi);
    for (const auto& run : c.runs)
      if (settle_or_inf(run.kpi) < f - 1e-9)
        out.push_back(case_name(c.job) + ": floor " + settle_text(c.oracle.run.kpi.settle) + ", " +
                      run.label + " " + settle_text(run.kpi.settle));
  }
  return out;
}

}  // namespace stickslip::floor
