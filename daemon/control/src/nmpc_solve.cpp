// One NMPC step on its problem, workspace and state (nmpc_solve.hpp; formulation in nmpc.hpp).
#include "stickslip/control/nmpc_solve.hpp"

#include <nlopt.h>

#include "stickslip/runtime/clock.hpp"

#include <algorithm>
#include <cmath>

namespace stickslip::control {

namespace {

// A change from steady running, or during a pause, (re)starts the pause; one in stick-slip not.
long pause_after_change(const NmpcProblem& pb, const NmpcState& st) {
  return st.steady_ticks >= pb.steady_need || st.ticks_since_target < pb.pause_ticks
             ? 0
             : pb.pause_ticks;
}

// After each estimator update.
void note_steadiness(const NmpcProblem& pb, NmpcState& st, double setpoint_in_force) {
  const bool in_band = std::abs(st.est.bit_speed() - setpoint_in_force) <=
                       pb.cfg.band * std::abs(setpoint_in_force);
  st.steady_ticks = in_band ? std::min(st.steady_ticks + 1, pb.steady_need) : 0;
  st.seen_steady_ticks = in_band ? std::min(st.seen_steady_ticks + 1, pb.steady_need) : 0;
}

void follow_torque(const NmpcProblem& pb, NmpcState& st, double torque) {
  st.torque_mean += pb.period / (pb.cfg.tau_torque + pb.period) * (torque - st.torque_mean);
  st.torque_ref = st.torque_mean;
}

// The torque the wave terms hold the top to for this solve: the low-passed measurement, or the
// model's steady torque at the target (the mean lags a new target's torque for tau_torque).
// While running steady, torque_follow moves it towards the measured torque: a load step from
// steady running reaches the estimated disturbance only over ~1.7 s (WOB +30 %; less with
// steady_friction, set_friction_regime), and a reference
// that lags it takes the top drive down further than the new load needs (docs/controllers.md,
// "The load step").
void set_torque_ref(const NmpcProblem& pb, NmpcState& st, double target, double torque) {
  const bool wave_on = pb.cfg.q_wave > 0 && st.ticks_since_target >= pb.pause_ticks;
  if (!wave_on) return;
  if (pb.cfg.torque_ref == TorqueReference::kSteady) {
    double steady = 0;
    st.steady.torque(target, st.est.disturbance(), steady);
    st.torque_ref += pb.cfg.torque_ref_weight * (steady - st.torque_mean);
  }
  if (st.steady_ticks >= pb.steady_need)
    st.torque_ref += pb.cfg.torque_follow * (torque - st.torque_ref);
}

// The estimator starts at rest at the setpoint in force.
void start_estimate(const NmpcProblem& pb, NmpcState& st, const Measurement& m,
                    double setpoint_in_force) {
  st.est.reset(setpoint_in_force, m.torque);
  st.inputs.setConstant(setpoint_in_force);
  st.torque_mean = st.torque_ref = m.torque;
  st.steady_ticks = pb.steady_need;
  st.seen_steady_ticks = 0;
}

// One tick on: the setpoints in force now and a period ago go to the front of the history.
void shift_inputs(NmpcState& st, const AppliedSetpoints& in) {
  const Eigen::Index n = st.inputs.size();
  for (Eigen::Index i = n - 1; i >= 2; --i) st.inputs(i) = st.inputs(i - 1);
  st.inputs(1) = in.previous;
  st.inputs(0) = in.current;
}

// The setpoint in force `ticks` periods ago (fractional: linear between ticks, as the drive
// ramps), clamped to the history kept.
double input_ago(const NmpcState& st, double ticks) {
  const double top = static_cast<double>(st.inputs.size() - 1);
  const double x = std::clamp(ticks, 0.0, top);
  const auto i = static_cast<Eigen::Index>(std::floor(x));
  const double f = x - static_cast<double>(i);
  return f > 0 ? st.inputs(i) + f * (st.inputs(i + 1) - st.inputs(i)) : st.inputs(i);
}

// At most this many periods are carried over (0.5 s at 50 Hz): a longer gap (a FAULT) is not
// carried at all but left to the measurements, which bounds the work of one step.
constexpr long kMaxCarried = 25;

// The periods since the last update that no tick ran (a stalled wake-up, a busy worker, a
// FAULT): the estimate is carried over them on the setpoint held, so that it stays on the
// plant's clock. Without it, one tick skipped in the cure's stick-slip put the bit-speed estimate
// 0.42 rad/s off one that was not, a 0.2 s gap 4.2 rad/s (docs/controllers.md, "A tick that did
// not run"). t: the controller's time [s]; held: the setpoint in force over the gap.
// Returns the periods carried over.
long carry_over_missed(const NmpcProblem& pb, NmpcState& st, double t, double held) {
  const double last = st.last_t;
  st.last_t = t;
  if (!std::isfinite(last) || !std::isfinite(t)) return 0;
  const long missed = std::lround((t - last) / pb.period) - 1;
  if (missed <= 0 || missed > kMaxCarried) return 0;
  const double lag = st.delay / pb.period;
  for (long i = 0; i < missed; ++i) {
    shift_inputs(st, {st.inputs(0), held});
    st.est.predict(input_ago(st, lag + 1), input_ago(st, lag));
  }
  return missed;
}

// The loop delay of this step: configured plus measured, within the history.
double loop_delay(const NmpcProblem& pb, const Measurement& m) {
  const double age = std::clamp(std::isfinite(m.measured_delay) ? m.measured_delay : 0.0, 0.0,
                                NmpcProblem::kMaxAge);
  return pb.cfg.delay + age;
}

// Running steady at a target: the bit estimate seen within band of a setpoint > 0 for
// wave_steady (torque_follow's test, from the last update, but counted from the estimator's
// start, not from the start's assumption of steady running), outside the wave pause. Then the
// estimator's bit-friction noise is scaled by steady_friction: that noise is there for the
// stick transitions, and with it the EKF put a load step from steady running into the friction
// states first, its disturbance reaching the load only ~2 s later (docs/controllers.md,
// "The load step").
void set_friction_regime(const NmpcProblem& pb, NmpcState& st) {
  if (pb.cfg.steady_friction == 1.0) return;
  const bool steady = st.inputs(0) > 0 && st.seen_steady_ticks >= pb.steady_need &&
                      st.ticks_since_target >= pb.pause_ticks;
  st.est.set_friction_noise_scale(steady ? pb.cfg.steady_friction : 1.0);
}

// The estimator on measurement time: the plant a loop delay ago, driven by the setpoints in
// force a loop delay before this period and the last.
std::uint32_t update_estimate(const NmpcProblem& pb, NmpcState& st, const Measurement& m) {
  set_friction_regime(pb, st);
  const double lag = st.delay / pb.period;
  return st.est.update(input_ago(st, lag + 1), input_ago(st, lag), m);
}

// The estimate carried forward over the loop delay, through the setpoints in flight, to when
// this step's setpoint takes effect (the start of the solve's prediction). RK4 steps of at most
// the estimator's, split where the input's ramp turns (at each tick).
void predict_over_delay(const NmpcProblem& pb, NmpcWorkspace& ws, const NmpcState& st) {
  if (st.delay <= 0) {
    ws.x0 = &st.est.x();
    return;
  }
  ws.x_ahead = st.est.x();
  const double h_max = pb.delay_step;
  double ago = st.delay / pb.period;  // ticks back of the input at the current prediction time
  while (ago > 1e-12) {
    const double next = std::ceil(ago - 1.0 - 1e-12) > 0 ? std::ceil(ago - 1.0 - 1e-12) : 0.0;
    const double span = (ago - next) * pb.period;
    const int n = std::max(1, static_cast<int>(std::ceil(span / h_max - 1e-9)));
    const double h = span / n;
    for (int k = 0; k < n; ++k) {
      const double a0 = ago - (ago - next) * k / n, a1 = ago - (ago - next) * (k + 1.0) / n;
      InputPoint u[3];
      u[0].u = input_ago(st, a0);
      u[2].u = input_ago(st, a1);
      u[1].u = 0.5 * (u[0].u + u[2].u);
      ws.ahead.step(ws.x_ahead, nullptr, h, st.est.disturbance(), u);
    }
    ago = next;
  }
  ws.x0 = &ws.x_ahead;
}

void project(const NmpcProblem& pb, double in_force, Eigen::VectorXd& p) {
  double prev = in_force;
  for (int j = 0; j < pb.moves; ++j) {
    const double d = pb.limits.slew * pb.cfg.blocks[static_cast<std::size_t>(j)];
    p(j) = std::clamp(p(j), prev - d, prev + d);
    p(j) = std::clamp(p(j), 0.0, pb.limits.omega_max);
    prev = p(j);
  }
}

// The old plan's piecewise-linear input (knots at cumulative block ends, `start` at 0) at t;
// held past the end.
double plan_input(const NmpcProblem& pb, const Eigen::VectorXd& plan, double start, double t) {
  double t0 = 0, v0 = start;
  for (int i = 0; i < pb.moves; ++i) {
    const double t1 = t0 + pb.cfg.blocks[static_cast<std::size_t>(i)];
    if (t <= t1) return v0 + (plan(i) - v0) * (t - t0) / (t1 - t0);
    t0 = t1;
    v0 = plan(i);
  }
  return plan(pb.moves - 1);
}

// The warm start: the previous plan, which started from applied.previous, shifted by one
// period (the new knots are its input at knot time + period), projected against the limits
// from applied.current.
void shift_plan(const NmpcProblem& pb, const NmpcState& st, const AppliedSetpoints& applied,
                Eigen::VectorXd& warm) {
  double tk = 0;
  for (int j = 0; j < pb.moves; ++j) {
    tk += pb.cfg.blocks[static_cast<std::size_t>(j)];
    warm(j) = plan_input(pb, st.plan, applied.previous, tk + pb.period);
  }
  project(pb, applied.current, warm);
}

// The wave pause's bookkeeping for this solve's target.
void advance_wave_pause(const NmpcProblem& pb, NmpcState& st, double target) {
  st.target_changed = target != st.wave_target;
  if (st.target_changed) {
    st.wave_target = target;
    st.ticks_since_target = pause_after_change(pb, st);
  }
  if (st.ticks_since_target < pb.pause_ticks) ++st.ticks_since_target;
}

std::uint32_t result_flags(nlopt_result res) {
  std::uint32_t flags = kOk;
  if (res == NLOPT_MAXEVAL_REACHED || res == NLOPT_MAXTIME_REACHED) flags |= kSolverNotConverged;
  if (res == NLOPT_MAXTIME_REACHED || res == NLOPT_FORCED_STOP) flags |= kTimeBudget;
  return flags;
}

// NLopt's answer, or the best feasible point evaluated, or the warm start (nmpc.hpp).
std::uint32_t choose_plan(const NmpcProblem& pb, const NmpcWorkspace& ws, NmpcState& st,
                          double in_force, nlopt_result res, double& f) {
  std::uint32_t flags = result_flags(res);
  const bool ok_code = res > 0 || res == NLOPT_ROUNDOFF_LIMITED || res == NLOPT_FORCED_STOP;
  if (!ok_code) flags |= kSolverFailed;
  if (!ok_code || !st.plan.allFinite() ||
      !nmpc_feasible(pb, in_force, st.plan.data(), pb.cfg.feas_tol)) {
    if (ok_code) flags |= kInfeasibleResult;
    if (std::isfinite(ws.best_cost)) {
      st.plan = ws.best;
      f = ws.best_cost;
    } else {
      st.plan = ws.warm;  // feasible by construction
      flags |= kSolverFailed;
    }
  } else if (res == NLOPT_FORCED_STOP && std::isfinite(ws.best_cost) && ws.best_cost < f) {
    st.plan = ws.best;
    f = ws.best_cost;
  }
  return flags;
}

// A cold start (the plan a hold, after a reset or a track) may take this many times max_eval
// evaluations (within max_time as any solve). From the hold, a switch-on in stick-slip could
// stop at max_eval short of its first knot's bound, and where it stopped moved with the
// smallest change of the problem (docs/daemon.md "Real-time HIL").
constexpr int kColdEvalFactor = 2;

// A solve far from its start (cold, or at a target change) that SLSQP ends on its own
// tolerance with at least this many evaluations left runs again from where it stopped, with a
// fresh quasi-Newton Hessian. The cure's switch-on, predicting over a loop delay of 10.070 ms,
// stopped on ftol_rel after 52 evaluations at cost 788 with a first move up to 7.06 rad/s;
// over 10.088 ms it went on to 277 and the full slew down to 6.8: the cure's traces 0.35 rad/s
// apart. One restart: 0 of 100 delays from 10.000 to 10.198 ms off 6.8, against 5 without
// (ctest daemon_hil_realtime failed on it in CI, 12-25).
constexpr int kRestartMin = 10;

// At a target change the shifted plan still heads for the old target, and from it SLSQP can
// return its start: with the settle band's hinge (rho_band (|e| - 0.02 r)^2, e the whole step)
// the first solve of a 1 rad/s^2 step kept the setpoint for a period, and with rho_band 300 for
// several (docs/controllers.md "The settle band"). The plan straight at the target at full slew,
// feasible by construction, is the other start; SLSQP starts from the cheaper (two evaluations
// more, at a change only).
void choose_start(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, double target,
                  double in_force) {
  if (!st.target_changed || st.cold) return;
  ws.ramp.setConstant(target);
  project(pb, in_force, ws.ramp);
  const double j_ramp = nmpc_evaluate(pb, ws, st, target, in_force, ws.ramp.data(), nullptr);
  const double j_warm = nmpc_evaluate(pb, ws, st, target, in_force, ws.warm.data(), nullptr);
  if (j_ramp < j_warm) st.plan = ws.ramp;
}

// One SLSQP run from st.plan with at most max_eval evaluations (NLopt's work arrays from the
// arena, not the system heap).
nlopt_result optimize(NmpcWorkspace& ws, NmpcState& st, int max_eval, double& f) {
  nlopt_set_maxeval(ws.opt, max_eval);
  ArenaScope heap(ws.arena);
  return nlopt_optimize(ws.opt, st.plan.data(), &f);
}

// SLSQP stopped on its own tolerance, not on a budget or an error.
bool stalled(nlopt_result res) { return res == NLOPT_FTOL_REACHED || res == NLOPT_XTOL_REACHED; }

// SLSQP from the warm start within the time budget; the plan chosen into st.plan.
std::uint32_t solve(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, double target,
                    double in_force, int64_t t0_ns) {
  st.stats = SolveStats{};
  ws.best_cost = INFINITY;
  ws.deadline_ns = t0_ns + static_cast<int64_t>(pb.cfg.max_time * 1e9);
  if (ws.limit.deadline_ns > 0) ws.deadline_ns = std::min(ws.deadline_ns, ws.limit.deadline_ns);
  ws.ctx.state = &st;
  ws.ctx.target = target;
  ws.ctx.in_force = in_force;
  st.plan = ws.warm;
  choose_start(pb, ws, st, target, in_force);
  double f = 0;
  ws.have_last = ws.have_iterate = false;
  const int budget = st.cold ? kColdEvalFactor * pb.max_eval : pb.max_eval;
  nlopt_result res = optimize(ws, st, budget, f);
  if ((st.cold || st.target_changed) && stalled(res) && st.stats.evaluations + kRestartMin <= budget) {
    ws.have_last = ws.have_iterate = false;  // a fresh run: no iterate of the last one to compare with
    res = optimize(ws, st, budget - static_cast<int>(st.stats.evaluations), f);
  }
  st.cold = false;
  st.stats.result = static_cast<int>(res);
  const std::uint32_t flags = choose_plan(pb, ws, st, in_force, res, f);
  st.stats.cost = f;
  return flags;
}

// The first segment's value one period ahead: within the slew limit by construction.
double first_move(const NmpcProblem& pb, double in_force, double p0, std::uint32_t& flags) {
  const double a = pb.period / pb.cfg.blocks[0];
  const double u = in_force + a * (p0 - in_force);
  // NLopt's constraint tolerance (feas_tol) may leave the plan a rounding error past a limit;
  // the applied command is brought exactly within it. Anything larger cannot pass feasible()
  // above, but would be flagged, never clipped silently.
  const double lim = pb.limits.slew * pb.period;
  const double lo = std::max(0.0, in_force - lim);
  const double hi = std::min(pb.limits.omega_max, in_force + lim);
  if (u >= lo && u <= hi) return u;
  if (u < lo - pb.cfg.feas_tol || u > hi + pb.cfg.feas_tol) flags |= kInfeasibleResult;
  return std::clamp(u, lo, hi);
}

}  // namespace

NmpcState::NmpcState(const NmpcProblem& pb, const EstimatorConfig& est_cfg)
    : est(pb.model, est_cfg, pb.period), steady(pb.prediction), ticks_since_target(pb.pause_ticks) {  // no pause running
  plan.setZero(pb.moves);
  inputs.setZero(pb.history);
  delay = pb.cfg.delay;
}

void nmpc_reset(const NmpcProblem& pb, NmpcState& st, const Measurement& m,
                double setpoint_in_force, double target) {
  if (!st.started) start_estimate(pb, st, m, setpoint_in_force);
  st.started = true;
  st.plan_start = st.command = setpoint_in_force;
  st.plan.setConstant(setpoint_in_force);
  st.cold = true;
  // Switching on at the speed in force is not a target change; switching on towards another
  // speed is (the wave pause, nmpc.hpp).
  st.wave_target = target;
  const bool change = std::abs(target - setpoint_in_force) > pb.cfg.band * std::abs(target);
  st.ticks_since_target = change ? pause_after_change(pb, st) : pb.pause_ticks;
}

void nmpc_track(const NmpcProblem& pb, NmpcState& st, const Measurement& m,
                double setpoint_in_force, double t) {
  if (!st.started) {
    start_estimate(pb, st, m, setpoint_in_force);
    st.started = true;
    st.command = setpoint_in_force;
  }
  carry_over_missed(pb, st, t, st.command);
  shift_inputs(st, {st.command, setpoint_in_force});
  st.delay = loop_delay(pb, m);
  update_estimate(pb, st, m);
  note_steadiness(pb, st, setpoint_in_force);
  follow_torque(pb, st, m.torque);
  st.command = setpoint_in_force;
  st.plan.setConstant(setpoint_in_force);
  st.cold = true;
}

bool nmpc_feasible(const NmpcProblem& pb, double in_force, const double* p, double tol) {
  double prev = in_force;
  for (int j = 0; j < pb.moves; ++j) {
    if (!(p[j] >= -tol && p[j] <= pb.limits.omega_max + tol)) return false;
    if (std::abs(p[j] - prev) > pb.limits.slew * pb.cfg.blocks[static_cast<std::size_t>(j)] + tol)
      return false;
    prev = p[j];
  }
  return true;
}

namespace {

bool same_as_last(const NmpcWorkspace& ws, int moves, const double* p) {
  if (!ws.have_last) return false;
  for (int j = 0; j < moves; ++j)
    if (p[j] != ws.last_p(j)) return false;
  return true;
}

}  // namespace

// NLopt 2.7.1's SLSQP asks for the gradient at the first trial point of each line search (the
// full quasi-Newton step), in case the search accepts it. The search accepts that point only
// if the L1 merit function falls (Kraft's test h1 <= h3/10 with h3 < 0; the "more than 10
// steps" escape never applies to the first), and the merit is the cost here: the linear slew
// constraints and bounds hold at the iterate and along the step, to rounding. So a new point
// whose cost is above the iterate's is rejected and its gradient never read; in the thesis
// grid's stick-slip cure that is often so (a traced solve, 12-20: full steps at 13 600-27 300
// against iterates at 7 100-9 600). Its adjoint, about a third of an evaluation with gradient,
// is skipped. Where SLSQP asks again at a point just evaluated (the point the search
// accepted), the kernel sweeps back from its stored forward pass. The evaluation counts once
// either way, and the closed loop is the same bit for bit (docs/controllers.md, "Why the
// thesis grid's p99 is 40 evaluations").
double nmpc_objective(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, double target,
                      double in_force, const double* p, double* grad) {
  const int m = pb.moves;
  const bool again = same_as_last(ws, m, p);
  for (int j = 0; j < m; ++j) ws.last_p(j) = p[j];
  ws.have_last = true;
  double J;
  if (grad && ws.have_iterate && !again) {
    J = nmpc_evaluate(pb, ws, st, target, in_force, p, nullptr);
    // The margin keeps a cost equal to the iterate's to rounding on the side of the gradient.
    const double margin = 1e-9 * std::abs(ws.iterate_cost);
    if (std::isfinite(J) && J > ws.iterate_cost + margin) {
      for (int j = 0; j < m; ++j) grad[j] = 0;
      return J;
    }
    --st.stats.evaluations;  // the gradient of the same evaluation
    J = nmpc_evaluate(pb, ws, st, target, in_force, p, grad);
  } else {
    J = nmpc_evaluate(pb, ws, st, target, in_force, p, grad);
  }
  if (grad) {
    ws.iterate_cost = J;
    ws.have_iterate = true;
  }
  return J;
}

double nmpc_evaluate(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, double target,
                     double in_force, const double* p, double* grad) {
  // The time budget (max_time): the clock is read every kClockEvery evaluations, not at each.
  // Inside user-mode linux a clock read is a system call of ~43 us (no vDSO; 0.04 us on the
  // host), more than an evaluation (10-20 us); the budget then runs over by at most
  // kClockEvery - 1 evaluations.
  constexpr int kClockEvery = 4;
  if ((st.stats.evaluations + 1) % kClockEvery == 0 &&
      (runtime::now_ns() > ws.deadline_ns ||
       (ws.limit.cancel && ws.limit.cancel->load(std::memory_order_relaxed))))
    nlopt_force_stop(ws.opt);
  ShootingStart s;
  s.x0 = ws.x0 ? ws.x0 : &st.est.x();
  s.disturbance = st.est.disturbance();
  s.bias = st.est.bias();
  s.target = target;
  s.u_prev = in_force;
  s.torque_ref = st.torque_ref;
  s.wave_scale = st.ticks_since_target >= pb.pause_ticks ? 1.0 : 0.0;
  s.torque_scale = pb.cfg.torque_pause ? s.wave_scale : 1.0;
  if (pb.cfg.settle_band > 0 && st.ticks_since_target < pb.pause_ticks)
    s.band_scale = pb.cfg.settle_band / pb.cfg.band;
  const double J = ws.cost->evaluate(p, grad, s);
  ++st.stats.evaluations;
  if (std::isfinite(J) && J < ws.best_cost && nmpc_feasible(pb, in_force, p, pb.cfg.feas_tol)) {
    ws.best_cost = J;
    for (int j = 0; j < pb.moves; ++j) ws.best(j) = p[j];
  }
  return J;
}

Command nmpc_step(const NmpcProblem& pb, NmpcWorkspace& ws, NmpcState& st, const Measurement& m,
                  double target, const AppliedSetpoints& applied, double t, bool told) {
  const int64_t t0 = runtime::now_ns();
  Command c;
  const bool started = st.started;
  if (!started) nmpc_reset(pb, st, m, m.top_drive_speed, target);
  // Before the first reset nothing was applied: the start is the state's own (from the reset).
  AppliedSetpoints in = started ? applied : st.own();
  // Told what was applied (stickslipd), the setpoint in force over a gap is the one before the
  // last: on a tick whose worker was busy it sent the shifted plan's move, and over a period the
  // loop skipped it makes the previous one the current (CoreBase::read). On its own commands
  // (eval's replay), nothing was sent over the gap: the last command held, then as well.
  const bool own = !told || !started;
  if (carry_over_missed(pb, st, t, own ? st.command : in.previous) > 0 && own)
    in = {st.command, st.command};
  shift_inputs(st, in);
  st.delay = loop_delay(pb, m);
  c.flags |= update_estimate(pb, st, m);
  predict_over_delay(pb, ws, st);
  follow_torque(pb, st, m.torque);
  shift_plan(pb, st, in, ws.warm);
  note_steadiness(pb, st, in.current);
  advance_wave_pause(pb, st, target);
  set_torque_ref(pb, st, target, m.torque);
  c.flags |= solve(pb, ws, st, target, in.current, t0);
  const double u = first_move(pb, in.current, st.plan(0), c.flags);
  st.plan_start = in.current;
  st.command = u;
  c.setpoint = u;
  st.stats.flags = c.flags;
  st.stats.seconds = 1e-9 * static_cast<double>(runtime::now_ns() - t0);
  ws.limit = {};  // the job's limit was this step's only
  return c;
}

int nmpc_planned(const NmpcProblem& pb, const NmpcState& st, double* out, int n) noexcept {
  if (!st.started || n <= 0) return 0;
  out[0] = st.command;  // the command applied (brought within the limits)
  // The solve started from plan_start (the setpoint then in force); knot j ends block j.
  const auto block = [&](int j) { return pb.cfg.blocks[static_cast<std::size_t>(j)]; };
  int j = 0;
  double start = 0, from = st.plan_start;
  for (int k = 1; k < n; ++k) {
    const double tau = static_cast<double>(k + 1) * pb.period;  // out[k]: the period after k more
    while (j < pb.moves && tau > start + block(j) + 1e-12) {
      start += block(j);
      from = st.plan(j);
      ++j;
    }
    out[k] = j < pb.moves ? from + (st.plan(j) - from) * (tau - start) / block(j)
                          : st.plan(pb.moves - 1);
  }
  return n;
}

}  // namespace stickslip::control
