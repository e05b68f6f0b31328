// The NMPC's preallocated workspace (nmpc_solve.hpp): the cost kernel, NLopt's SLSQP with its
// bounds, slew constraints and stopping rules, and the arena its per-solve mallocs come from.
#include <nlopt.h>

#include <stdexcept>

#include "stickslip/control/nmpc_solve.hpp"

namespace stickslip::control {

namespace {

double objective_cb(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  const auto* c = static_cast<const SolveContext*>(data);
  return nmpc_objective(*c->problem, *c->workspace, *c->state, c->target, c->in_force, x, grad);
}

// Constraints c(p) <= 0:  (p_j - p_{j-1}) - s T_j  and  -(p_j - p_{j-1}) - s T_j.
void slew_cb(unsigned mc, double* result, unsigned n, const double* x, double* grad, void* data) {
  (void)mc;
  const auto* d = static_cast<const SlewData*>(data);
  if (grad)
    for (unsigned i = 0; i < 2 * n * n; ++i) grad[i] = 0;
  for (unsigned j = 0; j < n; ++j) {
    const double prev = j == 0 ? *d->in_force : x[j - 1];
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

NmpcWorkspace::NmpcWorkspace(const NmpcProblem& pb)
    : cost(make_shooting_cost(pb.prediction, pb.shooting, pb.cfg.kernel)),
      arena(arena_bytes(pb.moves, 2 * pb.moves)),
      ahead(pb.prediction, 0) {
  const int m = pb.moves;
  x_ahead.setZero(pb.prediction.order());
  const auto n = static_cast<unsigned>(m);
  warm.setZero(m);
  last_p.setZero(m);
  best.setZero(m);
  ramp.setZero(m);
  lb.setZero(m);
  ub.setConstant(m, pb.limits.omega_max);
  ctx.problem = &pb;
  ctx.workspace = this;
  opt = nlopt_create(NLOPT_LD_SLSQP, n);
  if (!opt) throw std::runtime_error("nlopt_create failed");
  nlopt_set_min_objective(opt, objective_cb, &ctx);
  nlopt_set_lower_bounds(opt, lb.data());
  nlopt_set_upper_bounds(opt, ub.data());
  slew = SlewData{&pb.cfg.blocks, pb.limits.slew, &ctx.in_force};
  slew_tol.assign(static_cast<size_t>(2 * m), 1e-9);
  nlopt_add_inequality_mconstraint(opt, 2 * n, slew_cb, &slew, slew_tol.data());
  nlopt_set_maxeval(opt, pb.max_eval);
  // No nlopt_set_maxtime: NLopt would read the clock (gettimeofday) after every evaluation, a
  // system call of ~50 us inside user-mode linux (no vDSO there; 0.04 us on the host), half a
  // settled solve's time. The budget is the objective's deadline check (nmpc_evaluate).
  nlopt_set_ftol_rel(opt, pb.cfg.ftol_rel);
  nlopt_set_xtol_rel(opt, pb.cfg.xtol_rel);
  nlopt_set_stopval(opt, pb.cfg.stop_cost);
}

NmpcWorkspace::~NmpcWorkspace() {
  if (opt) nlopt_destroy(opt);
}

}  // namespace stickslip::control
