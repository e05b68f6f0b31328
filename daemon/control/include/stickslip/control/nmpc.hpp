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
// the torsional wave arriving at the top. With torque_ref "steady", while the wave term is on,
// T_mean is replaced by T_mean + w (T_ss - T_mean), T_ss the prediction model's steady surface
// torque at the target with the estimated disturbance (Newton each period from the last one):
// the mean lags the torque a new target or a cured stick-slip settles to and holds the drive
// off it; w = torque_ref_weight (1: T_ss alone, which slowed the cure and the noisy cure). The q_wave term penalises the wave the top drive sends
// back down: on a pipe of impedance Z (z_wave) the downward wave is (dT + Z du)/2, which an
// impedance law u = r - dT/Z sets to zero. A target change has to send a wave down, so q_wave is
// off for wave_pause seconds after one (not after a switch-on at the speed in force), when the
// string ran steady before it (wave_steady): a change in stick-slip keeps the term, which is
// what cures it. With torque_pause the q_torque term is off in the same pause: a step must
// accelerate the string, and T_mean lags that torque (with a PI drive, where q_wave is 0, the
// term alone held the field well's steps back).
// In the same pause the band hinge narrows to settle_band (a step is judged by entering and
// staying in a narrow band, a cure by damping), and at a target change SLSQP starts from the
// cheaper of the shifted plan and the full-slew ramp to the target (from the shifted plan alone
// the narrow hinge could return the start and lose a period).
// The squared hinges are the soft constraints (the quadratic slack penalty of Maciejowski with
// the slacks eliminated). w_bit and T_surface come from the estimator's state, disturbance and
// bias. The gradient is exact for the discrete RK4 prediction (its adjoint, shooting.hpp).
//
// Robustness around NLopt 2.7.1's SLSQP: the warm start (the previous plan shifted by one
// period) is projected into the feasible set, since a start outside the bounds throws; maxeval
// and a wall-clock budget bound every solve (the budget is checked inside the objective, every
// 4th evaluation, which calls nlopt_force_stop; NLopt's own maxtime is not set, since it reads
// the clock after every evaluation, a ~50 us system call inside user-mode linux); the
// returned x is checked against every constraint (ftol/xtol can stop at an infeasible iterate,
// nlopt#368) and if it fails, the best feasible point evaluated is used instead, flagged;
// ROUNDOFF_LIMITED results are used when feasible. Nothing is clipped silently.
// Allocation: everything of ours is preallocated. NLopt's SLSQP mallocs its own workspace in
// every nlopt_optimize call; the solve runs inside a scope of the NMPC's own SolveArena
// (rt/include/stickslip/runtime/solve_arena.hpp), so with the heap hook linked (stickslipd, stickslip, the tests)
// those requests are served from memory taken at construction and the step allocates nothing.
// The daemon still runs the solve on a worker thread behind a deadline watchdog.
//
// Structure: a constant problem, a preallocated workspace and a state (nmpc_problem.hpp,
// nmpc_solve.hpp), worked on by free functions; Nmpc owns one of each and is the Controller.
#include <string>
#include <string_view>

#include "stickslip/control/controller.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/nmpc_problem.hpp"
#include "stickslip/control/nmpc_solve.hpp"
#include "stickslip/control/shooting.hpp"
#include "stickslip/runtime/solve_arena.hpp"

namespace stickslip::control {

class Nmpc final : public Controller {
 public:
  // The model is copied and owned. `label` names the controller ("nmpc", "linear-mpc").
  Nmpc(model::ReducedModel model, const EstimatorConfig& est, const NmpcConfig& cfg,
       double period, const Limits& limits, std::string_view label = "nmpc");
  // The estimator on `model`, the prediction on `prediction` (same coordinates; the linear
  // MPC, linear_mpc.hpp).
  Nmpc(model::ReducedModel model, model::ReducedModel prediction, const EstimatorConfig& est,
       const NmpcConfig& cfg, double period, const Limits& limits, std::string_view label);
  Nmpc(const Nmpc&) = delete;
  Nmpc& operator=(const Nmpc&) = delete;

  std::string_view name() const override { return label_; }
  void reset(const Measurement& m, double setpoint_in_force, double target) override;
  void track(const Measurement& m, double setpoint_in_force, double t) override;
  // One period with this controller's own previous commands in force.
  Command step(const Measurement& m, double t) override;
  // One period with `applied` in force: what the drive actually got, when it differs from this
  // controller's own commands (a deadline watchdog sent its shifted plan or a fallback; a guard
  // clamped; the bus quantised). The estimator's input and the slew constraints start from it.
  // Before the first step after construction with no reset or track, it is not used (the step
  // resets from m, as step(m, t) does).
  Command step(const Measurement& m, double t, const AppliedSetpoints& applied);
  // The next step's solve also ends by deadline_ns (CLOCK_MONOTONIC, runtime::now_ns; 0: only
  // max_time) and when *cancel turns true (null: never): a deadline worker's job limits.
  void set_solve_limit(int64_t deadline_ns, const std::atomic<bool>* cancel) noexcept {
    ws_.limit = {deadline_ns, cancel};
  }
  BitEstimate bit_estimate() const override;

  const SolveStats& last_solve() const { return state_.stats; }
  // After step(): the plan's setpoints for this period and the n-1 after it (out[0] is the
  // command just returned, the input at t + period; out[k] the first-order-hold input through
  // the knots at t + (k+1)*period, held after the last knot). What a deadline watchdog applies,
  // shifted, when a later solve is late. Allocation-free. Returns the number written (0 before
  // the first step).
  int planned(double* out, int n) const noexcept;
  const Eigen::VectorXd& plan() const { return state_.plan; }  // the knots p_0..p_{m-1}
  const Ekf& estimator() const { return state_.est; }
  const NmpcConfig& config() const { return problem_.cfg; }
  const char* kernel_shape() const noexcept { return ws_.cost->shape(); }
  int moves() const { return problem_.moves; }
  // Where NLopt's per-solve mallocs go: served() counts them, fallbacks() those that did not fit.
  const SolveArena& arena() const { return ws_.arena; }
  const NmpcProblem& problem() const { return problem_; }
  const NmpcState& state() const { return state_; }

  // Cost and gradient at p (m values) from the current estimate, with the last command in
  // force; public for tests and bench.
  double evaluate(const double* p, double* grad);
  // The projected warm start of the last step (public for tests).
  const Eigen::VectorXd& warm_start() const { return ws_.warm; }
  // Bounds and slew against the last command.
  bool feasible(const double* p, double tol) const;

 private:
  const NmpcProblem problem_;
  std::string label_;
  NmpcWorkspace ws_;
  NmpcState state_;  // its estimator refers to problem_.model
};

}  // namespace stickslip::control
