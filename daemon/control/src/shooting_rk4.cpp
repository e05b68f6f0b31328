// The shooting kernel with classic RK4 steps (shooting.hpp, Integrator::kRk4).
//
// The reduced model is linear in its state but for the friction torques, which depend on one
// scalar speed per channel. So one classic RK4 step is an affine map of the state, the input at
// the three stage times and the 4 torques per channel at the stages:
//   x+  = Phi x + MT T + NU u + c1 + cd d,
//   v_i = Vx_i x + VT_i T_{<i} + Vu_i u + v1_i + vd_i d      (speed at stage i, T_{<i} before it)
// with T_i = law(v_i). The matrices come from running the RK4 stage formulas once on the affine
// parts (build_rk4_map); a step then costs two small products and a scalar chain of four
// friction laws, instead of four A-products of the state and its sensitivities each, with the
// friction laws between them. In exact arithmetic it is the same RK4 step (the tests check the
// cost against a stage-by-stage RK4). The gradient is the adjoint of the same map, swept from
// the horizon's end back (adjoint()); the forward pass keeps the friction slopes at each step.
#include "shooting_kernel.hpp"

namespace stickslip::control::shooting_detail {

namespace {

// One RK4 step of size h as an affine map (see the top of the file). Speeds and torques are
// indexed stage-major, idx = i * nch + c, so what stage i may depend on is idx < i * nch.
template <int R, int NT>
struct Rk4Map {
  Eigen::Matrix<double, R, R> Phi;
  Eigen::Matrix<double, R, NT> MT;
  Eigen::Matrix<double, R, 3> NU;
  Eigen::Matrix<double, R, 1> c1, cd;
  Eigen::Matrix<double, NT, R> Vx;
  Eigen::Matrix<double, NT, NT> VT;  // strictly lower by stage
  Eigen::Matrix<double, NT, 3> Vu;
  Eigen::Matrix<double, NT, 1> v1, vd;
};

// Build the affine map of one RK4 step of size h: the stage formulas run on affine
// expressions, columns [x (r) | T (nt) | u_0 u_1 u_2 | 1 | d].
template <int R, int NT>
Rk4Map<R, NT> build_rk4_map(const model::ReducedModel& m, double h) {
  const int r = m.order(), nc = static_cast<int>(m.channels.size()), nt = kStages * nc;
  const int cu = r + nt, c1 = cu + 3, cd = c1 + 1, K = cd + 1;
  const Eigen::VectorXd ed = disturbance_direction(m);
  Eigen::MatrixXd X0 = Eigen::MatrixXd::Zero(r, K);
  X0.leftCols(r).setIdentity();
  Eigen::MatrixXd Y = X0, sum = Eigen::MatrixXd::Zero(r, K), V(nt, K);
  const double a[kStages] = {0.5, 0.5, 1.0, 0.0}, w[kStages] = {1, 2, 2, 1};
  for (int i = 0; i < kStages; ++i) {
    const int q = kStageInput[static_cast<std::size_t>(i)];
    Eigen::MatrixXd kst = m.A * Y;
    kst.col(cu + q) += m.B;
    kst.col(c1) += m.f0;
    kst.col(cd) += ed;
    for (int c = 0; c < nc; ++c) {
      const auto& ch = m.channels[static_cast<std::size_t>(c)];
      V.row(i * nc + c) = ch.cy * Y;
      V(i * nc + c, cu + q) += ch.du;
      V(i * nc + c, c1) += ch.dy;
      kst.col(r + i * nc + c) += ch.E;
    }
    sum += w[i] * kst;
    Y = X0 + (a[i] * h) * kst;
  }
  const Eigen::MatrixXd Xn = X0 + (h / 6.0) * sum;
  Rk4Map<R, NT> s;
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
  return s;
}

template <int R, int M, int C>
class Rk4Kernel final : public KernelBase<Rk4Kernel<R, M, C>, R, M, C> {
  using Base = KernelBase<Rk4Kernel<R, M, C>, R, M, C>;
  friend Base;
  static constexpr int NT = C == Eigen::Dynamic ? Eigen::Dynamic : kStages * C;
  using VecT = Eigen::Matrix<double, NT, 1>;  // per (stage, channel)
  using Base::ch_, Base::x_, Base::lam_, Base::lx_, Base::g_, Base::nch_, Base::r_,
      Base::total_steps_;

