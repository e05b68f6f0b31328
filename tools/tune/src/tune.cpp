// The search of `stickslip tune` (tune.hpp): DIRECT-L in the box, then BOBYQA from its best.
#include "stickslip/tune/tune.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/delay_line.hpp"

namespace stickslip::tune {

double run_cost(const eval::ScenarioSpec& spec, const eval::Kpis& k) {
  if (!k.failed && k.settle >= 0) return k.settle;
  const double left = spec.t_end - spec.t_ref();
  return left + 5.0 * std::min(std::isfinite(k.ssi) ? k.ssi : 2.0, 2.0);
}

namespace {

// The inputs, the search space and the runs every evaluation goes through.
class Search {
 public:
  Search(const Search&) = delete;
  Search(const TuneOptions& o, const TuneInputs& in)
      : o_(o), in_(in), space_(search_space(o.controller, in.base, in.pm, in.im, in.well)) {
    keep_shipped(o.keep);
    plant::check_delay("--sensor-delay", o.sensor_delay);
    plant::check_delay("--actuation-delay", o.actuation_delay);
    eval::SetOptions sets = o.scenarios;
    sets.targets = in.targets;
    jobs_ = eval::scenario_jobs(sets);
    for (auto& j : jobs_) {
      j.spec.sensor_delay = o.sensor_delay;
      j.spec.actuation_delay = o.actuation_delay;
    }
  }

  const SearchSpace& space() const { return space_; }
  std::size_t runs() const { return jobs_.size(); }
  std::vector<Sample>& history() { return history_; }
  int nlopt_errors() const { return nlopt_errors_; }
  int nlopt_last_code() const { return nlopt_last_code_; }

  // The settings at x: every run, its KPIs and the summed cost.
  double evaluate(const std::vector<double>& x, bool estimate, const char* phase,
                  std::vector<RunKpis>* runs = nullptr) {
    control::ControllerSettings s = with_params(space_, in_.base, x);
    if (o_.controller == "softspeed") s.softspeed.estimate_period = estimate;
    double cost = 0;
    for (const auto& job : jobs_) {
      const eval::RunResult r = eval::run_scenario(
          in_.pm, in_.so, job.spec,
          [&](const control::Limits& l) { return control::make_controller(o_.controller, s, in_.pm, in_.im, l); },
          s.omega_max);
      cost += run_cost(job.spec, r.kpi);
      if (runs) runs->push_back({job.spec.name, job.spec.slew, r.kpi});
    }
    history_.push_back({x, estimate, cost, phase});
    if (o_.on_evaluation) o_.on_evaluation();
    if (o_.quiet) return cost;
    std::fprintf(stderr, "tune: %-10s %3zu %-6s cost %8.3f  ", o_.controller.c_str(), history_.size(), phase, cost);
    for (std::size_t i = 0; i < x.size(); ++i)
      std::fprintf(stderr, "%s %.4g  ", space_.params[i].key.c_str(), x[i]);
    std::fprintf(stderr, "%s\n", estimate ? "(period estimated)" : "");
    return cost;
  }

  // DIRECT-L over the box, then BOBYQA from its best; in unit coordinates z in [0, 1]^n.
  Sample minimise(bool estimate) {
    const std::size_t n = space_.params.size();
    struct Ctx {
      Search* s;
      bool estimate;
      const char* phase;
    } ctx{this, estimate, "global"};
    auto f = [](unsigned, const double* z, double*, void* data) {
      auto* c = static_cast<Ctx*>(data);
      return c->s->evaluate(c->s->from_unit(z), c->estimate, c->phase);
    };
    std::vector<double> z(n), lo(n, 0.0), hi(n, 1.0);
    for (std::size_t i = 0; i < n; ++i) z[i] = to_unit(i, space_.params[i].start);
    double fz = 0;
    run(NLOPT_GN_DIRECT_L, f, &ctx, lo, hi, z, o_.global_evals, fz);
    std::vector<double> zb = best_unit(estimate);
    ctx.phase = "local";
    run(NLOPT_LN_BOBYQA, f, &ctx, lo, hi, zb, o_.local_evals, fz);
    return best_sample(estimate);
  }

