// The baselines' search spaces (search_space.hpp).
#include "stickslip/tune/search_space.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "stickslip/common/error.hpp"
#include "stickslip/plant/linearize.hpp"

namespace stickslip::tune {

namespace {

// The linear MPC's: its linearization speed, its move grid (moves of one length, then the input
// held), the weights of its cost (q = 1 fixes the scale) and its EKF's two noise intensities.
SearchSpace linear_mpc_space(const control::ControllerSettings& s, const control::InternalModels& im) {
  const control::NmpcConfig& c = s.linear_mpc;
  const double lin = s.linear.linearize_at > 0 ? s.linear.linearize_at
                     : im.linear                ? im.linear->u_op
                                                : 7.0;
  const auto moves = static_cast<double>(c.blocks.size());
  const double block = std::accumulate(c.blocks.begin(), c.blocks.end(), 0.0) / moves;
  const control::EstimatorConfig& e = s.linear_estimator;
  return {"linear-mpc", "linear_mpc",
          {{"linearize_at", 4.0, 16.0, std::clamp(lin, 4.0, 16.0)},
           {"moves", 1.0, 5.0, std::clamp(moves, 1.0, 5.0), false, true},
           {"block", 0.02, 1.0, std::clamp(block, 0.02, 1.0)},
           {"hold", 0.0, 12.0, std::clamp(c.hold, 0.0, 12.0)},
           {"r_du", 1e-5, 1.0, c.r_du, true},
           {"q_torque", 1e-8, 1e-4, c.q_torque, true},
           {"q_wave", 1e-7, 1e-3, c.q_wave, true},
           {"q_friction", 1e4, 1e7, e.q_friction, true, false, "linear_estimator"},
           {"q_disturbance", 1e4, 1e7, e.q_disturbance, true, false, "linear_estimator"}}};
}

void set_linear_mpc(const std::string& k, double v, control::ControllerSettings& s, long& moves,
                    double& block) {
  if (k == "linearize_at") s.linear.linearize_at = v;
  else if (k == "moves") moves = std::lround(v);
  else if (k == "block") block = v;
  else if (k == "hold") s.linear_mpc.hold = v;
  else if (k == "r_du") s.linear_mpc.r_du = v;
  else if (k == "q_torque") s.linear_mpc.q_torque = v;
  else if (k == "q_wave") s.linear_mpc.q_wave = v;
  else if (k == "q_friction") s.linear_estimator.q_friction = v;
  else if (k == "q_disturbance") s.linear_estimator.q_disturbance = v;
}

}  // namespace

const std::vector<std::string>& tunable_controllers() {
  static const std::vector<std::string> n{"softspeed", "impedance", "linear-mpc"};
  return n;
}

bool needs_artifact(const std::string& controller) { return controller == "linear-mpc"; }

SearchSpace search_space(const std::string& controller, const control::ControllerSettings& s,
                         const plant::Model& pm, const control::InternalModels& im) {
  if (controller == "softspeed") {
    // SoftSpeed's three: the damping gain (kp = a Z), the virtual inertia and the tuning period;
    // the shipped 0s mean "the drive's inertia" and "the first fixed-top mode".
    const double mode = 2.0 * std::numbers::pi / plant::fixed_top_frequencies(pm).at(0);
    const double inertia = s.softspeed.inertia > 0 ? s.softspeed.inertia : pm.drive.inertia;
    const double period = s.softspeed.period > 0 ? s.softspeed.period : mode;
    return {controller, "softspeed",
            {{"a", 0.1, 3.0, s.softspeed.a},
             {"inertia", 0.05 * pm.drive.inertia, 3.0 * pm.drive.inertia, inertia},
             {"period", 0.5 * mode, 1.6 * mode, std::clamp(period, 0.5 * mode, 1.6 * mode)}}};
  }
  if (controller == "impedance") {
    return {controller, "impedance",
            {{"alpha", 0.1, 2.0, s.impedance.alpha},
             {"tau_hp", 0.2, 6.0, s.impedance.tau_hp},
             {"tau_lp", 0.0, 0.2, s.impedance.tau_lp}}};
  }
  if (controller == "linear-mpc") return linear_mpc_space(s, im);
  std::string names;
  for (const auto& n : tunable_controllers()) names += (names.empty() ? "" : ", ") + n;
  throw InputError("CONTROLLER", "'" + controller + "' cannot be tuned (tunable: " + names + ")");
}

control::ControllerSettings with_params(const SearchSpace& sp, control::ControllerSettings s,
                                        const std::vector<double>& x) {
  long moves = static_cast<long>(s.linear_mpc.blocks.size());
  double block = s.linear_mpc.blocks.empty() ? 0.2 : s.linear_mpc.blocks[0];
  bool grid = false;
  for (std::size_t i = 0; i < sp.params.size(); ++i) {
    const std::string& k = sp.params[i].key;
    const double v = x.at(i);
    if (sp.controller == "softspeed") {
      if (k == "a") s.softspeed.a = v;
      else if (k == "inertia") s.softspeed.inertia = v;
      else if (k == "period") s.softspeed.period = v;
    } else if (sp.controller == "impedance") {
      if (k == "alpha") s.impedance.alpha = v;
      else if (k == "tau_hp") s.impedance.tau_hp = v;
      else if (k == "tau_lp") s.impedance.tau_lp = v;
    } else if (sp.controller == "linear-mpc") {
      set_linear_mpc(k, v, s, moves, block);
      grid = grid || k == "moves" || k == "block";
    }
  }
  if (grid) s.linear_mpc.blocks.assign(static_cast<std::size_t>(std::max(1L, moves)), block);
  return s;
}

}  // namespace stickslip::tune
