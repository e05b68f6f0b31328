// Old vs new shooting kernel, bitwise and timed, in one process (h1, not in the repo).
#include <time.h>
#include <cstdio>
#include <cstring>
#include <cstdint>
#include <cmath>
#include <filesystem>
#include <vector>
#include <algorithm>
#define STICKSLIP_SHOOTING_FIXED_KERNELS 0
#include "old_kernel.hpp"
#include "shooting_kernel.hpp"
#ifdef EXP
#include "exp_kernel.hpp"
namespace stickslip::control::shooting_exp { StepMap step_map(const model::ReducedModel& m, double h, Integrator integ) { const auto d = shooting_detail::step_map(m, h, integ); StepMap s; s.Phi = d.Phi; s.MT = d.MT; s.NU = d.NU; s.Vx = d.Vx; s.VT = d.VT; s.Vu = d.Vu; s.WA = d.WA; s.c1 = d.c1; s.cd = d.cd; s.v1 = d.v1; s.vd = d.vd; s.WB = d.WB; s.w0 = d.w0; s.wa = d.wa; s.wd = d.wd; s.kappa = d.kappa; return s; } }
#define NEWNS shooting_exp
#else
#define NEWNS shooting_detail
#endif
#include "stickslip/control/factory.hpp"
#include "stickslip/control/nmpc_problem.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/common/config_reader.hpp"
using namespace stickslip;
namespace stickslip::control::shooting_old {
StepMap step_map(const model::ReducedModel& m, double h, Integrator integ) {
  const auto d = shooting_detail::step_map(m, h, integ);
  StepMap s; s.Phi = d.Phi; s.MT = d.MT; s.NU = d.NU; s.Vx = d.Vx; s.VT = d.VT; s.Vu = d.Vu; s.WA = d.WA;
  s.c1 = d.c1; s.cd = d.cd; s.v1 = d.v1; s.vd = d.vd; s.WB = d.WB; s.w0 = d.w0; s.wa = d.wa; s.wd = d.wd; s.kappa = d.kappa; return s; }
}
static double cpu() { timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
template <int R>
int run(const model::ReducedModel& red, const control::ShootingProblem& sp) {
  control::shooting_old::Kernel<R, 3, 1> ko(red, sp);
  control::NEWNS::Kernel<R, 3, 1> kn(red, sp);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(R);
  control::ShootingStart st; st.x0 = &x0; st.target = 7; st.u_prev = 7; st.torque_ref = 5000; st.disturbance = 0; st.bias = 0;
  uint32_t rng = 12345; auto rnd = [&] { rng = rng * 1664525u + 1013904223u; return (rng >> 8) / 16777216.0; };
  long diff = 0, n = 0; double maxrel = 0;
  double p[3], go[3], gn[3];
  for (int k = 0; k < 3000; ++k) {
    for (int j = 0; j < R; ++j) x0(j) = (rnd() - 0.5) * (k % 3 == 0 ? 0.0 : k % 3 == 1 ? 1.0 : 20.0);
    st.target = 3 + 12 * rnd(); st.u_prev = st.target + 4 * (rnd() - 0.5);
    st.wave_scale = k % 4 == 0 ? 0.0 : 1.0; st.disturbance = 50 * (rnd() - 0.5); st.bias = 0.2 * (rnd() - 0.5);
    for (int j = 0; j < 3; ++j) p[j] = std::clamp(st.target + 10.0 * (rnd() - 0.5), 0.0, 20.0);
    const int mode = k % 3;  // 0: grad; 1: no grad then grad (repeat); 2: no grad
    double Jo, Jn;
    if (mode == 1) { Jo = ko.evaluate(p, nullptr, st); Jn = kn.evaluate(p, nullptr, st); ++n; diff += std::memcmp(&Jo, &Jn, 8) != 0; }
    Jo = ko.evaluate(p, mode == 2 ? nullptr : go, st); Jn = kn.evaluate(p, mode == 2 ? nullptr : gn, st);
    ++n; if (std::memcmp(&Jo, &Jn, 8) != 0) { ++diff; maxrel = std::max(maxrel, std::abs(Jo - Jn) / std::abs(Jo)); }
    if (mode != 2) for (int j = 0; j < 3; ++j) { ++n; if (std::memcmp(&go[j], &gn[j], 8) != 0) { ++diff; maxrel = std::max(maxrel, std::abs(go[j] - gn[j]) / (std::abs(go[j]) + 1e-300)); } }
  }
  std::printf("order %d: %ld of %ld values differ bitwise (max rel %.3g)\n", R, diff, n, maxrel);
  for (int j = 0; j < R; ++j) x0(j) = 0; st.target = 7; st.u_prev = 7; st.wave_scale = 1;
  double p0[3] = {7, 7, 7}, p1[3] = {7.5, 7.5, 7.5};
  double bo[2] = {1e9, 1e9}, bn[2] = {1e9, 1e9}, sink = 0;
  for (int b = 0; b < 80; ++b) {
    for (int g = 0; g < 2; ++g) {
      double* gg = g ? go : nullptr;
      double t0 = cpu();
      for (int i = 0; i < 40; ++i) { sink += ko.evaluate(p0, gg, st); sink += ko.evaluate(p1, gg, st); }
      double t1 = cpu();
      for (int i = 0; i < 40; ++i) { sink += kn.evaluate(p0, gg, st); sink += kn.evaluate(p1, gg, st); }
      double t2 = cpu();
      bo[g] = std::min(bo[g], (t1 - t0) / 80); bn[g] = std::min(bn[g], (t2 - t1) / 80);
    }
  }
  std::printf("order %d  fwd old %.2f new %.2f us (%.2fx)  fwd+grad old %.2f new %.2f us (%.2fx)  [%g]\n", R, 1e6 * bo[0], 1e6 * bn[0], bo[0] / bn[0], 1e6 * bo[1], 1e6 * bn[1], bo[1] / bn[1], sink > 0 ? 1.0 : 0.0);
  return 0;
}
int main(int argc, char** argv) {
  const ConfigDoc doc = ConfigDoc::load(argv[1]);
  const plant::Model pm = plant::load_model(doc.root());
  std::filesystem::path ap = argv[2]; if (std::filesystem::is_directory(ap)) ap /= model::kArtifactFileName;
  const model::Artifact art = model::load_artifact(ap, model::config_hash(pm));
  control::ControllerSettings cs = control::load_controller_settings(std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml");
  cs.nmpc.blocks.assign(3, 1.5);
  control::Limits l; l.slew = 10; l.omega_max = cs.omega_max; l.torque_max = cs.torque_max;
  control::NmpcProblem pb(art.nonlinear, cs.nmpc, cs.period, l);
  switch (art.nonlinear.order()) {
    case ONLY_R: return run<ONLY_R>(art.nonlinear, pb.shooting);
  }
  return 1;
}