 private:
  void run(nlopt_algorithm alg, nlopt_func f, void* ctx, std::vector<double>& lo,
           std::vector<double>& hi, std::vector<double>& z, int evals, double& fz) {
    nlopt_opt opt = nlopt_create(alg, static_cast<unsigned>(z.size()));
    if (!opt) throw std::runtime_error("nlopt_create failed");
    nlopt_set_min_objective(opt, f, ctx);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_maxeval(opt, evals);
    if (alg == NLOPT_LN_BOBYQA) {
      const std::vector<double> step(z.size(), 0.05);
      nlopt_set_initial_step(opt, step.data());
      nlopt_set_xtol_rel(opt, 1e-3);
    }
    const nlopt_result res = nlopt_optimize(opt, z.data(), &fz);
    nlopt_destroy(opt);
    if (res < 0 && res != NLOPT_ROUNDOFF_LIMITED) {
      ++nlopt_errors_;
      nlopt_last_code_ = static_cast<int>(res);
      if (!o_.quiet)
        std::fprintf(stderr, "tune: %s stopped with NLopt code %d; the best point so far is kept\n",
                     nlopt_algorithm_name(alg), static_cast<int>(res));
    }
  }
  // `--keep`: those parameters out of the search (their shipped values stay in the settings).
  void keep_shipped(const std::vector<std::string>& keep) {
    for (const auto& k : keep) {
      const auto it = std::find_if(space_.params.begin(), space_.params.end(),
                                   [&](const TuneParam& p) { return p.key == k; });
      if (it == space_.params.end()) {
        std::string names;
        for (const auto& p : space_.params) names += (names.empty() ? "" : ", ") + p.key;
        throw InputError("--keep", "'" + k + "' is not a parameter of " + space_.controller +
                                       " (" + names + ")");
      }
      space_.params.erase(it);
    }
    if (space_.params.empty()) throw InputError("--keep", "leaves nothing to search");
  }
  double to_unit(std::size_t i, double v) const {
    const auto& p = space_.params[i];
    if (p.log) return std::clamp(std::log(std::max(v, p.lo) / p.lo) / std::log(p.hi / p.lo), 0.0, 1.0);
    return std::clamp((v - p.lo) / (p.hi - p.lo), 0.0, 1.0);
  }
  std::vector<double> from_unit(const double* z) const {
    std::vector<double> x(space_.params.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto& p = space_.params[i];
      const double u = std::clamp(z[i], 0.0, 1.0);
      x[i] = p.log ? p.lo * std::pow(p.hi / p.lo, u) : p.lo + u * (p.hi - p.lo);
      if (p.integer) x[i] = std::round(x[i]);
    }
    return x;
  }
  const Sample& best_of(bool estimate) const {
    const Sample* b = nullptr;
    for (const auto& h : history_)
      if (h.estimate_period == estimate && (!b || h.cost < b->cost)) b = &h;
    return *b;
  }
  Sample best_sample(bool estimate) const { return best_of(estimate); }
  std::vector<double> best_unit(bool estimate) const {
    const Sample& b = best_of(estimate);
    std::vector<double> z(b.x.size());
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = to_unit(i, b.x[i]);
    return z;
  }

  const TuneOptions& o_;
  const TuneInputs& in_;
  SearchSpace space_;
  std::vector<eval::ScenarioJob> jobs_;
  int nlopt_errors_ = 0, nlopt_last_code_ = 0;
  std::vector<Sample> history_;
};

std::vector<double> starts(const SearchSpace& sp) {
  std::vector<double> x;
  for (const auto& p : sp.params) x.push_back(p.start);
  return x;
}

}  // namespace

TuneResult tune(const TuneOptions& o) {
  const ConfigDoc doc = ConfigDoc::load(o.config);
  const plant::CheckedWell well = plant::load_checked_well(doc.root());
  TuneInputs in{well.model, plant::load_sim_options(doc.root()),
                control::load_well_settings(o.controllers, well.figures).settings, {},
                control::well_ratios(well.figures), {}};
  in.targets = eval::well_targets(well, in.so);
  std::optional<model::Artifact> art;  // the internal models point into it
  if (needs_artifact(o.controller)) {
    if (o.artifact.empty())
      throw InputError("--artifact", o.controller + " needs the commissioning artifact (stickslip commission)");
    std::filesystem::path p = o.artifact;
    if (std::filesystem::is_directory(p)) p /= model::kArtifactFileName;
    art = model::load_artifact(p, model::config_hash(in.pm));
    in.im = {&art->nonlinear, &art->linear};
  }
  return tune(o, in);
}

TuneResult tune(const TuneOptions& o, const TuneInputs& in) {
  const auto t0 = std::chrono::steady_clock::now();
  Search s(o, in);
  TuneResult r;
  r.space = s.space();
  const bool shipped_estimate = o.controller == "softspeed" && in.base.softspeed.estimate_period;
  s.evaluate(starts(r.space), shipped_estimate, "start", &r.start_runs);
  r.start = s.history().back();
  Sample best = s.minimise(false);
  if (o.controller == "softspeed" && o.try_estimated_period) {  // part of SoftSpeed's tuning
    const Sample est = s.minimise(true);
    if (est.cost < best.cost) best = est;
  }
  // Nothing better found, or better by no more than one control period a run (the settle time's
  // resolution: a gain below it is the search fitting the main set's rounding, which the held-out
  // runs do not share): the shipped setting.
  const double resolution = in.base.period * static_cast<double>(s.runs());
  if (r.start.cost <= best.cost + resolution) best = r.start;
  s.evaluate(best.x, best.estimate_period, "best", &r.best_runs);
  r.best = best;
  r.history = s.history();
  r.nlopt_errors = s.nlopt_errors();
  r.nlopt_last_code = s.nlopt_last_code();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace stickslip::tune
