#pragma once
// The NMPC's state and workspace, and the functions that run it on its constant problem
// (nmpc_problem.hpp), after pinocchio's Model + Data and acados' dims/options + memory:
//   NmpcProblem    const, built once;
//   NmpcWorkspace  preallocated scratch of one solve: the cost kernel, the NLopt handle and its
//                  arena, the warm start and best point, the slew constraints' data, the deadline;
//                  its contents mean nothing between solves;
//   NmpcState      what carries from one period to the next: the estimate, the plan, the torque
//                  mean, the wave-pause bookkeeping, the last solve's statistics.
// The setpoints the drive actually got are an input of each step (AppliedSetpoints), owned by
// whoever drives the NMPC; the state keeps only the NMPC's own last command and the start of
// its plan. Nothing here allocates after construction (the solve's mallocs go to the arena).
#include <Eigen/Dense>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "stickslip/runtime/solve_arena.hpp"
#include "stickslip/control/controller.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/nmpc_problem.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/control/shooting.hpp"

struct nlopt_opt_s;

namespace stickslip::control {

// The top-drive setpoints in force: `previous` a period ago, `current` now. What the drive got,
// which differs from the NMPC's own commands when a deadline watchdog sent its shifted plan or a
// fallback, a guard clamped, or the bus quantised. The estimator's input ramps from previous to
// current over the last period, and the slew constraints start from current.
struct AppliedSetpoints {
  double previous = 0, current = 0;
};

struct SolveStats {
  int evaluations = 0;
  int result = 0;             // nlopt_result
  double seconds = 0;         // wall time of the solve
  double cost = 0;
  std::uint32_t flags = 0;
};

struct NmpcState {
  NmpcState(const NmpcProblem& pb, const EstimatorConfig& est_cfg);

  // The setpoints this NMPC itself put in force: what a step takes when no one tells it
  // otherwise (Controller::step).
  AppliedSetpoints own() const { return {plan_start, command}; }

  Ekf est;                        // refers to the problem's model; on measurement time
  // The setpoints in force at the last problem.history ticks, newest first: inputs(0) now,
  // inputs(i) i periods ago. The estimator's input comes from here a loop delay back, and the
  // prediction runs through the ones still in flight.
  Eigen::VectorXd inputs;
  double delay = 0;               // the loop delay of the last step [s] (config + age)
  double last_t = std::numeric_limits<double>::quiet_NaN();  // the controller time of the last update [s]
  Eigen::VectorXd plan;           // the knots p_0..p_{m-1}
  double plan_start = 0;          // the setpoint in force when the plan was solved (its start)
  double command = 0;             // the last command (after reset or track: the setpoint in force)
  double torque_mean = 0;         // low-passed measured surface torque (tau_torque)
  SteadyTorque steady;            // the prediction model at rest at the target (TorqueReference)
  double torque_ref = 0;          // what the q_torque and q_wave terms hold the torque to
  double wave_target = 0;         // the target the wave pause last restarted for
  long ticks_since_target = 0;    // solves since the target last changed (up to pause_ticks)
  long steady_ticks = 0;          // periods the bit estimate has been in band (up to steady_need)
  long seen_steady_ticks = 0;     // as steady_ticks, from 0 at the estimator's start
  bool started = false;
  bool cold = true;               // the plan is a hold (after a reset or track), not a solved one
  bool target_changed = false;    // the target differs from the last solve's
  SolveStats stats;               // of the last solve
};

class NmpcWorkspace;

// What the objective and the constraints see during one solve (NLopt's callback data).
struct SolveContext {
  const NmpcProblem* problem = nullptr;
  NmpcWorkspace* workspace = nullptr;
  NmpcState* state = nullptr;
  double target = 0;
  double in_force = 0;  // the setpoint in force: p_{-1} of the slew constraints and the cost
};

// The slew constraints' data (nmpc_workspace.cpp).
struct SlewData {
  const std::vector<double>* blocks = nullptr;
  double slew = 0;
  const double* in_force = nullptr;
};

// Built once for its problem; neither copied nor moved (NLopt holds pointers into it).
class NmpcWorkspace {
 public:
  explicit NmpcWorkspace(const NmpcProblem& pb);
  ~NmpcWorkspace();
  NmpcWorkspace(const NmpcWorkspace&) = delete;
  NmpcWorkspace& operator=(const NmpcWorkspace&) = delete;

  std::unique_ptr<ShootingCost> cost;
  nlopt_opt_s* opt = nullptr;
  SolveArena arena;  // where NLopt's per-solve mallocs go
  Eigen::VectorXd warm, best, lb, ub;
  Eigen::VectorXd ramp;  // the other start at a target change: straight at it, at full slew
  double best_cost = 0;
  SlewData slew;
  std::vector<double> slew_tol;
  Predictor ahead;                // the estimate carried over the loop delay
  Eigen::VectorXd x_ahead;        // ... to when this step's setpoint takes effect
  const Eigen::VectorXd* x0 = nullptr;  // where the solve's prediction starts
  // The solve's deadline on CLOCK_MONOTONIC (runtime::now_ns: the daemon's one clock): max_time
  // after the step began, or the job's own deadline if sooner (limit); SLSQP also stops when
  // the limit's cancel flag is raised (the deadline worker raises it on a miss).
  int64_t deadline_ns = 0;
  struct Limit {
    int64_t deadline_ns = 0;                  // 0: none
    const std::atomic<bool>* cancel = nullptr;
  } limit;  // for the next step only (Nmpc::set_solve_limit)
  SolveContext ctx;
  // The line search's bookkeeping (nmpc_objective): the last point evaluated, and the cost at
  // SLSQP's current iterate (the last point whose gradient was computed).
  Eigen::VectorXd last_p;
  bool have_last = false;
  double iterate_cost = 0;
  bool have_iterate = false;
};

// Bumpless start from m with `setpoint_in_force` in force, heading for `target`.
void nmpc_reset(const NmpcProblem& pb, NmpcState& st, const Measurement& m,
                double setpoint_in_force, double target);
// While another law drives: the estimate follows, the plan holds the setpoint in force.
// t: the controller's time [s]; periods since the last update that no tick ran are carried over.
void nmpc_track(const NmpcProblem& pb, NmpcState& st, const Measurement& m,
                double setpoint_in_force, double t);
// One control period with `applied` in force, at the controller's time t [s]. Before the state
// has started (no reset or track yet) it resets from m first and `applied` is not used: nothing
// was applied yet. told: `applied` is what the caller applied (stickslipd), not the state's own.
Command nmpc_step(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, const Measurement& m,
                  double target, const AppliedSetpoints& applied, double t, bool told);
// Cost and gradient at p (moves values) from the state's estimate with `in_force` as p_{-1};
// counts the evaluation and keeps the best feasible point of the solve.
double nmpc_evaluate(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, double target,
                     double in_force, const double* p, double* grad);
// SLSQP's objective: nmpc_evaluate, but without the adjoint where NLopt asks for a gradient
// that SLSQP cannot use (a line search's first trial point costing more than the current
// iterate: nmpc_solve.cpp); the gradient is then left at zero.
double nmpc_objective(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, double target,
                      double in_force, const double* p, double* grad);
// Bounds and slew against `in_force`, to tol.
bool nmpc_feasible(const NmpcProblem& pb, double in_force, const double* p, double tol);
// The plan's setpoints for this period and the n-1 after it (Nmpc::planned).
int nmpc_planned(const NmpcProblem& pb, const NmpcState& st, double* out, int n) noexcept;

}  // namespace stickslip::control
