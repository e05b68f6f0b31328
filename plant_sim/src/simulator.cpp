#include "stickslip/plant/simulator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace stickslip::plant {

struct Simulator::Context {
  SUNContext sun = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr, atol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  const Model* model = nullptr;
  const Params* params = nullptr;
  // the input ramp over the current step: u(t) = u0 + slope (t - t0)
  double u0 = 0, slope = 0, t0 = 0;
  Input input(double t) const { return Input{u0 + slope * (t - t0), slope}; }
};

namespace {
using Ctx = Simulator::Context;

int f_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) {
  auto* c = static_cast<Ctx*>(ud);
  rhs(*c->model, *c->params, N_VGetArrayPointer(y), c->input(t), N_VGetArrayPointer(ydot));
  return 0;
}

int f_jac(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector,
          N_Vector) {
  auto* c = static_cast<Ctx*>(ud);
  SUNMatZero(J);
  jacobian(
      *c->model, *c->params, N_VGetArrayPointer(y), c->input(t),
      [&](int r, int col, double v) { SM_ELEMENT_B(J, r, col) += v; }, [](int, double) {});
  return 0;
}

std::atomic<long> g_warnings{0}, g_errors{0};
std::atomic<int> g_first_state{0};  // 0: none yet, 1: being written, 2: written
char g_first[256];

// CVODE's error handler, called inside step(): counts instead of printing (CV_WARNING is its one
// non-error code); the first message into a fixed buffer (no allocation, no lock).
void on_cvode_message(int code, const char* module, const char* function, char* msg, void*) {
  (code == CV_WARNING ? g_warnings : g_errors).fetch_add(1, std::memory_order_relaxed);
  int none = 0;
  if (!g_first_state.compare_exchange_strong(none, 1, std::memory_order_acq_rel)) return;
  std::snprintf(g_first, sizeof g_first, "%s %s: %s", module ? module : "CVODE", function ? function : "",
                msg ? msg : "");
  g_first_state.store(2, std::memory_order_release);
}

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE: ") + what + " failed");
}
}  // namespace

Simulator::Simulator(const Model& model, const SimOptions& opts)
    : model_(model),
      opts_(opts),
      layout_(Layout::of(model)),
      params_(model.nominal),
      ctx_(std::make_unique<Context>()) {
  const int n = layout_.size();
  Context& c = *ctx_;
  check(SUNContext_Create(nullptr, &c.sun), "SUNContext_Create");
  c.model = &model_;
  c.params = &params_;
  c.y = N_VNew_Serial(n, c.sun);
  c.atol = N_VNew_Serial(n, c.sun);
  double* a = N_VGetArrayPointer(c.atol);
  for (int i = 0; i < layout_.n; ++i) {
    a[layout_.w(i)] = opts_.atol_speed;
    a[layout_.phi(i)] = opts_.atol_twist;
  }
  if (model_.has_drive()) {
    a[layout_.w_td()] = opts_.atol_speed;
    a[layout_.xi()] = opts_.atol_twist;
  }
  N_VConst(0.0, c.y);
  c.cvode = CVodeCreate(CV_BDF, c.sun);
  if (!c.cvode) throw std::runtime_error("CVODE: CVodeCreate failed");
  check(CVodeInit(c.cvode, f_rhs, 0.0, c.y), "CVodeInit");
  check(CVodeSetUserData(c.cvode, &c), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(c.cvode, on_cvode_message, nullptr), "CVodeSetErrHandlerFn");
  check(CVodeSVtolerances(c.cvode, opts_.rtol, c.atol), "CVodeSVtolerances");
  c.A = SUNBandMatrix(n, 2, 2, c.sun);
  c.LS = SUNLinSol_Band(c.y, c.A, c.sun);
  check(CVodeSetLinearSolver(c.cvode, c.LS, c.A), "CVodeSetLinearSolver");
  check(CVodeSetJacFn(c.cvode, f_jac), "CVodeSetJacFn");
  check(CVodeSetMaxNumSteps(c.cvode, opts_.max_steps), "CVodeSetMaxNumSteps");
  reset_rest();
}

Simulator::~Simulator() {
  Context& c = *ctx_;
  if (c.cvode) CVodeFree(&c.cvode);
  if (c.LS) SUNLinSolFree(c.LS);
  if (c.A) SUNMatDestroy(c.A);
  if (c.y) N_VDestroy(c.y);
  if (c.atol) N_VDestroy(c.atol);
  if (c.sun) SUNContext_Free(&c.sun);
}

const double* Simulator::state() const { return N_VGetArrayPointer(ctx_->y); }

void Simulator::reinit() {
  Context& c = *ctx_;
  check(CVodeReInit(c.cvode, t_, c.y), "CVodeReInit");
}

void Simulator::reset(const std::vector<double>& x0, double command, double t0) {
  if (static_cast<int>(x0.size()) != layout_.size())
    throw std::invalid_argument("Simulator::reset: state has the wrong size");
  std::copy(x0.begin(), x0.end(), N_VGetArrayPointer(ctx_->y));
  t_ = t0;
  cmd_ = command;
  ctx_->u0 = command;
  ctx_->slope = 0;
  ctx_->t0 = t0;
  reinit();
  update_outputs();
}

void Simulator::reset_steady(double omega, double t0) {
  reset(steady_state(model_, params_, omega), omega, t0);
}

void Simulator::reset_rest(double t0) { reset(std::vector<double>(layout_.size(), 0.0), 0.0, t0); }

void Simulator::set_params(const Params& p) {
  params_ = p;
  reinit();
  update_outputs();
}

SimStatus Simulator::step(double dt, double setpoint) {
  if (!(dt > 0) || !std::isfinite(setpoint)) return SimStatus::BadInput;
  Context& c = *ctx_;
  const double lim = model_.drive.slew_limit * dt;
  const double target = cmd_ + std::clamp(setpoint - cmd_, -lim, lim);
  c.u0 = cmd_;
  c.t0 = t_;
  c.slope = (target - cmd_) / dt;
  const double tout = t_ + dt;
  CVodeSetStopTime(c.cvode, tout);
  double tret = t_;
  int flag = CVode(c.cvode, tout, c.y, &tret, CV_NORMAL);
  if (flag < 0) return SimStatus::SolverFailure;
  t_ = tout;
  cmd_ = target;
  update_outputs();
  return SimStatus::Ok;
}

void Simulator::update_outputs() {
  out_ = plant::outputs(model_, params_, state(), ctx_->input(t_));
}

long Simulator::internal_steps() const {
  long n = 0;
  CVodeGetNumSteps(ctx_->cvode, &n);
  return n;
}

IntegratorMessages integrator_messages() {
  IntegratorMessages m;
  m.warnings = g_warnings.load(std::memory_order_relaxed);
  m.errors = g_errors.load(std::memory_order_relaxed);
  if (g_first_state.load(std::memory_order_acquire) == 2) m.first = g_first;
  return m;
}

std::string integrator_note() {
  const IntegratorMessages m = integrator_messages();
  if (m.warnings == 0 && m.errors == 0) return "";
  std::string s = "the plant's integrator (CVODE) reported " + std::to_string(m.warnings) + " warning" +
                  (m.warnings == 1 ? "" : "s") + " and " + std::to_string(m.errors) + " error" +
                  (m.errors == 1 ? "" : "s") + " (the first: \"" + m.first + "\")";
  if (m.warnings) s += "; at a warning it shortened its step and went on, within its tolerances";
  if (m.errors) s += "; at an error that simulation step failed, and the run it belonged to said so";
  return s;
}

}  // namespace stickslip::plant
