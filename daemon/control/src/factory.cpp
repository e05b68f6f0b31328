// Controller settings loading and construction (factory.hpp).
#include "stickslip/control/factory.hpp"

#include <numbers>

#include "stickslip/common/error.hpp"
#include "stickslip/plant/linearize.hpp"

namespace stickslip::control {

const char* integrator_name(Integrator i) {
  switch (i) {
    case Integrator::kRk4: return "rk4";
    case Integrator::kExpRk4: return "etdrk4";
    case Integrator::kRosenbrock: return "rosenbrock";
    case Integrator::kAuto: break;
  }
  return "auto";
}

namespace {

void read_estimator(const ConfigTable& t, EstimatorConfig& e) {
  e.q_friction = t.nonnegative_or("q_friction", e.q_friction);
  e.q_input = t.nonnegative_or("q_input", e.q_input);
  e.q_disturbance = t.nonnegative_or("q_disturbance", e.q_disturbance);
  e.q_disturbance_rate = t.nonnegative_or("q_disturbance_rate", e.q_disturbance_rate);
  e.tau_disturbance_rate = t.nonnegative_or("tau_disturbance_rate", e.tau_disturbance_rate);
  e.r_torque = t.positive_or("r_torque", e.r_torque);
  e.tau_bias = t.positive_or("tau_bias", e.tau_bias);
  e.tau_lowpass = t.positive_or("tau_lowpass", e.tau_lowpass);
  e.h_max = t.positive_or("h_max", e.h_max);
  e.forward_only = t.boolean_or("forward_only", e.forward_only);
  t.reject_unknown();
}

void read_mpc(const ConfigTable& t, NmpcConfig& c) {
  if (t.has("blocks")) {
    c.blocks = t.numbers("blocks");
    if (c.blocks.empty()) t.fail("blocks", "needs at least one move");
    for (double b : c.blocks)
      if (!(b > 0)) t.fail("blocks", "block lengths must be > 0");
  }
  if (t.has("moves")) {  // shorthand: `moves` equal blocks of `block` seconds
    const long n = t.integer_in("moves", 1, 200);
    const double b = t.positive("block");
    c.blocks.assign(static_cast<size_t>(n), b);
  }
  c.hold = t.nonnegative_or("hold", c.hold);
  c.h_max = t.positive_or("h_max", c.h_max);
  const std::string i = t.choice("integrator", {"auto", "rk4", "etdrk4", "rosenbrock"},
                                 integrator_name(c.integrator));
  c.integrator = i == "rk4"          ? Integrator::kRk4
                 : i == "etdrk4"     ? Integrator::kExpRk4
                 : i == "rosenbrock" ? Integrator::kRosenbrock
                                     : Integrator::kAuto;
  c.q = t.positive_or("q", c.q);
  c.r_du = t.nonnegative_or("r_du", c.r_du);
  c.band = t.positive_or("band", c.band);
  c.rho_band = t.nonnegative_or("rho_band", c.rho_band);
  c.settle_band = t.number_in_or("settle_band", 0.0, 1.0, c.settle_band);
  c.rho_torque = t.nonnegative_or("rho_torque", c.rho_torque);
  c.q_torque = t.nonnegative_or("q_torque", c.q_torque);
  c.tau_torque = t.positive_or("tau_torque", c.tau_torque);
  const bool steady = c.torque_ref == TorqueReference::kSteady;
  c.torque_ref = t.choice("torque_ref", {"mean", "steady"}, steady ? "steady" : "mean") == "steady"
                     ? TorqueReference::kSteady
                     : TorqueReference::kMean;
  c.torque_ref_weight = t.number_in_or("torque_ref_weight", 0.0, 1.0, c.torque_ref_weight);
  c.torque_follow = t.number_in_or("torque_follow", 0.0, 1.0, c.torque_follow);
  c.steady_friction = t.number_in_or("steady_friction", 0.0, 1.0, c.steady_friction);
  c.q_wave = t.nonnegative_or("q_wave", c.q_wave);
  c.z_wave = t.nonnegative_or("z_wave", c.z_wave);
  c.wave_pause = t.nonnegative_or("wave_pause", c.wave_pause);
  c.wave_steady = t.nonnegative_or("wave_steady", c.wave_steady);
  c.torque_pause = t.boolean_or("torque_pause", c.torque_pause);
  c.max_eval = static_cast<int>(t.integer_in_or("max_eval", 1, 100000, c.max_eval));
  c.max_steps = static_cast<int>(t.integer_in_or("max_steps", 0, 100000000, c.max_steps));
  c.max_time = t.positive_or("max_time", c.max_time);
  c.ftol_rel = t.positive_or("ftol_rel", c.ftol_rel);
  c.xtol_rel = t.positive_or("xtol_rel", c.xtol_rel);
  c.stop_cost = t.nonnegative_or("stop_cost", c.stop_cost);
  t.reject_unknown();
}

// [linear_mpc]'s own keys (the rest are an MPC's, read_mpc).
void read_linear(const ConfigTable& t, LinearMpcConfig& c) {
  const bool tangent = c.prediction == LinearPrediction::kTangent;
  c.prediction = t.choice("prediction", {"tangent", "commissioned"},
                          tangent ? "tangent" : "commissioned") == "tangent"
                     ? LinearPrediction::kTangent
                     : LinearPrediction::kCommissioned;
  c.linearize_at = t.nonnegative_or("linearize_at", c.linearize_at);
}

}  // namespace

ControllerSettings load_controller_settings(const ConfigTable& root) {
  ControllerSettings s;
  s.linear_mpc.blocks = {0.2};
  s.linear_mpc.hold = 9.8;
  if (auto t = root.table("controller")) {
    s.period = t->number_in_or("period", 0.001, 1.0, s.period);
    s.omega_max = t->positive_or("omega_max", s.omega_max);
    s.torque_max = t->positive_or("torque_max", s.torque_max);
    s.delay = t->number_in_or("delay", 0.0, 1.0, s.delay);
    s.default_law = t->choice("default_law", controller_names(), s.default_law);
    t->reject_unknown();
  }
  s.linear_period = s.period;
  if (auto t = root.table("softspeed")) {
    s.softspeed.a = t->positive_or("a", s.softspeed.a);
    s.softspeed.period = t->nonnegative_or("period", 0.0);
    s.softspeed.estimate_period = t->boolean_or("estimate_period", false);
    s.softspeed.inertia = t->nonnegative_or("inertia", 0.0);
    s.softspeed.inertia_compensation = t->nonnegative_or("inertia_compensation", 0.0);
    t->reject_unknown();
  } else {
    s.softspeed.period = 0;
    s.softspeed.inertia = 0;
  }
  s.softspeed.impedance = 0;
  if (auto t = root.table("impedance")) {
    s.impedance.alpha = t->positive_or("alpha", s.impedance.alpha);
    s.impedance.tau_hp = t->positive_or("tau_hp", s.impedance.tau_hp);
    s.impedance.tau_lp = t->nonnegative_or("tau_lp", s.impedance.tau_lp);
    t->reject_unknown();
  }
  s.impedance.impedance = 0;
  if (auto t = root.table("estimator")) read_estimator(*t, s.estimator);
  s.linear_estimator = s.estimator;
  if (auto t = root.table("nmpc")) read_mpc(*t, s.nmpc);
  if (auto t = root.table("linear_mpc")) {
    read_linear(*t, s.linear);
    read_mpc(*t, s.linear_mpc);
  }
  if (auto t = root.table("linear_estimator")) read_estimator(*t, s.linear_estimator);
  root.reject_unknown();
  return s;
}

ControllerSettings load_controller_settings(const std::filesystem::path& file) {
  auto doc = ConfigDoc::load_layered(file);  // `base = "..."`: docs/controllers.md, "Settings"
  return load_controller_settings(doc.root());
}

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> n{"stiff-pi", "softspeed", "impedance", "linear-mpc",
                                          "nmpc"};
  return n;
}

