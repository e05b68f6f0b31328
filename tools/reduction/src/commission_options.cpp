// The [commission] table and the defaults derived from the well (commission.hpp): every speed,
// time and size it leaves out follows a rule on the well's figures (T1, drilling range, drive's
// top speed and slew) and the stability of its steady rotation; docs/commissioning.md
// "Defaults from the well".
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "stickslip/common/error.hpp"
#include "stickslip/eval/well_targets.hpp"
#include "stickslip/reduction/balance.hpp"
#include "stickslip/reduction/commission.hpp"

namespace stickslip::reduction {

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
std::string nums(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + num(x);
  return "[" + s + "]";
}

double max_re_at(const plant::Model& m, double w, int& count) {
  ++count;
  return max_real_eig(plant::linearize(m, m.nominal, w).A);
}

// Relative perturbation sizes of the default pool (of the operating point): the thesis's
// {0.1, 0.5, 1, 2} rad/s at 10 rad/s, i.e. its scaled sizes (section 3.2).
constexpr double kPoolShares[] = {0.01, 0.05, 0.1, 0.2};
// Durations in first torsional periods: a step settles within a few T1 after its ramp; a
// stick-slip run from rest has its SSI and period taken over its second half (>= 4 periods).
constexpr double kStepPause = 0.5, kSelectionSettle = 4, kValidationSettle = 5;
constexpr double kSelectionStick = 8, kValidationStick = 11;

double up_to(double v, double q) { return std::ceil(v / q - 1e-9) * q; }
double nearest(double v, double q) { return std::round(v / q) * q; }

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

// The rules, applied in dependency order, each recorded in O.choices.
class Rules {
 public:
  Rules(const std::optional<ConfigTable>& t, CommissionOptions& O) : t_(t), O_(O), F_(O.figures) {}

  bool given(const char* key) const { return t_ && t_->has(key); }
  void note(const char* key, const std::string& value, const std::string& rule, const std::string& source) {
    O_.choices.push_back({key, value, given(key) ? "given in [commission]" : rule,
                          given(key) ? "" : source, given(key)});
  }

  double largest_size() const {
    if (!O_.sizes.empty()) return *std::max_element(O_.sizes.begin(), O_.sizes.end());
    return O_.size_pool.back();
  }

  void operating_point() {
    const double thr = F_.threshold;
    const std::string src = "threshold " + num(thr) + " rad/s (the full linearization is stable from there to "
                            "top_drive.speed_max = " + num(F_.speed_max) + " rad/s; largest real part just below it " +
                            num(F_.max_re_below) + " 1/s)";
    if (given("omega")) {
      note("omega", num(O_.omega), "", "");
      return;
    }
    double w;
    std::string rule;
    if (given("sizes") || given("size_pool")) {
      w = up_to(thr + largest_size(), 1.0);
      rule = "threshold + the largest perturbation size (" + num(largest_size()) + " rad/s), up to a whole rad/s";
    } else {
      w = up_to(thr / (1 - kPoolShares[3]), 1.0);
      rule = "the lowest whole rad/s w with w - 0.2 w >= threshold: the largest perturbation (20 % of w) "
             "keeps every Gramian run above the threshold";
    }
    if (thr <= 0) {  // stable everywhere: centred on the drilling range's lowest target
      w = up_to(F_.drilling_lo, 1.0);
      rule = "steady rotation is stable at every speed scanned: the drilling range's lowest target, up to a whole rad/s";
    }
    if (w > F_.speed_max) {
      w = F_.speed_max;
      rule += "; capped at top_drive.speed_max (the margin above the threshold is only " + num(w - thr) + " rad/s)";
    }
    O_.omega = w;
    note("omega", num(w), rule, src);
  }

  void sizes() {
    if (given("sizes")) note("sizes", nums(O_.sizes), "", "");
    if (!given("size_pool")) {
      O_.size_pool.clear();
      for (double s : kPoolShares) O_.size_pool.push_back(s * O_.omega);
    }
    note("size_pool", nums(O_.size_pool), "{1, 5, 10, 20} % of omega (the thesis's scaled sizes)",
         "omega = " + num(O_.omega) + " rad/s");
  }

  // A step target that differs from the operating point: else one halfway down to the threshold.
  double step_target(double target) const {
    if (std::abs(target - O_.omega) >= 0.5) return target;
    return nearest(0.5 * (O_.omega + std::max(F_.threshold, 0.5 * O_.omega)), 0.1);
  }
  Case step(const char* what, double u1, double settle) const {
    Case c;
    c.u0 = O_.omega;
    c.u1 = step_target(u1);
    c.t_step = nearest(kStepPause * F_.t1, 0.1);
    c.duration = up_to(c.t_step + std::abs(c.u1 - c.u0) / F_.slew + settle * F_.t1, 0.1);
    c.name = std::string(what) + "step " + num(c.u0) + "->" + num(c.u1);
    return c;
  }
  Case stick(const char* what, double u, double periods) const {
    Case c;
    c.from_rest = true;
    c.u0 = c.u1 = u;
    c.t_step = 0;
    c.duration = up_to(periods * F_.t1, 0.1);
    c.name = std::string(what) + "stick-slip at " + num(u) + " from rest";
    return c;
  }

