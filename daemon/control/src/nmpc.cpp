// NMPC: single shooting, move blocking with first-order hold, NLopt LD_SLSQP (nmpc.hpp).
#include "stickslip/control/nmpc.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stickslip/common/error.hpp"
#include "stickslip/model/reduced_dynamics.hpp"

namespace stickslip::control {

namespace {

double objective_cb(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  return static_cast<Nmpc*>(data)->evaluate(x, grad);
}

struct SlewData {
  const std::vector<double>* blocks;
  double slew;
  const double* u_prev;
};

// Constraints c(p) <= 0:  (p_j - p_{j-1}) - s T_j  and  -(p_j - p_{j-1}) - s T_j.
void slew_cb(unsigned mc, double* result, unsigned n, const double* x, double* grad, void* data) {
  (void)mc;
  const auto* d = static_cast<const SlewData*>(data);
  if (grad)
    for (unsigned i = 0; i < 2 * n * n; ++i) grad[i] = 0;
  for (unsigned j = 0; j < n; ++j) {
    const double prev = j == 0 ? *d->u_prev : x[j - 1];
    const double lim = d->slew * (*d->blocks)[j];
    result[2 * j] = (x[j] - prev) - lim;
    result[2 * j + 1] = -(x[j] - prev) - lim;
    if (grad) {
      grad[(2 * j) * n + j] = 1;
      grad[(2 * j + 1) * n + j] = -1;
      if (j > 0) {
        grad[(2 * j) * n + j - 1] = -1;
        grad[(2 * j + 1) * n + j - 1] = 1;
      }
    }
  }
}

// Bytes for the solve arena: NLopt 2.7.1's SLSQP workspace for n variables and m inequality
// constraints (its len_w and len_jw, in doubles and ints), twice over, plus 16 KiB for the
// handful of small buffers nlopt_optimize allocates beside it. The tests check the high-water
// mark against this for 1 to 30 moves with no fallback to the system heap.
std::size_t arena_bytes(int n, int m) {
  const std::size_t n1 = static_cast<std::size_t>(n) + 1, mm = static_cast<std::size_t>(m);
  const std::size_t mineq = mm + 2 * n1;
  const std::size_t w = (3 * n1 + mm) * (n1 + 1) + (n1 + 1) * (mineq + 2) + 2 * mineq +
                        (n1 + mineq) * n1 + n1 * (n1 + 1) / 2 + 2 * mm + 10 * n1 + mm * n1 + 64;
  return 2 * (w * sizeof(double) + mineq * sizeof(int)) + 16384;
}

}  // namespace

struct NmpcSlew {
  SlewData data;
  std::vector<double> tol;
};

model::ReducedModel as_reduced(const model::LinearReducedModel& lin) {
  if (lin.order() == 0 || lin.C.rows() != 2)
    throw InputError("linear model", "needs y = [bit speed; surface torque]");
  if (std::abs(lin.D(0, 0)) > 1e-12)
    throw InputError("linear model", "bit speed with direct feed-through is not supported");
  model::ReducedModel m;
  m.A = lin.A;
  m.B = lin.B.col(0);
  m.f0 = -lin.B.col(0) * lin.u_op;
  m.c_bit = lin.C.row(0);
  m.d_bit = lin.y_op(0);
  m.c_torque = lin.C.row(1);
  m.e_torque = lin.D(1, 0);
  m.d_torque = lin.y_op(1) - lin.D(1, 0) * lin.u_op;
  m.x_op = Eigen::VectorXd::Zero(lin.order());
  m.u_op = lin.u_op;
  return m;
}

Nmpc::Nmpc(model::ReducedModel model, const EstimatorConfig& est, const NmpcConfig& cfg,
           double period, const Limits& limits, std::string_view label)
    : Controller(period, limits),
      model_(std::move(model)),
      cfg_(cfg),
      label_(label),
      est_(model_, est, period),
      m_(static_cast<int>(cfg.blocks.size())) {
  if (m_ < 1) throw InputError("nmpc.blocks", "needs at least one move");
  if (cfg.blocks[0] < period * (1 - 1e-9))
    throw InputError("nmpc.blocks", "the first block must be at least one control period");
  const double h_bound = std::min(cfg.h_max, 1.0 / std::max(1e-9, spectral_radius(model_)));
  ShootingProblem pb;
  pb.blocks = cfg.blocks;
  pb.integrator = cfg.integrator;
  pb.q = cfg.q;
  pb.r_du = cfg.r_du;
  pb.band = cfg.band;
  pb.rho_band = cfg.rho_band;
  pb.rho_torque = cfg.rho_torque;
  pb.q_torque = cfg.q_torque;
  pb.q_wave = cfg.q_wave;
  pb.z_wave = cfg.z_wave;
  pb.torque_max = limits.torque_max;
  auto add_segment = [&](double len) {
    const int k = std::max(1, static_cast<int>(std::ceil(len / h_bound - 1e-9)));
    pb.steps.push_back(k);
    pb.h.push_back(len / k);
    pb.horizon += len;
  };
  for (double b : cfg.blocks) {
    if (!(b > 0)) throw InputError("nmpc.blocks", "block lengths must be > 0");
    add_segment(b);
  }
  if (cfg.hold > 0) add_segment(cfg.hold);
  horizon_ = pb.horizon;
  pause_ticks_ = static_cast<long>(std::ceil(cfg.wave_pause / period - 1e-9));
  steady_need_ = static_cast<long>(std::ceil(cfg.wave_steady / period - 1e-9));
  ticks_since_target_ = pause_ticks_;  // no pause running
  cost_ = make_shooting_cost(model_, pb, cfg.kernel);
  plan_.setZero(m_);
  warm_.setZero(m_);
  best_.setZero(m_);
  lb_.setZero(m_);
  ub_.setConstant(m_, limits.omega_max);

  opt_ = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(m_));
  if (!opt_) throw std::runtime_error("nlopt_create failed");
  nlopt_set_min_objective(opt_, objective_cb, this);
  nlopt_set_lower_bounds(opt_, lb_.data());
  nlopt_set_upper_bounds(opt_, ub_.data());
  slew_ = std::make_unique<NmpcSlew>();
  slew_->data = SlewData{&cfg_.blocks, limits.slew, &u_prev_};
  slew_->tol.assign(static_cast<size_t>(2 * m_), 1e-9);
  nlopt_add_inequality_mconstraint(opt_, static_cast<unsigned>(2 * m_), slew_cb, &slew_->data,
                                   slew_->tol.data());
  nlopt_set_maxeval(opt_, cfg.max_eval);
  nlopt_set_maxtime(opt_, cfg.max_time);
  nlopt_set_ftol_rel(opt_, cfg.ftol_rel);
  nlopt_set_xtol_rel(opt_, cfg.xtol_rel);
  nlopt_set_stopval(opt_, cfg.stop_cost);
  arena_ = std::make_unique<SolveArena>(arena_bytes(m_, 2 * m_));
}

