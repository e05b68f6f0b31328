#include "stickslip/daemon/config.hpp"

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/rig/scenario.hpp"

namespace stickslip::daemon {
namespace fs = std::filesystem;

namespace {
fs::path rel(const fs::path& file, const std::string& p) {
  fs::path q(p);
  return q.is_absolute() ? q : file.parent_path() / q;
}

void load_nmpc(const ConfigTable& t, control::NmpcConfig& c) {
  if (t.has("blocks")) {
    c.blocks = t.numbers("blocks");
    if (c.blocks.empty()) t.fail("blocks", "needs at least one move block");
    for (double b : c.blocks)
      if (!(b > 0)) t.fail("blocks", "block lengths must be > 0 s");
  }
  c.hold = t.number_in_or("hold", 0.0, 60.0, c.hold);
  c.h_max = t.number_in_or("h_max", 1e-4, 1.0, c.h_max);
  c.q = t.number_in_or("q", 0.0, 1e9, c.q);
  c.r_du = t.number_in_or("r_du", 0.0, 1e9, c.r_du);
  c.band = t.number_in_or("band", 0.0, 10.0, c.band);
  c.rho_band = t.number_in_or("rho_band", 0.0, 1e12, c.rho_band);
  c.rho_torque = t.number_in_or("rho_torque", 0.0, 1e12, c.rho_torque);
  c.max_eval = static_cast<int>(t.integer_in_or("max_eval", 1, 100000, c.max_eval));
  c.max_time = t.number_in_or("max_time", 1e-5, 10.0, c.max_time);
  c.ftol_rel = t.number_in_or("ftol_rel", 0.0, 1.0, c.ftol_rel);
  c.xtol_rel = t.number_in_or("xtol_rel", 0.0, 1.0, c.xtol_rel);
  t.reject_unknown();
}
}  // namespace

DaemonConfig load_daemon_config(const fs::path& file) {
  const ConfigDoc doc = ConfigDoc::load(file);
  const ConfigTable root = doc.root();
  DaemonConfig c;
  c.well = rel(file, root.string("well"));
  c.artifact = rel(file, root.string("artifact"));
  if (auto b = root.table("bus")) {
    c.interface_name = b->string_or("interface", c.interface_name);
    b->reject_unknown();
  }
  if (auto d = root.table("daemon")) {
    c.rate_hz = d->number_in_or("rate_hz", 1.0, 1000.0, c.rate_hz);
    const double budget_ms = d->number_in_or("budget_ms", 0.1, 1000.0, 1e3 * c.budget);
    c.budget = budget_ms / 1e3;
    if (c.budget >= c.period())
      d->fail("budget_ms", "must be shorter than the control period (" +
                               std::to_string(1e3 * c.period()) + " ms)");
    c.max_shifts = static_cast<int>(d->integer_in_or("max_shifts", 0, 1000, c.max_shifts));
    c.sm.miss_limit = c.max_shifts + 1;
    c.sm.recover_good = static_cast<int>(d->integer_in_or("recover_ticks", 1, 100000, c.sm.recover_good));
    c.sm.fault_recover_ticks =
        static_cast<int>(d->integer_in_or("fault_recover_ticks", 1, 100000, c.sm.fault_recover_ticks));
    c.bad_frame_window = d->number_in_or("bad_frame_window", 0.01, 10.0, c.bad_frame_window);
    c.rt.fifo_priority = static_cast<int>(d->integer_in_or("fifo_priority", 0, 99, 0));
    c.rt.cpu = static_cast<int>(d->integer_in_or("cpu", -1, 4095, -1));
    c.rt.lock_memory = d->boolean_or("lock_memory", false);
    if (d->has("telemetry")) c.telemetry = rel(file, d->string("telemetry"));
    c.torque_compensation = d->boolean_or("torque_compensation", c.torque_compensation);
    d->reject_unknown();
  }
  if (auto l = root.table("limits")) {
    c.omega_min = l->number_in_or("omega_min", 0.0, 50.0, c.omega_min);
    c.limits.omega_max = l->number_in_or("omega_max", 0.1, 50.0, c.limits.omega_max);
    if (c.omega_min >= c.limits.omega_max) l->fail("omega_min", "must be < omega_max");
    c.limits.slew = l->number_in_or("slew", 1e-3, 100.0, c.limits.slew);
    c.limits.torque_max = l->positive_or_inf("torque_max", c.limits.torque_max);
    l->reject_unknown();
  }
  if (auto k = root.table("controller")) {
    const std::string name = k->choice("default", rig::controller_names(), "nmpc");
    c.controller = rig::controller_kind(name);
    c.target = k->number_in_or("target", 0.0, 50.0, c.target);
    c.max_bit_variance = k->number_in_or("max_bit_variance", 1e-6, 1e6, c.max_bit_variance);
    if (auto e = k->table("estimator")) {
      c.estimator.q_friction = e->number_in_or("q_friction", 0.0, 1e15, c.estimator.q_friction);
      c.estimator.q_input = e->number_in_or("q_input", 0.0, 1e15, c.estimator.q_input);
      c.estimator.q_disturbance = e->number_in_or("q_disturbance", 0.0, 1e15, c.estimator.q_disturbance);
      c.estimator.r_torque = e->number_in_or("r_torque", 1e-9, 1e15, c.estimator.r_torque);
      c.estimator.tau_bias = e->number_in_or("tau_bias", 1e-3, 1e6, c.estimator.tau_bias);
      c.estimator.tau_lowpass = e->number_in_or("tau_lowpass", 1e-3, 1e6, c.estimator.tau_lowpass);
      c.estimator.h_max = e->number_in_or("h_max", 1e-4, 1.0, c.estimator.h_max);
      e->reject_unknown();
    }
    if (auto n = k->table("nmpc")) load_nmpc(*n, c.nmpc);
    c.linear_mpc = c.nmpc;
    if (auto n = k->table("linear_mpc")) load_nmpc(*n, c.linear_mpc);
    if (auto s = k->table("softspeed")) {
      c.softspeed.a = s->number_in_or("a", 0.0, 100.0, c.softspeed.a);
      c.softspeed.period = s->number_in_or("period", 0.05, 100.0, c.softspeed.period);
      c.softspeed.estimate_period = s->boolean_or("estimate_period", c.softspeed.estimate_period);
      c.softspeed.inertia = s->number_in_or("inertia", 1e-3, 1e7, c.softspeed.inertia);
      c.softspeed.inertia_compensation =
          s->number_in_or("inertia_compensation", 0.0, 1e7, c.softspeed.inertia_compensation);
      c.softspeed.impedance = s->number_in_or("impedance", 1e-3, 1e7, c.softspeed.impedance);
      s->reject_unknown();
    }
    if (auto s = k->table("impedance")) {
      c.impedance.alpha = s->number_in_or("alpha", 0.0, 100.0, c.impedance.alpha);
      c.impedance.impedance = s->number_in_or("impedance", 1e-3, 1e7, c.impedance.impedance);
      c.impedance.tau_hp = s->number_in_or("tau_hp", 1e-3, 1e4, c.impedance.tau_hp);
      c.impedance.tau_lp = s->number_in_or("tau_lp", 0.0, 1e4, c.impedance.tau_lp);
      s->reject_unknown();
    }
    k->reject_unknown();
  }
  root.reject_unknown();
  return c;
}

}  // namespace stickslip::daemon