namespace {

// The linear MPC on its internal models (linear_mpc.hpp).
std::unique_ptr<Nmpc> make_linear_mpc(const ControllerSettings& s, const plant::Model& pm,
                                      const InternalModels& im, const Limits& limits) {
  NmpcConfig c = s.linear_mpc;
  c.delay = s.delay;
  // The same cost as the NMPC's, its wave term included (make_nmpc).
  if (c.z_wave == 0) c.z_wave = pm.impedance;
  if (s.linear.prediction == LinearPrediction::kCommissioned) {
    if (!im.linear) throw InputError("linear-mpc", "needs the linear model (commissioning artifact)");
    return std::make_unique<Nmpc>(as_reduced(*im.linear), s.linear_estimator, c, s.linear_period,
                                  limits, "linear-mpc");
  }
  if (!im.nonlinear) throw InputError("linear-mpc", "needs the reduced model (commissioning artifact)");
  double u_lin = s.linear.linearize_at;
  if (u_lin == 0) u_lin = im.linear ? im.linear->u_op : im.nonlinear->u_op;
  return std::make_unique<Nmpc>(*im.nonlinear, tangent_model(*im.nonlinear, u_lin),
                                s.linear_estimator, c, s.linear_period, limits, "linear-mpc");
}

}  // namespace