Nmpc::~Nmpc() {
  if (opt_) nlopt_destroy(opt_);
}

BitEstimate Nmpc::bit_estimate() const {
  return {est_.bit_speed(), est_.bit_speed_variance()};
}

void Nmpc::reset(const Measurement& m, double setpoint_in_force, double target) {
  target_ = target;
  if (!started_) {
    est_.reset(setpoint_in_force, m.torque);
    torque_mean_ = m.torque;
    steady_ticks_ = steady_need_;  // the estimator starts at rest at that speed
  }
  started_ = true;
  u_prev_ = u_prev_prev_ = setpoint_in_force;
  plan_.setConstant(setpoint_in_force);
  // Switching on at the speed in force is not a target change; switching on towards another
  // speed is (the wave pause, nmpc.hpp).
  wave_target_ = target;
  const bool change = std::abs(target - setpoint_in_force) > cfg_.band * std::abs(target);
  ticks_since_target_ = change ? pause_after_change() : pause_ticks_;
}

void Nmpc::note_steadiness(double setpoint_in_force) {
  const bool in_band =
      std::abs(est_.bit_speed() - setpoint_in_force) <= cfg_.band * std::abs(setpoint_in_force);
  steady_ticks_ = in_band ? std::min(steady_ticks_ + 1, steady_need_) : 0;
}

