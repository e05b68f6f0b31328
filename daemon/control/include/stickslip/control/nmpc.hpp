#pragma once
// Nonlinear MPC by single shooting on the reduced model, solved with NLopt's LD_SLSQP.
//
// Decision variables p_0..p_{m-1}: top-drive speed setpoints at the ends of m move blocks of
// lengths T_0..T_{m-1} (thesis: 3 x 1.5 s; down to one move per control period). Between knots
// the input is linear (first-order hold) starting from the setpoint in force u_prev, which is
// what a slew-limited drive does: the slew limit becomes the linear constraints
//   |p_j - p_{j-1}| <= s T_j   (p_{-1} = u_prev: the first move against the setpoint in force)
// and the bounds 0 <= p_j <= omega_max are NLopt bounds. After the last knot the input may be
// held for `hold` seconds more. The command applied for the next period is the first segment's
// value at t + period, so every applied setpoint satisfies the limits by construction.
//
// Cost (per second of horizon):
//   (1/H) * integral[ Q (w_bit - r)^2 + rho_band * max(0, |w_bit - r| - band r)^2
//                     + rho_torque * max(0, T_surface - T_max)^2
//                     + q_torque * (T_surface - T_mean)^2
//                     + q_wave * (T_surface - T_mean + Z (u - r))^2 ] dt  +  R sum_j (p_j - p_{j-1})^2
// T_mean is the measured surface torque low-passed over tau_torque: the q_torque term penalises
// the torsional wave arriving at the top. The q_wave term penalises the wave the top drive sends
// back down: on a pipe of impedance Z (z_wave) the downward wave is (dT + Z du)/2, which an
// impedance law u = r - dT/Z sets to zero. A target change has to send a wave down, so q_wave is
// off for wave_pause seconds after one (not after a switch-on at the speed in force), when the
// string ran steady before it (wave_steady): a change in stick-slip keeps the term, which is
// what cures it.
// The squared hinges are the soft constraints (the quadratic slack penalty of Maciejowski with
// the slacks eliminated). w_bit and T_surface come from the estimator's state, disturbance and
// bias. The gradient is exact for the discrete RK4 prediction (its adjoint, shooting.hpp).
//
// Robustness around NLopt 2.7.1's SLSQP: the warm start (the previous plan shifted by one
// period) is projected into the feasible set, since a start outside the bounds throws; maxeval
// and a wall-clock budget bound every solve (the budget is also checked inside the objective,
// which calls nlopt_force_stop, because maxtime is only checked between evaluations); the
// returned x is checked against every constraint (ftol/xtol can stop at an infeasible iterate,
// nlopt#368) and if it fails, the best feasible point evaluated is used instead, flagged;
// ROUNDOFF_LIMITED results are used when feasible. Nothing is clipped silently.
// Allocation: everything of ours is preallocated. NLopt's SLSQP mallocs its own workspace in
// every nlopt_optimize call; the solve runs inside a scope of the NMPC's own SolveArena
// (rt/include/stickslip/runtime/solve_arena.hpp), so with the heap hook linked (stickslipd, stickslip, the tests)
// those requests are served from memory taken at construction and the step allocates nothing.
// The daemon still runs the solve on a worker thread behind a deadline watchdog.
#include <Eigen/Dense>
#include <chrono>
#include <memory>
#include <vector>

#include "stickslip/control/controller.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/control/shooting.hpp"
#include "stickslip/runtime/solve_arena.hpp"

struct nlopt_opt_s;

namespace stickslip::control {
struct NmpcSlew;
}

namespace stickslip::control {

struct NmpcConfig {
  std::vector<double> blocks{1.5, 1.5, 1.5};  // move-block lengths [s]
  double hold = 0.0;          // prediction past the last move, input held [s]
  double h_max = 0.05;        // prediction step bound [s]
  Integrator integrator = Integrator::kRk4;  // how the prediction steps (shooting.hpp)
  double q = 1.0;             // weight on (w_bit - r)^2
  double r_du = 0.0;          // weight on (p_j - p_{j-1})^2
  double band = 0.2;          // soft band on bit speed, fraction of r
  double rho_band = 100.0;    // its penalty weight
  double rho_torque = 1e-4;   // penalty weight on torque above Limits::torque_max [1/(N m)^2]
  double q_torque = 0;        // weight on (T_surface - its slow mean)^2 [(rad/s)^2/(N m)^2]
  double tau_torque = 1.0;    // time constant of that mean [s]
  double q_wave = 0;          // weight on the downward wave (T_surface - T_mean + z_wave (u - r))^2
  double z_wave = 0;          // the pipe's characteristic impedance [N m s/rad]
  double wave_pause = 0;      // q_wave is off for this long after a target change [s]
  double wave_steady = 0;     // ... if the bit estimate stayed within band of the setpoint in
                              // force this long before it [s] (0: after every change)
  int max_eval = 40;          // per solve
  double max_time = 0.004;    // per solve [s]
  double ftol_rel = 1e-8;
  double xtol_rel = 1e-6;
  // A solve stops at a cost this small (NLopt's stopval). The cost is a sum of squares, >= 0,
  // so no plan can be better by more: mean (w_bit - r)^2 of 1e-12 is 1e-6 rad/s RMS, a
  // thousandth of the bus's setpoint step. Without it a settled loop, whose warm start is
  // already optimal (cost ~1e-21), spent 25 evaluations on two line searches in rounding noise.
  double stop_cost = 1e-12;
  double feas_tol = 1e-9;     // [rad/s] tolerance of the constraint check on NLopt's x
  KernelChoice kernel = KernelChoice::kAuto;  // fixed-size cost kernel where one exists
};

struct SolveStats {
  int evaluations = 0;
  int result = 0;             // nlopt_result
  double seconds = 0;         // wall time of the solve
  double cost = 0;
  std::uint32_t flags = 0;
};

class Nmpc final : public Controller {
 public:
  // The model is copied and owned. `label` names the controller ("nmpc", "linear-mpc").
  Nmpc(model::ReducedModel model, const EstimatorConfig& est, const NmpcConfig& cfg,
       double period, const Limits& limits, std::string_view label = "nmpc");
  ~Nmpc() override;
  Nmpc(const Nmpc&) = delete;
  Nmpc& operator=(const Nmpc&) = delete;