std::unique_ptr<Nmpc> make_nmpc(const std::string& name, const ControllerSettings& s,
                                const plant::Model& pm, const InternalModels& im,
                                const Limits& limits_in) {
  Limits limits = limits_in;
  limits.torque_max = s.torque_max;
  if (name == "nmpc") {
    if (!im.nonlinear) throw InputError("nmpc", "needs the reduced model (commissioning artifact)");
    NmpcConfig c = s.nmpc;
    c.delay = s.delay;
    if (c.z_wave == 0) c.z_wave = pm.impedance;
    // The wave term takes the input u for the top-drive speed. With a PI drive u is a setpoint
    // the drive follows ~0.1 s late, and the term still cures: on the three PI wells measured
    // (12-25) it took the cure from 4.64 to 2.20 s (deviated-3000m), 3.32 to 2.92 s
    // (field-1200m) and 3.76 to 1.70 s (a 2500 m S well); until 12-25 it was off there.
    return std::make_unique<Nmpc>(*im.nonlinear, s.estimator, c, s.period, limits, "nmpc");
  }
  if (name == "linear-mpc") return make_linear_mpc(s, pm, im, limits);
  throw InputError("controller", "'" + name + "' is not an optimizing controller");
}

std::unique_ptr<Controller> make_controller(const std::string& name, const ControllerSettings& s,
                                            const plant::Model& pm, const InternalModels& im,
                                            const Limits& limits_in) {
  if (name == "nmpc" || name == "linear-mpc") return make_nmpc(name, s, pm, im, limits_in);
  Limits limits = limits_in;
  limits.torque_max = s.torque_max;
  if (name == "stiff-pi") return std::make_unique<StiffPi>(s.period, limits);
  if (name == "softspeed") {
    SoftSpeedConfig c = s.softspeed;
    c.impedance = pm.impedance;
    if (c.inertia == 0) c.inertia = pm.drive.inertia;
    if (c.period == 0) {
      const auto f = plant::fixed_top_frequencies(pm);
      c.period = 2.0 * std::numbers::pi / f.at(0);
    }
    return std::make_unique<SoftSpeed>(s.period, limits, c);
  }
  if (name == "impedance") {
    ImpedanceConfig c = s.impedance;
    c.impedance = pm.impedance;
    return std::make_unique<Impedance>(s.period, limits, c);
  }
  throw InputError("controller", "unknown controller '" + name + "'");
}

}  // namespace stickslip::control