void Nmpc::track(const Measurement& m, double setpoint_in_force, double) {
  if (!started_) {
    est_.reset(setpoint_in_force, m.torque);
    torque_mean_ = m.torque;
    started_ = true;
    u_prev_ = setpoint_in_force;
    steady_ticks_ = steady_need_;
  }
  est_.update(u_prev_, setpoint_in_force, m);
  note_steadiness(setpoint_in_force);
  torque_mean_ += period_ / (cfg_.tau_torque + period_) * (m.torque - torque_mean_);
  u_prev_ = setpoint_in_force;
  plan_.setConstant(setpoint_in_force);
}

bool Nmpc::feasible(const double* p, double tol) const {
  double prev = u_prev_;
  for (int j = 0; j < m_; ++j) {
    if (!(p[j] >= -tol && p[j] <= limits_.omega_max + tol)) return false;
    if (std::abs(p[j] - prev) > limits_.slew * cfg_.blocks[j] + tol) return false;
    prev = p[j];
  }
  return true;
}

void Nmpc::project(Eigen::VectorXd& p) const {
  double prev = u_prev_;
  for (int j = 0; j < m_; ++j) {
    const double d = limits_.slew * cfg_.blocks[j];
    p(j) = std::clamp(p(j), prev - d, prev + d);
    p(j) = std::clamp(p(j), 0.0, limits_.omega_max);
    prev = p(j);
  }
}

// Shift the previous plan by one period: the new knots are the old piecewise-linear input at
// (knot time + period); held past the end.
void Nmpc::shift_plan() {
  const double dt = period_;
  double tk = 0;
  for (int j = 0; j < m_; ++j) {
    tk += cfg_.blocks[j];
    const double t = tk + dt;
    // Locate t in the old plan (knots at cumulative block ends, value u_prev_prev at 0).
    double t0 = 0, v0 = u_prev_prev_, val = plan_(m_ - 1);
    for (int i = 0; i < m_; ++i) {
      const double t1 = t0 + cfg_.blocks[i];
      if (t <= t1) {
        val = v0 + (plan_(i) - v0) * (t - t0) / (t1 - t0);
        break;
      }
      t0 = t1;
      v0 = plan_(i);
    }
    warm_(j) = val;
  }
  project(warm_);
}

double Nmpc::evaluate(const double* p, double* grad) {
  if (std::chrono::steady_clock::now() > deadline_) nlopt_force_stop(opt_);
  ShootingStart st;
  st.x0 = &est_.x();
  st.disturbance = est_.disturbance();
  st.bias = est_.bias();
  st.target = target_;
  st.u_prev = u_prev_;
  st.torque_ref = torque_mean_;
  st.wave_scale = ticks_since_target_ >= pause_ticks_ ? 1.0 : 0.0;
  const double J = cost_->evaluate(p, grad, st);
  ++stats_.evaluations;
  if (std::isfinite(J) && J < best_cost_ && feasible(p, cfg_.feas_tol)) {
    best_cost_ = J;
    for (int j = 0; j < m_; ++j) best_(j) = p[j];
  }
  return J;
}