 public:
  Rk4Kernel(const model::ReducedModel& m, const ShootingProblem& pb) : Base(m, pb) {
    nt_ = kStages * nch_;
    for (double h : pb.h) maps_.push_back(build_rk4_map<R, NT>(m, h));
    xn_.setZero(r_);
    vb_.setZero(nt_);
    T_.setZero(nt_);
    muT_.setZero(nt_);
    slope_.setZero(nt_, total_steps_);
  }

 private:
  // One RK4 step of x_ through segment s's map, keeping what step n's adjoint needs.
  void advance(int s, double, double d, const Input u[3], int n) {
    const Rk4Map<R, NT>& mp = maps_[static_cast<std::size_t>(s)];
    const Eigen::Vector3d uq(u[0].u, u[1].u, u[2].u);
    if constexpr (C != 0) stage_torques(mp, d, u, uq, n);
    xn_.noalias() = mp.Phi * x_;
    xn_.noalias() += mp.MT * T_;
    xn_.noalias() += mp.NU * uq;
    xn_ += mp.c1 + d * mp.cd;
    x_ = xn_;
  }

  // The stage speeds and torques T_: the scalar chain. The friction slopes are kept for step
  // n's backward sweep.
  void stage_torques(const Rk4Map<R, NT>& mp, double d, const Input u[3],
                     const Eigen::Vector3d& uq, int n) {
    vb_.noalias() = mp.Vx * x_;
    vb_.noalias() += mp.Vu * uq;
    vb_ += mp.v1 + d * mp.vd;
    const int nch = nch_;
    for (int i = 0; i < kStages; ++i) {
      for (int c = 0; c < nch; ++c) {
        const int idx = i * nch + c;
        // Stage 1 is the step's start: its speed computed as at the last step's end (cache).
        const double v = i == 0 ? Base::speed(ch_[static_cast<std::size_t>(c)], x_, u[0].u)
                                : vb_(idx) + mp.VT.row(idx).head(i * nch).dot(T_.head(i * nch));
        const Cached& f = this->friction(static_cast<std::size_t>(c), v);
        T_(idx) = f.T;
        slope_(idx, n) = f.slope;
      }
    }
  }

  // Through one step, x+ depends on x, the stage inputs and the stage torques; each torque on
  // its stage speed (slope), and that on x, the inputs and the earlier stages' torques. So the
  // torques' adjoints are taken latest stage first. Unlike forward sensitivities (one column
  // per move), a step costs the same for any number of moves.
  void adjoint(int s, double, const Input u[3], int n) {
    const Rk4Map<R, NT>& mp = maps_[static_cast<std::size_t>(s)];
    lx_.noalias() = mp.Phi.transpose() * lam_;
    Eigen::Vector3d mu = mp.NU.transpose() * lam_;
    if constexpr (C != 0) {
      const int nch = nch_;
      muT_.noalias() = mp.MT.transpose() * lam_;
      for (int idx = nt_ - 1; idx >= 0; --idx) {
        const double a = muT_(idx) * slope_(idx, n);  // adjoint of the stage speed
        if (a == 0) continue;
        lx_.noalias() += a * mp.Vx.row(idx).transpose();
        mu.noalias() += a * mp.Vu.row(idx).transpose();
        const int before = (idx / nch) * nch;  // the torques of earlier stages
        if (before > 0) muT_.head(before) += a * mp.VT.row(idx).head(before).transpose();
      }
    }
    for (int q = 0; q < 3; ++q) Base::add_input(g_, u[q], mu(q));
    lam_ = lx_;
  }

  int nt_ = 0;
  std::vector<Rk4Map<R, NT>> maps_;
  typename Base::Vec xn_;
  VecT vb_, T_, muT_;
  Eigen::Matrix<double, NT, Eigen::Dynamic> slope_;  // friction slope per (stage, channel), step
};

}  // namespace

std::unique_ptr<ShootingCost> make_rk4_cost(const model::ReducedModel& m,
                                            const ShootingProblem& pb, KernelChoice choice) {
  return make_kernel<Rk4Kernel>(m, pb, choice);
}

}  // namespace stickslip::control::shooting_detail