  std::string_view name() const override { return label_; }
  void reset(const Measurement& m, double setpoint_in_force, double target) override;
  void track(const Measurement& m, double setpoint_in_force, double t) override;
  Command step(const Measurement& m, double t) override;
  BitEstimate bit_estimate() const override;

  const SolveStats& last_solve() const { return stats_; }
  // After step(): the plan's setpoints for this period and the n-1 after it (out[0] is the
  // command just returned, the input at t + period; out[k] the first-order-hold input through
  // the knots at t + (k+1)*period, held after the last knot). What a deadline watchdog applies, shifted, when a later solve is
  // late. Allocation-free. Returns the number written (0 before the first step).
  int planned(double* out, int n) const noexcept;
  const Eigen::VectorXd& plan() const { return plan_; }  // the knots p_0..p_{m-1}
  // Before step(), when the setpoints the drive actually got differ from this controller's own
  // commands (a deadline watchdog sent its shifted plan or a fallback; a guard clamped; the bus
  // quantised): `prev` was in force a period ago, `cur` is in force now. The estimator's input
  // and the slew constraints then start from what was applied.
  void sync_applied(double prev, double cur) noexcept {
    if (!started_) return;
    u_prev_prev_ = prev;
    u_prev_ = cur;
  }
  const Ekf& estimator() const { return est_; }
  const NmpcConfig& config() const { return cfg_; }
  const char* kernel_shape() const noexcept { return cost_->shape(); }
  int moves() const { return m_; }
  // Where NLopt's per-solve mallocs go: served() counts them, fallbacks() those that did not fit.
  const SolveArena& arena() const { return *arena_; }

  // Cost and gradient at p (m values) from the current estimate; public for tests and bench.
  double evaluate(const double* p, double* grad);
  // The projected warm start for the current u_prev (public for tests).
  const Eigen::VectorXd& warm_start() const { return warm_; }
  bool feasible(const double* p, double tol) const;

 private:
  void shift_plan();
  void note_steadiness(double setpoint_in_force);  // after each estimator update
  // A change from steady running, or during a pause, (re)starts the pause; one in stick-slip not.
  long pause_after_change() const {
    return steady_ticks_ >= steady_need_ || ticks_since_target_ < pause_ticks_ ? 0 : pause_ticks_;
  }
  void project(Eigen::VectorXd& p) const;

  model::ReducedModel model_;
  NmpcConfig cfg_;
  std::string label_;
  Ekf est_;
  int m_ = 0;
  double horizon_ = 0;
  std::unique_ptr<ShootingCost> cost_;
  nlopt_opt_s* opt_ = nullptr;
  std::unique_ptr<NmpcSlew> slew_;
  std::unique_ptr<SolveArena> arena_;
  Eigen::VectorXd plan_, warm_, best_, lb_, ub_;
  double best_cost_ = 0, u_prev_ = 0, u_prev_prev_ = 0;
  double torque_mean_ = 0;        // low-passed measured surface torque (tau_torque)
  double wave_target_ = 0;        // the target the wave pause last restarted for
  long ticks_since_target_ = 0;   // solves since the target last changed (up to pause_ticks_)
  long pause_ticks_ = 0;          // wave_pause in control periods
  long steady_ticks_ = 0;         // periods the bit estimate has been in band (up to steady_need_)
  long steady_need_ = 0;          // wave_steady in control periods
  bool started_ = false;
  std::chrono::steady_clock::time_point deadline_;
  SolveStats stats_;
};

// The linear MPC of the thesis's comparison: the same optimiser and estimator on the linear
// 4-state model (no friction channel; its prediction is linear, so each solve is a QP).
model::ReducedModel as_reduced(const model::LinearReducedModel& lin);

}  // namespace stickslip::control
