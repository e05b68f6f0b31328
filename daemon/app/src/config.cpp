#include "stickslip/daemon/config.hpp"

#include <cmath>
#include <cstdio>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/model/bank.hpp"
#include "stickslip/proto/controller_names.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/daemon/well_inputs.hpp"

namespace stickslip::daemon {
namespace fs = std::filesystem;

namespace {
fs::path rel(const fs::path& file, const std::string& p) {
  fs::path q(p);
  return q.is_absolute() ? q : file.parent_path() / q;
}

// stickslipd.toml named the well, its artifact and its controllers until they moved to the
// command line (one file per well): such a file is refused naming what replaced each.
void refuse_well_keys(const ConfigTable& root) {
  const char* replaced[][2] = {{"well", "`stickslipd --well WELL`"},
                               {"artifact", "`stickslipd --artifact DIR`"},
                               {"controllers", "the artifact's controllers.toml (or `stickslipd --controllers FILE`)"}};
  for (const auto& [key, by] : replaced)
    if (root.has(key))
      root.fail(key, std::string("was replaced by ") + by +
                         ": stickslipd.toml holds the rig and daemon settings only, the well comes "
                         "from the command line (docs/daemon.md \"Bring up a well\")");
}

std::string objective_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// [controller], and the two laws derived for the well where it names none: the default law
// (the controllers' default_law) and the guard's baseline (the artifact's best tuned one).
void read_controller(const ConfigTable& root, const fs::path& file, const fs::path& dir, DaemonConfig& c) {
  std::string law = c.settings.default_law, baseline;
  c.controller_from = "[controller] default_law of " + c.controllers.string();
  if (auto k = root.table("controller")) {
    if (k->has("default")) {
      law = k->choice("default", proto::controller_names(), law);
      c.controller_from = k->key_path("default") + " of " + file.string();
    }
    if (k->has("baseline")) {
      baseline = k->choice("baseline", guard_laws(), kDefaultBaseline);
      c.baseline_from = k->key_path("baseline") + " of " + file.string();
    }
    c.target = k->number_in_or("target", 0.0, 50.0, c.target);
    if (k->has("max_bit_variance"))
      k->fail("max_bit_variance",
              "was replaced by max_bit_variance_growth, a ratio to the estimator's converged "
              "variance (an absolute (rad/s)^2 bound tripped in ordinary stick-slip)");
    c.max_bit_variance_growth =
        k->number_in_or("max_bit_variance_growth", 1.0, 1e6, c.max_bit_variance_growth);
    k->reject_unknown();
  }
  if (baseline.empty()) {
    if (const auto tuned = dir.empty() ? std::nullopt : best_tuned_baseline(dir)) {
      baseline = tuned->law;
      c.baseline_from = "the well's best tuned baseline in " + tuned->file.string() +
                        " (main-set objective " + objective_text(tuned->objective) + ")";
    } else {
      baseline = kDefaultBaseline;
      c.baseline_from = "the default: no [controller] baseline, no tuned baseline in the artifact";
    }
  }
  c.controller = proto::controller_kind(law);
  c.baseline = proto::controller_kind(baseline);
}

}  // namespace

bool needs_model(int kind) {
  return kind == static_cast<int>(proto::ControllerKind::Nmpc) ||
         kind == static_cast<int>(proto::ControllerKind::LinearMpc);
}

void apply_no_model(DaemonConfig& c) {
  if (!c.no_model || !needs_model(c.controller)) return;
  c.controller_from = std::string("--no-model: the guard's baseline in place of ") +
                      proto::controller_name(c.controller) + " (" + c.controller_from +
                      "), which needs the well's reduced model";
  c.controller = c.baseline;
}

DaemonConfig load_daemon_config(const fs::path& file, const WellInputs& w) {
  const ConfigDoc doc = ConfigDoc::load(file);
  const ConfigTable root = doc.root();
  refuse_well_keys(root);
  if (w.well.empty()) throw InputError("--well", "no well file given (the well to control)");
  if (w.artifact.empty() && !w.no_model)
    throw InputError("--artifact", "no artifact given (`stickslip commission " + w.well.string() +
                                       " --out DIR` makes it)");
  if (!w.artifact.empty() && w.no_model)
    throw InputError("--artifact", "given with --no-model (the laws run without the artifact)");
  DaemonConfig c;
  c.well = w.well;
  const fs::path dir = artifact_dir(w);
  c.artifact = w.artifact;
  if (!w.no_model && fs::is_directory(w.artifact)) {
    if (model::has_bank(dir)) c.bank = dir;
    c.artifact /= model::kArtifactFileName;  // a bank's member at the well's own depth
  }
  const ControllersSource src = controllers_source(w, file.parent_path() / "controllers.toml");
  c.controllers = src.file;
  c.controllers_why = src.why;
  if (!fs::is_regular_file(c.controllers))
    throw InputError(c.controllers.string(),
                     "no such controllers file (" + src.why + "); give --controllers FILE");
  // The controllers' settings for this well: derived from it where the file leaves them out,
  // refused where they contradict it (control/well_settings.hpp).
  const ConfigDoc wdoc = ConfigDoc::load(c.well);
  c.settings = control::load_well_settings(c.controllers, plant::load_checked_well(wdoc.root()).figures).settings;
  c.limits.omega_max = c.settings.omega_max;
  c.limits.torque_max = c.settings.torque_max;
  if (auto b = root.table("bus")) {
    c.interface_name = b->string_or("interface", c.interface_name);
    b->reject_unknown();
  }
  if (auto d = root.table("daemon")) {
    const double budget_ms = d->number_in_or("budget_ms", 0.1, 1000.0, 1e3 * c.budget);
    c.budget = budget_ms / 1e3;
    if (c.budget >= c.period())
      d->fail("budget_ms", "must be shorter than the control period (" +
                               std::to_string(1e3 * c.period()) + " ms, [controller] period of " +
                               c.controllers.string() + ")");
    c.max_shifts = static_cast<int>(d->integer_in_or("max_shifts", 0, 60, c.max_shifts));
    c.sm.miss_limit = c.max_shifts + 1;
    c.sm.recover_good =
        static_cast<int>(d->integer_in_or("recover_ticks", 1, 100000, c.sm.recover_good));
    c.sm.fault_recover_ticks = static_cast<int>(
        d->integer_in_or("fault_recover_ticks", 1, 100000, c.sm.fault_recover_ticks));
    c.bad_frame_window = d->number_in_or("bad_frame_window", 0.01, 10.0, c.bad_frame_window);
    c.rt.fifo_priority = static_cast<int>(d->integer_in_or("fifo_priority", 0, 99, 0));
    c.rt.cpu = static_cast<int>(d->integer_in_or("cpu", -1, 4095, -1));
    c.rt.lock_memory = d->boolean_or("lock_memory", false);
    if (d->has("telemetry")) c.telemetry = rel(file, d->string("telemetry"));
    c.torque_compensation = d->boolean_or("torque_compensation", c.torque_compensation);
    c.phase_lock = d->boolean_or("phase_lock", c.phase_lock);
    // Under half the plant's status interval (5 ms at 100 Hz), or the lock has no nearest frame.
    const double margin_ms = d->number_in_or("phase_margin_ms", 0.0, 5.0,
                                             static_cast<double>(c.phase.margin_ns) / 1e6);
    c.phase.margin_ns = std::llround(margin_ms * 1e6);
    c.delay_compensation = d->boolean_or("delay_compensation", c.delay_compensation);
    c.drive_latency = d->number_in_or("drive_latency_ms", 0.0, 100.0, 1e3 * c.drive_latency) / 1e3;
    c.bank_hysteresis = d->number_in_or("bank_hysteresis", 0.0, 0.45, c.bank_hysteresis);
    c.bank_track_neighbours = d->boolean_or("bank_track_neighbours", c.bank_track_neighbours);
    c.bank_switch_agreement = d->number_in_or("bank_switch_agreement", 0.0, 10.0, c.bank_switch_agreement);
    c.bank_switch_wait = d->number_in_or("bank_switch_wait_s", 0.0, 60.0, c.bank_switch_wait);
    control::MismatchConfig& mm = c.mismatch;
    mm.period_bound = d->number_in_or("mismatch_period_bound", 0.01, 10.0, mm.period_bound);
    mm.residual_bound = d->number_in_or("mismatch_residual_bound", 0.0, 1e6, mm.residual_bound);
    mm.hold = d->number_in_or("mismatch_hold_s", 0.0, 600.0, mm.hold);
    c.mismatch_fallback = d->boolean_or("mismatch_fallback", c.mismatch_fallback);
    d->reject_unknown();
  }
  if (auto l = root.table("limits")) {
    c.omega_min = l->number_in_or("omega_min", 0.0, 50.0, c.omega_min);
    if (c.omega_min >= c.limits.omega_max) l->fail("omega_min", "must be < omega_max");
    c.limits.slew = l->number_in_or("slew", 1e-3, 100.0, c.limits.slew);
    l->reject_unknown();
  }
  read_controller(root, file, w.no_model ? fs::path() : artifact_dir(w), c);
  c.no_model = w.no_model;
  if (auto g = root.table("guard")) {
    supervisor::SpeedGuardConfig& sg = c.guard;
    sg.min_target = g->number_in_or("min_target", 0.1, 50.0, sg.min_target);
    sg.low_fraction = g->number_in_or("low_fraction", 0.01, 0.9, sg.low_fraction);
    sg.high_margin = g->number_in_or("high_margin", 0.1, 50.0, sg.high_margin);
    sg.high_fraction = g->number_in_or("high_fraction", 0.01, 10.0, sg.high_fraction);
    sg.hold = g->number_in_or("hold_s", 0.0, 60.0, sg.hold);
    if (sg.hold < c.period())
      g->fail("hold_s", "must be at least one control period (" + std::to_string(1e3 * c.period()) +
                            " ms, [controller] period of " + c.controllers.string() + ")");
    g->reject_unknown();
  }
  root.reject_unknown();
  return c;
}

}  // namespace stickslip::daemon
