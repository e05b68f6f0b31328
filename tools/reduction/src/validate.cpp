#include "stickslip/reduction/validate.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "stickslip/model/reduced_dynamics.hpp"
#include "stickslip/plant/metrics.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::reduction {

Trace simulate_full(const plant::Model& m, const plant::SimOptions& o, const Case& c) {
  plant::Simulator sim(m, o);
  if (c.from_rest)
    sim.reset(std::vector<double>(static_cast<size_t>(sim.size()), 0.0), c.u0);
  else
    sim.reset_steady(c.u0);
  Trace tr;
  tr.x0.assign(sim.state(), sim.state() + sim.size());
  const double dt = o.output_step;
  const long steps = std::lround(c.duration / dt);
  auto record = [&] {
    tr.t.push_back(sim.time());
    tr.u.push_back(sim.command());
    tr.bit.push_back(sim.outputs().bit_speed);
    tr.torque.push_back(sim.outputs().surface_torque);
  };
  record();
  for (long k = 0; k < steps; ++k) {
    const double sp = (sim.time() + 0.5 * dt >= c.t_step) ? c.u1 : c.u0;
    if (sim.step(dt, sp) != plant::SimStatus::Ok) {
      tr.ok = false;
      break;
    }
    record();
  }
  return tr;
}

namespace {
struct RCtx {
  const model::ReducedModel* m;
  double u0 = 0, slope = 0, t0 = 0;
  Eigen::VectorXd x, xd, Ju;
  Eigen::MatrixXd J;
  double u(double t) const { return u0 + slope * (t - t0); }
};
int r_rhs(sunrealtype t, N_Vector y, N_Vector yd, void* ud) {
  auto* c = static_cast<RCtx*>(ud);
  const long r = c->x.size();
  std::copy(N_VGetArrayPointer(y), N_VGetArrayPointer(y) + r, c->x.data());
  model::rhs(*c->m, c->x, c->u(t), c->xd);
  if (!c->xd.allFinite()) return 1;
  std::copy(c->xd.data(), c->xd.data() + r, N_VGetArrayPointer(yd));
  return 0;
}
int r_jac(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
  auto* c = static_cast<RCtx*>(ud);
  const long r = c->x.size();
  std::copy(N_VGetArrayPointer(y), N_VGetArrayPointer(y) + r, c->x.data());
  model::jacobian(*c->m, c->x, c->u(t), c->J, c->Ju);
  for (long i = 0; i < r; ++i)
    for (long j = 0; j < r; ++j) SM_ELEMENT_D(J, i, j) = c->J(i, j);
  return 0;
}
}  // namespace

Trace simulate_reduced(const model::ReducedModel& rm, const Eigen::VectorXd& z0, const Trace& in) {
  const long r = rm.order();
  Trace tr;
  RCtx c;
  c.m = &rm;
  c.x = z0;
  c.xd = Eigen::VectorXd::Zero(r);
  c.Ju = Eigen::VectorXd::Zero(r);
  c.J = Eigen::MatrixXd::Zero(r, r);
  SUNContext sun;
  if (SUNContext_Create(nullptr, &sun) < 0) throw std::runtime_error("SUNContext_Create failed");
  N_Vector y = N_VNew_Serial(r, sun);
  std::copy(z0.data(), z0.data() + r, N_VGetArrayPointer(y));
  void* cv = CVodeCreate(CV_BDF, sun);
  SUNMatrix A = SUNDenseMatrix(r, r, sun);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, sun);
  const double t0 = in.t.empty() ? 0.0 : in.t[0];
  CVodeInit(cv, r_rhs, t0, y);
  CVodeSetUserData(cv, &c);
  CVodeSStolerances(cv, 1e-6, 1e-8);
  CVodeSetLinearSolver(cv, LS, A);
  CVodeSetJacFn(cv, r_jac);
  CVodeSetMaxNumSteps(cv, 20000);
  auto record = [&](double t, double u) {
    tr.t.push_back(t);
    tr.u.push_back(u);
    tr.bit.push_back(model::bit_speed(rm, c.x, u));
    tr.torque.push_back(model::surface_torque(rm, c.x, u));
  };
  c.x = z0;
  if (!in.t.empty()) record(in.t[0], in.u[0]);
  for (size_t k = 1; k < in.t.size(); ++k) {
    c.t0 = in.t[k - 1];
    c.u0 = in.u[k - 1];
    c.slope = (in.u[k] - in.u[k - 1]) / (in.t[k] - in.t[k - 1]);
    CVodeSetStopTime(cv, in.t[k]);
    double tret = 0;
    const int flag = CVode(cv, in.t[k], y, &tret, CV_NORMAL);
    std::copy(N_VGetArrayPointer(y), N_VGetArrayPointer(y) + r, c.x.data());
    if (flag < 0 || !c.x.allFinite()) {
      tr.ok = false;
      break;
    }
    record(in.t[k], in.u[k]);
    if (std::abs(tr.bit.back()) > 1e3) {
      tr.ok = false;
      break;
    }
  }
  CVodeFree(&cv);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&sun);
  return tr;
}

double nrmse_fit(const std::vector<double>& y, const std::vector<double>& yr) {
  const size_t n = std::min(y.size(), yr.size());
  if (n == 0) return -INFINITY;
  double mean = 0;
  for (size_t i = 0; i < n; ++i) mean += y[i];
  mean /= static_cast<double>(n);
  double e = 0, v = 0;
  for (size_t i = 0; i < n; ++i) {
    e += (y[i] - yr[i]) * (y[i] - yr[i]);
    v += (y[i] - mean) * (y[i] - mean);
  }
  if (v <= 0) return e <= 0 ? 100.0 : -INFINITY;
  return 100.0 * (1.0 - std::sqrt(e / v));
}

CaseResult compare(const Case& c, const Trace& full, const Trace& red) {
  CaseResult r;
  r.name = c.name;
  r.ok = full.ok && red.ok && red.t.size() == full.t.size();
  if (!r.ok) {
    r.fit_bit = r.fit_torque = -INFINITY;
    return r;
  }
  r.fit_bit = nrmse_fit(full.bit, red.bit);
  r.fit_torque = nrmse_fit(full.torque, red.torque);
  const size_t n = full.t.size();
  const double dt = n > 1 ? full.t[1] - full.t[0] : 0.01;
  const size_t last = std::min(n, static_cast<size_t>(std::lround(1.0 / dt)));
  double b = 0;
  for (size_t i = n - last; i < n; ++i) b += red.bit[i] - full.bit[i];
  r.bias_bit = b / static_cast<double>(last);
  const size_t h = n / 2;
  std::span<const double> fs(full.bit.data() + h, n - h), rs(red.bit.data() + h, n - h);
  r.ssi_full = plant::stick_slip_index(fs);
  r.ssi_red = plant::stick_slip_index(rs);
  r.period_full = plant::oscillation_period(fs, dt);
  r.period_red = plant::oscillation_period(rs, dt);
  r.stick_full = r.ssi_full >= 0.5;
  r.stick_red = r.ssi_red >= 0.5;
  return r;
}

}  // namespace stickslip::reduction
