// The effective controller settings written out as TOML (factory.hpp): what a layered
// controllers file comes to, every key loaded from the file or its bases, or defaulted.
#include <sstream>

#include "stickslip/common/toml_float.hpp"
#include "stickslip/control/factory.hpp"

namespace stickslip::control {

namespace {

std::string num(double v) { return toml_float(v); }

std::string nums(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

void estimator(std::ostringstream& o, const char* table, const EstimatorConfig& e) {
  o << "\n[" << table << "]\nq_friction = " << num(e.q_friction) << "\nq_input = " << num(e.q_input)
    << "\nq_disturbance = " << num(e.q_disturbance)
    << "\nq_disturbance_rate = " << num(e.q_disturbance_rate)
    << "\ntau_disturbance_rate = " << num(e.tau_disturbance_rate) << "\nr_torque = " << num(e.r_torque)
    << "\ntau_bias = " << num(e.tau_bias) << "\ntau_lowpass = " << num(e.tau_lowpass)
    << "\nh_max = " << num(e.h_max) << "\nforward_only = " << (e.forward_only ? "true" : "false")
    << "\n";
}

// An MPC's keys, read_mpc's (factory.cpp), after its table's header.
void mpc(std::ostringstream& o, const NmpcConfig& c) {
  o << "blocks = " << nums(c.blocks) << "\nhold = " << num(c.hold) << "\nh_max = " << num(c.h_max)
    << "\nintegrator = \"" << integrator_name(c.integrator) << "\"\nq = " << num(c.q)
    << "\nr_du = " << num(c.r_du) << "\nband = " << num(c.band) << "\nrho_band = " << num(c.rho_band)
    << "\nsettle_band = " << num(c.settle_band)
    << "\nrho_torque = " << num(c.rho_torque) << "\nq_torque = " << num(c.q_torque)
    << "\ntau_torque = " << num(c.tau_torque) << "\ntorque_ref = \""
    << (c.torque_ref == TorqueReference::kSteady ? "steady" : "mean")
    << "\"\ntorque_ref_weight = " << num(c.torque_ref_weight)
    << "\ntorque_follow = " << num(c.torque_follow)
    << "\nsteady_friction = " << num(c.steady_friction) << "\nq_wave = " << num(c.q_wave)
    << "\nz_wave = " << num(c.z_wave) << "\nwave_pause = " << num(c.wave_pause)
    << "\nwave_steady = " << num(c.wave_steady)
    << "\ntorque_pause = " << (c.torque_pause ? "true" : "false") << "\nmax_eval = " << c.max_eval
    << "\nmax_steps = " << c.max_steps
    << "\nmax_time = " << num(c.max_time) << "\nftol_rel = " << num(c.ftol_rel)
    << "\nxtol_rel = " << num(c.xtol_rel) << "\nstop_cost = " << num(c.stop_cost) << "\n";
}

}  // namespace

std::string controller_settings_toml(const ControllerSettings& s) {
  std::ostringstream o;
  o << "[controller]\nperiod = " << num(s.period) << "\nomega_max = " << num(s.omega_max)
    << "\ntorque_max = " << num(s.torque_max) << "\ndelay = " << num(s.delay)
    << "\ndefault_law = \"" << s.default_law << "\"\n";
  const SoftSpeedConfig& ss = s.softspeed;
  o << "\n[softspeed]\na = " << num(ss.a) << "\nperiod = " << num(ss.period)
    << "\nestimate_period = " << (ss.estimate_period ? "true" : "false")
    << "\ninertia = " << num(ss.inertia) << "\ninertia_compensation = " << num(ss.inertia_compensation)
    << "\n";
  o << "\n[impedance]\nalpha = " << num(s.impedance.alpha) << "\ntau_hp = " << num(s.impedance.tau_hp)
    << "\ntau_lp = " << num(s.impedance.tau_lp) << "\n";
  estimator(o, "estimator", s.estimator);
  o << "\n[nmpc]\n";
  mpc(o, s.nmpc);
  o << "\n[linear_mpc]\nprediction = \""
    << (s.linear.prediction == LinearPrediction::kTangent ? "tangent" : "commissioned")
    << "\"\nlinearize_at = " << num(s.linear.linearize_at) << "\n";
  mpc(o, s.linear_mpc);
  estimator(o, "linear_estimator", s.linear_estimator);
  return o.str();
}

}  // namespace stickslip::control
