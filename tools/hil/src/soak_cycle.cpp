#include "soak_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace stickslip::hil::soak {

Cycle well_cycle(const eval::WellTargets& t, double max_cure_s) {
  Cycle c;
  c.cure = t.cure;
  const double steps[4] = {t.second_from, t.top, t.low, t.cure};
  std::copy(std::begin(steps), std::end(steps), c.steps);
  c.hold = max_cure_s + kBandTail;
  return c;
}

const char* to_string(Kind k) {
  switch (k) {
    case Kind::Cure: return "cure";
    case Kind::Step: return "step";
    case Kind::Wob: return "wob";
  }
  return "?";
}

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  std::string s = b;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// The scenario text and the episode list, written together so that they cannot disagree.
class Writer {
 public:
  Writer(double duration, const std::string& controller, double start_speed)
      : duration_(duration), ctl_(controller) {
    s_ << "# written by `stickslip soak`: the soak's cycle (tools/hil/src/soak_cycle.hpp) repeated\n"
       << "name = \"soak\"\nduration = " << num(duration + 3.0) << "\nstart = \"steady\"\n"
       << "start_speed = " << num(start_speed) << "\n";
  }
  bool fits(double t) const { return t < duration_; }
  // An event; `body` its keys. An episode, if `ep`, starts at it (and ends at the next event).
  void event(double t, const std::string& body) {
    if (!open_.empty()) close(t);
    s_ << "\n[[event]]\nt = " << num(t) << "\n" << body;
  }
  void episode(double t, const std::string& body, Episode e) {
    event(t, body);
    e.t = t;
    open_.push_back(e);
  }
  Schedule finish() {
    if (!open_.empty()) close(duration_ + 3.0);
    return Schedule{Cycle{}, std::move(eps_), s_.str() + tail_};
  }
  // The [drilling] table, after the events (the cycle's stops are its connections).
  void drilling(double rop, double time_compression) {
    tail_ = "\n[drilling]\nfrom = 0.0\nrop = " + num(rop) + "\ntime_compression = " + num(time_compression) + "\n";
  }
  std::string ctl() const { return "controller = \"" + ctl_ + "\"\n"; }

 private:
  void close(double t) {
    for (Episode& e : open_) {
      e.end = t;
      eps_.push_back(e);
    }
    open_.clear();
  }
  double duration_;
  std::string ctl_;
  std::ostringstream s_;
  std::string tail_;
  std::vector<Episode> open_, eps_;
};

std::string label_step(double a, double b) {
  char l[48];
  std::snprintf(l, sizeof l, "%g -> %g", a, b);
  return l;
}

}  // namespace

Schedule make_schedule(double duration, const std::string& controller, double wob_nominal,
                       const Cycle& cy, double rop, double time_compression) {
  Writer w(duration, controller, cy.cure);
  const double kick_speed = rop > 0 ? 0.0 : kKickSpeed;
  const double speed = cy.cure, hold = cy.hold;
  double t = 0;
  for (int c = 0; w.fits(t); ++c) {
    // The panel disables the law: the drive at the driller's speed (a dip to kKickSpeed, then
    // the cycle's speed), the WOB back to nominal.
    w.event(t, "enable = false\n" + w.ctl() + "target = " + num(speed) + "\ntop_drive = " +
                   num(kick_speed) + "\nweight_on_bit = " + num(wob_nominal) + "\n");
    if (!w.fits(t + kKick)) break;
    w.event(t + kKick, "top_drive = " + num(speed) + "\n");
    t += kBuild;
    if (!w.fits(t)) break;
    char cure[32];
    std::snprintf(cure, sizeof cure, "cure at %g", speed);
    w.episode(t, "enable = true\n" + w.ctl() + "target = " + num(speed) + "\n",
              Episode{Kind::Cure, cure, 0, 0, speed, speed, c});
    double r = speed;
    for (double next : cy.steps) {
      t += hold;
      if (!w.fits(t)) break;
      w.episode(t, "target = " + num(next) + "\n", Episode{Kind::Step, label_step(r, next), 0, 0, r, next, c});
      r = next;
    }
    t += hold;
    if (!w.fits(t)) break;
    char wob[48];
    std::snprintf(wob, sizeof wob, "WOB +%.0f %% at %g", 100 * kWobStep, r);
    w.episode(t, "weight_on_bit = " + num(wob_nominal * (1 + kWobStep)) + "\n",
              Episode{Kind::Wob, wob, 0, 0, r, r, c});
    t += hold;
  }
  if (rop > 0) w.drilling(rop, time_compression);
  Schedule out = w.finish();
  out.cycle = cy;
  return out;
}

std::vector<EpisodeResult> episode_kpis(const Schedule& s, const Csv& truth) {
  const auto& tt = truth.col("t");
  const auto& bit = truth.col("bit_speed");
  const auto& td = truth.col("top_drive_speed");
  const auto& tq = truth.col("surface_torque");
  const auto& cmd = truth.col("command");
  const double t_last = tt.empty() ? -1 : tt.back();
  std::vector<EpisodeResult> out;
  std::size_t i = 0;
  for (const Episode& e : s.episodes) {
    EpisodeResult r;
    r.e = e;
    // The plant's step is 10 ms: the last row of a complete episode is within a step of its end.
    r.complete = t_last >= e.end - 0.011;
    eval::Trace tr;
    while (i < tt.size() && tt[i] < e.t - 1e-9) ++i;
    for (std::size_t j = i; j < tt.size() && tt[j] < e.end - 1e-9; ++j) {
      tr.t.push_back(tt[j]);
      tr.bit.push_back(bit[j]);
      tr.bit_est.push_back(std::nan(""));
      tr.bit_sd.push_back(std::nan(""));
      tr.setpoint.push_back(cmd[j]);
      tr.top_speed.push_back(td[j]);
      tr.torque.push_back(tq[j]);
      tr.target.push_back(e.r);
    }
    // The spec whose t_ref() is the episode's event and whose target_end() is its target.
    eval::ScenarioSpec spec;
    spec.name = e.label;
    spec.t_end = e.end;
    spec.r0 = e.r0;
    spec.r1 = e.r;
    if (e.kind == Kind::Cure) {
      spec.start_at_rest = true;  // in stick-slip at switch-on, as eval's cure
      spec.t_on = e.t;
    } else {
      spec.start_at_rest = false;
      spec.t_on = e.t - s.cycle.hold;
      if (e.kind == Kind::Step) spec.t_step = e.t;
      else {
        spec.wob_step = kWobStep;
        spec.t_wob = e.t;
      }
    }
    if (!tr.t.empty()) r.kpi = eval::compute_kpis(spec, tr);
    else r.complete = false;
    out.push_back(r);
  }
  return out;
}

}  // namespace stickslip::hil::soak