  void runs() {
    const double hi_mid = 0.5 * (F_.drilling_hi + F_.speed_max);
    const std::string times = "t_step " + num(kStepPause) + " T1, steps last t_step + ramp (slew " + num(F_.slew) +
                              " rad/s^2) + ";
    const std::string src = "T1 = " + num(F_.t1) + " s, drilling range " + num(F_.drilling_lo) + "-" +
                            num(F_.drilling_hi) + " rad/s, speed_max " + num(F_.speed_max) + " rad/s, threshold " +
                            num(F_.threshold) + " rad/s";
    if (!given("selection")) {
      O_.selection = {step("select: ", O_.omega + largest_size(), kSelectionSettle),
                      step("select: ", hi_mid, kSelectionSettle)};
      if (F_.stick_lo > 0) {
        double u = nearest(0.5 * (F_.stick_lo + F_.threshold), 0.5);
        if (!(u >= F_.stick_lo && u < F_.threshold)) u = F_.stick_lo;
        O_.selection.push_back(stick("select: ", u, kSelectionStick));
      }
    }
    note("selection", cases_text(O_.selection),
         "steps omega -> omega + the largest size and omega -> the middle of (drilling range's top, speed_max); "
         "stick-slip from rest halfway between the lowest stick-slip target and the threshold (0.5 rad/s); " +
             times + num(kSelectionSettle) + " T1, stick-slip " + num(kSelectionStick) + " T1",
         src);
    if (!given("validation")) {
      O_.validation = {step("", F_.drilling_hi, kValidationSettle), step("", F_.speed_max, kValidationSettle)};
      if (F_.stick_lo > 0) O_.validation.push_back(stick("", F_.stick_lo, kValidationStick));
    }
    note("validation", cases_text(O_.validation),
         "steps omega -> the drilling range's top and omega -> speed_max; stick-slip from rest at the lowest "
         "target of the drilling range where steady rotation is unstable; " + times + num(kValidationSettle) +
             " T1, stick-slip " + num(kValidationStick) + " T1",
         src);
  }

  void linear_and_stability() {
    if (!given("linear_omega")) O_.linear_omega = F_.cure_target;
    note("linear_omega", num(O_.linear_omega), "the cure target", F_.cure_rule);
    if (!given("stability_speeds")) {
      std::vector<double> v{F_.drilling_lo, F_.drilling_hi, F_.speed_max, O_.omega, O_.linear_omega};
      for (const Case& c : O_.selection) v.push_back(c.u1);
      for (const Case& c : O_.validation) v.push_back(c.u1);
      for (double w = up_to(F_.drilling_lo, 5.0); w < F_.speed_max; w += 5.0) v.push_back(w);
      std::sort(v.begin(), v.end());
      O_.stability_speeds.clear();
      for (double w : v)
        if (w > 0 && w <= F_.speed_max && (O_.stability_speeds.empty() || w - O_.stability_speeds.back() > 0.05))
          O_.stability_speeds.push_back(w);
    }
    note("stability_speeds", nums(O_.stability_speeds),
         "the drilling range's ends, every multiple of 5 rad/s from it to speed_max, speed_max, omega, "
         "linear_omega and every run's target",
         "drilling range " + num(F_.drilling_lo) + "-" + num(F_.drilling_hi) + " rad/s, speed_max " +
             num(F_.speed_max) + " rad/s");
  }

  void structure() {
    note("merge_wall_channels", num(O_.merge_wall_channels),
         "0.25: wall channels whose speed maps agree within 25 % are merged (deviated-3000m: 24 -> 5 "
         "channels, fits unchanged, NMPC evaluation 385 -> 69 us; docs/wells.md \"Compute\")",
         std::to_string(F_.wall_channels) + " elements in wall contact");
    if (!given("method")) O_.method = F_.wall_channels > 0 ? "truncation" : "auto";
    note("method", O_.method,
         F_.wall_channels > 0
             ? "truncation with wall channels: residualization keeps the channels' cross effects through the "
               "discarded states only at the operating point (deviated-3000m: its model let the NMPC's "
               "estimator diverge)"
             : "auto (truncation and residualization both tried): the bit is the only friction channel",
         std::to_string(F_.wall_channels) + " elements in wall contact");
    note("min_order", std::to_string(O_.min_order),
         "4: two torsional mode pairs; a 2-state model (one mode) fits steps but has no wave travel to the "
         "bit, and the NMPC on it fails (field-1200m: cure 23.9 s; deviated-3000m: estimator diverged)",
         "");
  }

