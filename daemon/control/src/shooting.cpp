// Single-shooting cost with its exact gradient by the adjoint, templated on sizes (shooting.hpp).
//
// The reduced model is linear in its state but for the friction torques, which depend on one
// scalar speed per channel. So one classic RK4 step is an affine map of the state, the input at
// the three stage times and the 4 torques per channel at the stages:
//   x+  = Phi x + MT T + NU u + c1 + cd d,
//   v_i = Vx_i x + VT_i T_{<i} + Vu_i u + v1_i + vd_i d      (speed at stage i, T_{<i} before it)
// with T_i = law(v_i). The matrices come from running the RK4 stage formulas once on the affine
// parts (SegmentMap::build); a step then costs two small products and a scalar chain of four
// friction laws, instead of four A-products of the state and its sensitivities each, with the
// friction laws between them. In exact arithmetic it is the same RK4 step (the tests check the
// cost against a stage-by-stage RK4). The gradient is the adjoint of the same map, swept from
// the horizon's end back (backward()); the forward pass keeps the friction slopes and the
// cost's direct derivatives at each step, in buffers sized by the constructor, so a gradient
// asked for at the point just evaluated (SLSQP does so after each line search) is the backward
// sweep alone.
#include "stickslip/control/shooting.hpp"

#include "shooting_kernel.hpp"

#include <array>
#include <cmath>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "stickslip/common/error.hpp"
#include "stickslip/control/predictor.hpp"