Command Nmpc::step(const Measurement& meas, double) {
  const auto t0 = std::chrono::steady_clock::now();
  Command c;
  if (!started_) reset(meas, meas.top_drive_speed, target_);
  c.flags |= est_.update(u_prev_prev_, u_prev_, meas);
  torque_mean_ += period_ / (cfg_.tau_torque + period_) * (meas.torque - torque_mean_);
  // u_prev_prev_ now becomes the start of the old plan's line for the shift.
  shift_plan();
  note_steadiness(u_prev_);
  if (target_ != wave_target_) wave_target_ = target_, ticks_since_target_ = pause_after_change();
  if (ticks_since_target_ < pause_ticks_) ++ticks_since_target_;
  stats_ = SolveStats{};
  best_cost_ = INFINITY;
  deadline_ = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(cfg_.max_time));
  plan_ = warm_;
  double f = 0;
  nlopt_result res;
  {
    ArenaScope heap(*arena_);  // NLopt's work arrays come from the arena, not the system heap
    res = nlopt_optimize(opt_, plan_.data(), &f);
  }
  stats_.result = static_cast<int>(res);
  if (res == NLOPT_MAXEVAL_REACHED || res == NLOPT_MAXTIME_REACHED) c.flags |= kSolverNotConverged;
  if (res == NLOPT_MAXTIME_REACHED || res == NLOPT_FORCED_STOP) c.flags |= kTimeBudget;
  const bool ok_code = res > 0 || res == NLOPT_ROUNDOFF_LIMITED || res == NLOPT_FORCED_STOP;
  if (!ok_code) c.flags |= kSolverFailed;
  if (!ok_code || !plan_.allFinite() || !feasible(plan_.data(), cfg_.feas_tol)) {
    if (ok_code) c.flags |= kInfeasibleResult;
    if (std::isfinite(best_cost_)) {
      plan_ = best_;
      f = best_cost_;
    } else {
      plan_ = warm_;  // feasible by construction
      c.flags |= kSolverFailed;
    }
  } else if (res == NLOPT_FORCED_STOP && std::isfinite(best_cost_) && best_cost_ < f) {
    plan_ = best_;
    f = best_cost_;
  }
  stats_.cost = f;
  // The first segment's value one period ahead: within the slew limit by construction.
  const double a = period_ / cfg_.blocks[0];
  double u = u_prev_ + a * (plan_(0) - u_prev_);
  // NLopt's constraint tolerance (feas_tol) may leave the plan a rounding error past a limit;
  // the applied command is brought exactly within it. Anything larger cannot pass feasible()
  // above, but would be flagged, never clipped silently.
  const double lim = limits_.slew * period_;
  const double lo = std::max(0.0, u_prev_ - lim), hi = std::min(limits_.omega_max, u_prev_ + lim);
  if (u < lo || u > hi) {
    if (u < lo - cfg_.feas_tol || u > hi + cfg_.feas_tol) c.flags |= kInfeasibleResult;
    u = std::clamp(u, lo, hi);
  }
  u_prev_prev_ = u_prev_;
  u_prev_ = u;
  c.setpoint = u;
  stats_.flags = c.flags;
  stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

int Nmpc::planned(double* out, int n) const noexcept {
  if (!started_ || n <= 0) return 0;
  out[0] = u_prev_;  // the command applied (brought within the limits)
  // The solve started from u_prev_prev_ (the setpoint then in force); knot j ends block j.
  int j = 0;
  double start = 0, from = u_prev_prev_;
  for (int k = 1; k < n; ++k) {
    const double tau = static_cast<double>(k + 1) * period_;  // out[k]: the period after k more
    while (j < m_ && tau > start + cfg_.blocks[static_cast<std::size_t>(j)] + 1e-12) {
      start += cfg_.blocks[static_cast<std::size_t>(j)];
      from = plan_(j);
      ++j;
    }
    out[k] = j < m_ ? from + (plan_(j) - from) * (tau - start) / cfg_.blocks[static_cast<std::size_t>(j)]
                    : plan_(m_ - 1);
  }
  return n;
}

}  // namespace stickslip::control