 private:
  static std::string cases_text(const std::vector<Case>& cs) {
    std::string s;
    for (const Case& c : cs) s += (s.empty() ? "" : "; ") + c.name + " (" + num(c.duration) + " s)";
    return s;
  }
  const std::optional<ConfigTable>& t_;
  CommissionOptions& O_;
  const CommissionFigures& F_;
};

}  // namespace

CommissionFigures commission_figures(const plant::CheckedWell& well, const plant::SimOptions& so,
                                     const std::string& where) {
  const plant::Model& m = well.model;
  const plant::WellFigures& f = well.figures;
  const auto t0 = std::chrono::steady_clock::now();
  CommissionFigures c;
  c.t1 = f.t1;
  c.drilling_lo = f.drilling_lo;
  c.drilling_hi = f.drilling_hi;
  c.speed_max = f.speed_max;
  c.slew = m.drive.slew_limit;
  for (double n : m.nominal.wall_normal) c.wall_channels += n > 0;
  const double step = CommissionFigures::kScanStep, floor = CommissionFigures::kScanFloor;
  int& count = c.linearizations;
  const double re_top = max_re_at(m, f.speed_max, count);
  if (!(re_top < 0)) {
    double w = f.speed_max - step;
    while (w >= floor && !(max_re_at(m, w, count) < 0)) w -= step;
    throw RefusedWell(where + ": top_drive.speed_max",
                     "steady rotation is not stable at the drive's top speed " + num(f.speed_max) +
                         " rad/s (largest real part of the full linearization's eigenvalues " + num(re_top) +
                         " >= 0)" +
                         (w >= floor ? "; it is stable only up to " + num(w) + " rad/s, below the speeds where the "
                                       "string stick-slips"
                                     : " nor at any speed down to " + num(floor) + " rad/s") +
                         ": the well has no stable steady state above its stick-slip and below the drive's top speed to "
                         "commission on");
  }
  // down from the top speed to the first speed that is not stable, then bisected
  double stable = f.speed_max, w = f.speed_max - step, re = re_top;
  while (w >= floor && (re = max_re_at(m, w, count)) < 0) {
    stable = w;
    w -= step;
  }
  if (w >= floor) {
    double unstable = w;
    c.max_re_below = re;
    while (stable - unstable > 0.01) {
      const double mid = 0.5 * (stable + unstable);
      const double r = max_re_at(m, mid, count);
      (r < 0 ? stable : unstable) = mid;
      if (!(r < 0)) c.max_re_below = r;
    }
    c.threshold = stable;
  }
  // the drilling range's lowest target that is not stable (the string stick-slips from rest there)
  for (double u = f.drilling_lo; u < c.threshold && u <= f.drilling_hi + 1e-9; u += step)
    if (!(max_re_at(m, u, count) < 0)) {
      c.stick_lo = u;
      break;
    }
  // eval's cure target (the highest whole rad/s below the threshold that stick-slips from rest)
  try {
    const eval::WellTargets t = eval::well_targets(well, so);
    c.cure_target = t.cure;
    c.cure_rule = "eval's cure target (eval/well_targets.hpp): " + t.rule;
  } catch (const InputError& e) {  // no stick-slip in the range: eval has no cure scenario
    c.cure_target = f.drilling_lo;
    c.cure_rule = std::string("the drilling range's lowest target (eval has no cure target: ") + e.what() + ")";
  }
  c.scan_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

CommissionOptions read_commission_table(const ConfigTable& root) {
  CommissionOptions o;
  const auto t = root.table("commission");
  if (!t) return o;
  if (t->has("omega")) o.omega = t->number_in("omega", 0.5, 100.0);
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
  if (t->has("linear_omega")) o.linear_omega = t->number_in("linear_omega", 0.1, 100.0);
  o.linear_order = static_cast<int>(t->integer_in_or("linear_order", 1, 200, o.linear_order));
  if (t->has("selection")) o.selection = parse_cases(*t, "selection");
  if (t->has("validation")) o.validation = parse_cases(*t, "validation");
  if (t->has("stability_speeds")) o.stability_speeds = t->numbers("stability_speeds");
  o.solve_budget_ms = t->number_in_or("solve_budget_ms", 0.0, 1e4, o.solve_budget_ms);
  o.merge_wall_channels = t->number_in_or("merge_wall_channels", 0.0, 1.0, o.merge_wall_channels);
  t->reject_unknown();
  return o;
}

CommissionOptions load_commission_options(const ConfigTable& root, const plant::CheckedWell& w,
                                          const plant::SimOptions& so, const std::string& where) {
  CommissionOptions o = read_commission_table(root);
  const auto t = root.table("commission");
  o.figures = commission_figures(w, so, where);
  Rules r(t, o);
  r.operating_point();
  r.sizes();
  r.runs();
  r.linear_and_stability();
  r.structure();
  return o;
}

}  // namespace stickslip::reduction