namespace stickslip::control {

namespace shooting_detail {

// The forcing of stage i on the affine columns: everything of f but A x (the input at the
// stage's time, f0, the disturbance and the stage's own friction torques); and the stage's
// friction speeds from its state Y into V.
Eigen::MatrixXd stage_forcing(const model::ReducedModel& m, const Eigen::VectorXd& ed, int i,
                              const Eigen::MatrixXd& Y, Eigen::MatrixXd& V) {
  const int r = m.order(), nc = static_cast<int>(m.channels.size()), nt = kStages * nc;
  const int cu = r + nt, c1 = cu + 3, cd = c1 + 1;
  const int q = kStageInput[static_cast<std::size_t>(i)];
  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(r, Y.cols());
  n.col(cu + q) += m.B;
  n.col(c1) += m.f0;
  n.col(cd) += ed;
  for (int c = 0; c < nc; ++c) {
    const auto& ch = m.channels[static_cast<std::size_t>(c)];
    V.row(i * nc + c) = ch.cy * Y;
    V(i * nc + c, cu + q) += ch.du;
    V(i * nc + c, c1) += ch.dy;
    n.col(r + i * nc + c) += ch.E;
  }
  return n;
}

// phi_0..phi_3 of Z (phi_0 = e^Z, phi_k(z) = (phi_{k-1}(z) - 1/(k-1)!) / z): the top block
// row of the exponential of [[Z, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]
// (Sidje 1998, Theorem 1), by Eigen's Pade scaling and squaring.
std::array<Eigen::MatrixXd, 4> phi_functions(const Eigen::MatrixXd& Z) {
  const Eigen::Index r = Z.rows();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(4 * r, 4 * r);
  G.topLeftCorner(r, r) = Z;
  for (Eigen::Index k = 0; k < 3; ++k) G.block(k * r, (k + 1) * r, r, r).setIdentity();
  const Eigen::MatrixXd X = G.exp();
  return {X.block(0, 0, r, r), X.block(0, r, r, r), X.block(0, 2 * r, r, r),
          X.block(0, 3 * r, r, r)};
}

// Build the affine map of one step of size h: the integrator's stage formulas run on affine
// expressions, columns [x (r) | T (nt) | u_0 u_1 u_2 | 1 | d].
//  kRk4: classic RK4 (kRosenbrock uses only the stage speeds' map and W below).
//  kExpRk4: Cox & Matthews' ETDRK4 (2002), with N_i the stage forcing (stage_forcing()):
//    a = e^{hA/2} x + h/2 phi1(hA/2) N_1,      b = e^{hA/2} x + h/2 phi1(hA/2) N_a,
//    c = e^{hA/2} a + h/2 phi1(hA/2) (2 N_b - N_1),
//    x+ = e^{hA} x + h [(phi1 - 3 phi2 + 4 phi3) N_1 + 2 (phi2 - 2 phi3)(N_a + N_b)
//                       + (4 phi3 - phi2) N_c]           (phi_k at hA)
//  the same four stages at t, t + h/2, t + h/2, t + h as RK4, so the same map and kernel;
//  the linear part is exact, so a fast stable mode of A does not bound h.
StepMap step_map(const model::ReducedModel& m, double h, Integrator integ) {
  const int r = m.order(), nc = static_cast<int>(m.channels.size()), nt = kStages * nc;
  const int cu = r + nt, c1 = cu + 3, cd = c1 + 1, K = cd + 1;
  const Eigen::VectorXd ed = disturbance_direction(m);
  Eigen::MatrixXd X0 = Eigen::MatrixXd::Zero(r, K);
  X0.leftCols(r).setIdentity();
  Eigen::MatrixXd V(nt, K), Xn;
  if (integ == Integrator::kExpRk4) {
    const auto ph = phi_functions(h * m.A), half = phi_functions(0.5 * h * m.A);
    const Eigen::MatrixXd& E2 = half[0];
    const Eigen::MatrixXd Q = (0.5 * h) * half[1];
    const Eigen::MatrixXd N1 = stage_forcing(m, ed, 0, X0, V);
    const Eigen::MatrixXd Ya = E2 * X0 + Q * N1;
    const Eigen::MatrixXd Na = stage_forcing(m, ed, 1, Ya, V);
    const Eigen::MatrixXd Yb = E2 * X0 + Q * Na;
    const Eigen::MatrixXd Nb = stage_forcing(m, ed, 2, Yb, V);
    const Eigen::MatrixXd Yc = E2 * Ya + Q * (2.0 * Nb - N1);
    const Eigen::MatrixXd Nc = stage_forcing(m, ed, 3, Yc, V);
    Xn = ph[0] * X0 + h * ((ph[1] - 3.0 * ph[2] + 4.0 * ph[3]) * N1 +
                           (2.0 * (ph[2] - 2.0 * ph[3])) * (Na + Nb) +
                           (4.0 * ph[3] - ph[2]) * Nc);
  } else {
    Eigen::MatrixXd Y = X0, sum = Eigen::MatrixXd::Zero(r, K);
    const double a[kStages] = {0.5, 0.5, 1.0, 0.0}, w[kStages] = {1, 2, 2, 1};
    for (int i = 0; i < kStages; ++i) {
      Eigen::MatrixXd kst = m.A * Y;
      kst += stage_forcing(m, ed, i, Y, V);  // one term per column: as A Y + B u + ... before
      sum += w[i] * kst;
      Y = X0 + (a[i] * h) * kst;
    }
    Xn = X0 + (h / 6.0) * sum;
  }
  StepMap s;
  s.Phi = Xn.leftCols(r);
  s.MT = Xn.middleCols(r, nt);
  s.NU = Xn.middleCols(cu, 3);
  s.c1 = Xn.col(c1);
  s.cd = Xn.col(cd);
  s.Vx = V.leftCols(r);
  s.VT = V.middleCols(r, nt);
  s.Vu = V.middleCols(cu, 3);
  s.v1 = V.col(c1);
  s.vd = V.col(cd);
  const Eigen::MatrixXd W =
      (Eigen::MatrixXd::Identity(r, r) - (0.5 * h) * m.A).partialPivLu().inverse();
  s.WA = W * m.A;
  s.WB = W * m.B;
  s.w0 = W * m.f0;
  s.wd = W * ed;
  if (nc >= 1) {
    s.wa = W * m.channels[0].E;
    s.kappa = m.channels[0].cy.dot(s.wa);
  } else {
    s.wa.setZero(r);
  }
  return s;
}

}  // namespace shooting_detail

using namespace shooting_detail;

std::unique_ptr<ShootingCost> make_shooting_cost(const model::ReducedModel& m,
                                                 const ShootingProblem& pb, KernelChoice choice) {
  const std::size_t moves = pb.blocks.size();
  if (moves < 1) throw InputError("nmpc.blocks", "needs at least one move");
  if (pb.steps.size() != pb.h.size() || pb.steps.size() < moves || pb.steps.size() > moves + 1)
    throw InputError("nmpc", "shooting problem: one RK4 step count and size per segment");
  if (m.order() < 1) throw InputError("nmpc", "the reduced model has no state");
  if (choice == KernelChoice::kAuto) {
    std::unique_ptr<ShootingCost> k;
#if STICKSLIP_SHOOTING_FIXED_KERNELS
    switch (m.order()) {  // every order commissioning picks by default (2..8)
      case 2: k = by_channels<2>(m, pb); break;
      case 3: k = by_channels<3>(m, pb); break;
      case 4: k = by_channels<4>(m, pb); break;
      case 5: k = by_channels<5>(m, pb); break;
      case 6: k = by_channels<6>(m, pb); break;
      case 7: k = by_channels<7>(m, pb); break;
      case 8: k = by_channels<8>(m, pb); break;
      default: break;
    }
#endif
    if (k) return k;
  }
  return std::make_unique<Kernel<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>>(m, pb);
}

}  // namespace stickslip::control
