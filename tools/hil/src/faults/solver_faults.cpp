// Real time with the NMPC: solver faults injected into stickslipd 1.5 s after it engaged
// (`--inject-solver KIND@+1.5`), one short run per kind. Read from the telemetry (tick times).
// Counted from the engagement, not from t = 0: on a loaded CI machine plant_sim came up 2-5 s
// late (a 12-20 run engaged at 2.2-5.2 s), and a fault at a fixed time met stickslipd in FAULT.
#include <algorithm>
#include <cstdio>

#include "faults/checks.hpp"

namespace stickslip::hil::faults {
namespace {

struct Kind {
  const char* name;
  const char* label;
  bool refused;  // the result is not used (shifted plan, then FALLBACK); else used as is
};
const Kind kKinds[] = {
    {"hang", "solver hangs", true},          {"slow", "solve past the deadline", true},
    {"fail", "solver error status", true},   {"nan", "NaN move from the solver", true},
    {"infeasible", "infeasible result (NLopt x off the constraints)", true},
    {"roundoff", "roundoff-limited stop, feasible x", false},
    {"diverge", "estimator covariance blow-up", true},
};
constexpr double kAfter = 1.5, kDur = 5.0, kCheck = 2.0;

// The ticks from the injection (kAfter after the first engaged tick, where stickslipd's first
// real solve is) for kCheck, well before plant_sim's scenario ends (kDur after plant_sim started).
struct Window {
  double engaged = std::nan(""), first_off = std::nan(""), fb = std::nan("");
  double at() const { return engaged + kAfter; }
  std::string first_off_source = "none";
  std::size_t missing = 0, rows = 0, on_solver = 0, disengaged = 0;
  double timeouts0 = std::nan(""), timeouts1 = 0;
  double stalls() const { return timeouts1 - timeouts0; }
  std::size_t engaged_rows() const { return rows - disengaged; }
  std::size_t with_setpoint() const { return rows - disengaged - missing; }
  // A broken guarantee is a failure whatever the state was: no retry hides it.
  bool guarantee_broken() const { return missing > 0 || (disengaged > 0 && !(stalls() > 0)); }
};

Window scan(const Csv& tele) {
  const auto& t = tele.col("t");
  const auto& sent = tele.col("sent");
  const auto& mode = tele.txt("mode");
  const auto& src = tele.txt("source");
  const auto& timeouts = tele.col("timeouts");
  Window w;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const bool on = mode[i] == "ACTIVE" || mode[i] == "FALLBACK";
    if (on && !std::isfinite(w.engaged)) w.engaged = t[i];
    // The status timeouts are counted from 0.5 s before the injection: a FAULT that began just
    // before it (a stall) still shows its timeout.
    if (std::isfinite(w.engaged) && t[i] < w.at() - 0.5) w.timeouts0 = timeouts[i];
    if (!std::isfinite(w.engaged) || t[i] < w.at() - 1e-9 || t[i] > w.at() + kCheck + 1e-9) continue;
    ++w.rows;
    if (!std::isfinite(w.timeouts0)) w.timeouts0 = timeouts[i];
    w.timeouts1 = timeouts[i];
    w.on_solver += src[i] == "solver" && mode[i] == "ACTIVE";
    // Engaged, a setpoint every tick. Disengaged (FAULT) is right only when plant_sim's status
    // frames stopped coming (status timeouts rose: the VM stalled plant_sim; a 12-16 CI run
    // saw it 250 ms late), never as the reaction to a solver fault.
    if (on && sent[i] != 1) ++w.missing;
    if (!on) ++w.disengaged;
    if (!std::isfinite(w.first_off) && (src[i] != "solver" || mode[i] != "ACTIVE")) {
      w.first_off = t[i];
      w.first_off_source = src[i];
    }
    if (!std::isfinite(w.fb) && mode[i] == "FALLBACK") w.fb = t[i];
  }
  return w;
}

std::string setpoint_share(const Window& w) {
  return std::to_string(w.with_setpoint()) + "/" + std::to_string(w.engaged_rows()) + " engaged ticks with a setpoint";
}

void judge_refused(const Window& w, Verdict& r) {
  r.expect = "result refused: shifted plan, then FALLBACK (SoftSpeed); a setpoint every tick";
  r.detect_ms = 1e3 * (w.first_off - w.at());
  r.recover_ms = std::nan("");
  r.reaction = w.first_off_source +
               (std::isfinite(w.fb) ? ", FALLBACK after " + std::to_string(static_cast<int>(std::lround(1e3 * (w.fb - w.at())))) + " ms" : ", no FALLBACK") +
               ", " + setpoint_share(w);
  fail_if(r, !std::isfinite(w.first_off), "the faulty result was used");
  fail_if(r, std::isfinite(w.first_off) && r.detect_ms > r.bound_ms + 1e-6, "detected too late");
  fail_if(r, !std::isfinite(w.fb), "never fell back to SoftSpeed");
}

// Real-time deadline misses still happen (each bridged by the shifted plan): the check is that
// the flagged results are used, i.e. no FALLBACK and the solver drives.
void judge_used(const Window& w, Verdict& r) {
  r.expect = "feasible result used (flagged), stays ACTIVE on the solver";
  const double share = w.rows ? static_cast<double>(w.on_solver) / static_cast<double>(w.rows) : 0;
  r.reaction = std::string(std::isfinite(w.fb) ? "FALLBACK" : "stayed ACTIVE") + ", solver drove " +
               std::to_string(static_cast<int>(std::lround(100 * share))) + " % of the ticks, " + setpoint_share(w);
  fail_if(r, std::isfinite(w.fb), "fell back to SoftSpeed");
  fail_if(r, share < 0.8, "the solver drove less than 80 % of the ticks");
}

// The fault must meet the NMPC driving: ACTIVE on the last tick before it, and the solver's own
// answer applied on some tick of the 0.5 s before it (a single deadline miss there is fine).
// A stall after the engagement (FAULT on plant status timeouts) can still break this.
void check_driven_before(const Csv& tele, const Window& w, Verdict& r) {
  const auto& t = tele.col("t");
  const auto& mode = tele.txt("mode");
  const auto& src = tele.txt("source");
  bool driven = false;
  std::string last_mode = "none", last_src = "none";
  for (std::size_t i = 0; i < t.size() && !(t[i] >= w.at() - 1e-9); ++i) {
    driven = driven || (t[i] >= w.at() - 0.5 && mode[i] == "ACTIVE" && src[i] == "solver");
    last_mode = mode[i];
    last_src = src[i];
  }
  if (driven && last_mode == "ACTIVE") return;
  char on[32] = "never engaged", cause[192];
  if (std::isfinite(w.engaged)) std::snprintf(on, sizeof on, "engaged at %.2f s", w.engaged);
  std::snprintf(cause, sizeof cause, "not driven by the NMPC in the 0.5 s before the fault (%s; last tick %s, %s)",
                on, last_mode.c_str(), last_src.c_str());
  const std::string rest = r.why;
  r.why.clear();
  if (w.guarantee_broken()) fail_if(r, true, cause);
  else precondition_if(r, true, cause);  // the cause first: what failed after it follows from it
  if (!rest.empty()) r.why += "; then " + rest;
}

Verdict judge(const Kind& k, const Csv& tele) {
  Verdict r;
  r.fault = std::string("--inject-solver ") + k.name + ": " + k.label;
  const Window w = scan(tele);
  r.bound_ms = 60;
  if (k.refused)
    judge_refused(w, r);
  else
    judge_used(w, r);
  if (w.disengaged > 0)
    r.reaction += "; " + std::to_string(w.disengaged) + " ticks in FAULT, plant status timeouts +" +
                  std::to_string(static_cast<long>(w.stalls()));
  fail_if(r, w.rows == 0, "no ticks after the injection");
  fail_if(r, w.missing > 0, std::to_string(w.missing) + " engaged ticks without a setpoint");
  fail_if(r, w.disengaged > 0 && !(w.stalls() > 0),
          std::to_string(w.disengaged) + " ticks disengaged without a plant status timeout");
  check_driven_before(tele, w, r);
  return r;
}

Verdict run_kind(Suite& s, const Kind& k, const fs::path& dir) {
  RigSetup setup = fault_rig(s.opts, dir, false);
  char spec[32], what[64];
  std::snprintf(spec, sizeof spec, "%s@+%.1f", k.name, kAfter);
  setup.daemon_extra = {"--inject-solver", spec};
  RigProcesses rig(setup);
  std::snprintf(what, sizeof what, "NMPC, --inject-solver %s", spec);
  start_steady_run(rig, "nmpc", kDur, what);
  const std::string why = finish(rig, kDur + 30);
  // Even with a hung solver thread (detached at shutdown), stickslipd must end on SIGTERM.
  if (!why.empty()) s.run_errors += std::string(k.name) + ": " + why;
  s.add_logs(rig);
  return judge(k, read_csv(rig.telemetries().at(0)));
}

}  // namespace

std::vector<Verdict> solver_faults(Suite& s, const fs::path& dir) {
  std::vector<Verdict> results;
  for (const Kind& k : kKinds) {
    Verdict r = run_kind(s, k, dir / k.name);
    if (r.precondition_failed) {
      std::fprintf(stderr, "faults: solver %s: %s; running it again (%s-retry)\n", k.name, r.why.c_str(), k.name);
      r = run_kind(s, k, dir / (std::string(k.name) + "-retry"));
      r.reaction += " (second run: the first met stickslipd outside ACTIVE)";
    }
    results.push_back(r);
  }
  return results;
}

}  // namespace stickslip::hil::faults
