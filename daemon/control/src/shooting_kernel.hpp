#pragma once
// The shooting kernel template (shooting.cpp has the method's description). Private to the
// control library: shooting.cpp builds the dynamic kernel and dispatches; the fixed-size kernels
// are instantiated in shooting_fixed_rN.cpp, one translation unit per order, so that a build
// compiles them side by side (each order is 8 kernels: moves 1/3/5/any x channels 0/1).
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "stickslip/common/error.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/control/shooting.hpp"

namespace stickslip::control::shooting_detail {


constexpr int kStages = 4;
constexpr std::array<int, kStages> kStageInput{0, 1, 1, 2};  // u at t, t + h/2, t + h/2, t + h

// One step of size h as an affine map (see the top of the file), in dynamic sizes; each kernel
// copies it into its own (Kernel::SegmentMap). Built once per segment, outside the template so
// its matrix functions are compiled once.
struct StepMap {
  Eigen::MatrixXd Phi, MT, NU, Vx, VT, Vu, WA;
  Eigen::VectorXd c1, cd, v1, vd, WB, w0, wa, wd;
  double kappa = 0;
};

// The affine map of one step of size h (shooting.cpp).
StepMap step_map(const model::ReducedModel& m, double h, Integrator integ);

// C: friction channels (Eigen::Dynamic: any; nch_ at run time). Speeds and torques are indexed
// stage-major, idx = i * nch + c, so what stage i may depend on is idx < i * nch.
template <int R, int M, int C>
class Kernel final : public ShootingCost {
  static constexpr int NT = C == Eigen::Dynamic ? Eigen::Dynamic : kStages * C;
  using Vec = Eigen::Matrix<double, R, 1>;
  using Row = Eigen::Matrix<double, 1, R>;
  using Mat = Eigen::Matrix<double, R, R>;
  using Grad = Eigen::Matrix<double, 1, M>;
  using VecT = Eigen::Matrix<double, NT, 1>;   // per (stage, channel)

  struct Channel {
    Row cy;
    double du = 0, dy = 0, g_torque = 0;
    plant::FrictionLaw law;
  };
  // The friction torque and slope last computed for a channel, at speed v. The state at a
  // step's end, where the outputs are read, is the next step's first stage: the law is
  // evaluated there once (reused only when the speed is bitwise the same).
  struct Cached {
    double v = NAN, T = 0, slope = 0;
  };
  // With fixed sizes a channel's cache is a member array, not behind a vector's pointer.
  using CacheStore = std::conditional_t<C == Eigen::Dynamic, std::vector<Cached>,
                                        std::array<Cached, (C > 0 ? C : 1)>>;
  // The vectors a pass works on. With fixed sizes they live on the pass's stack, where no store
  // through another pointer can alias them, so the compiler keeps them in registers across the
  // chain instead of storing and reloading them around every store to a buffer; with dynamic
  // sizes they are the members sized by the constructor (no allocation in evaluate()).
  static constexpr bool kFixed = R != Eigen::Dynamic && C != Eigen::Dynamic;
  struct Fwd {
    Vec x, xn, lz;
    VecT vb, T;
  };
  struct Bwd {
    Vec lam, lx, lz, gx;
    VecT muT;
  };
  // The input at a stage: u = (1 - th) v0 + th v1 on a block, du/dp_{i0} = w0,
  // du/dp_{i1} = w1 (index < 0: none).
  struct Input {
    double u = 0, w0 = 0, w1 = 0;
    int i0 = -1, i1 = -1;
  };

  // One RK4 step of size h as an affine map (see the top of the file).
  struct SegmentMap {
    Mat Phi;
    Eigen::Matrix<double, R, NT> MT;
    Eigen::Matrix<double, R, 3> NU;
    Vec c1, cd;
    Eigen::Matrix<double, NT, R> Vx;
    Eigen::Matrix<double, NT, NT> VT;  // strictly lower by stage
    Eigen::Matrix<double, NT, 3> Vu;
    VecT v1, vd;
    // The Rosenbrock step (Integrator::kRosenbrock): W = (I - h/2 A)^-1 times each forcing, and
    // kappa = cy W E of the one friction channel.
    Mat WA;
    Vec WB, w0, wa, wd;
    double kappa = 0;
  };

 public:
  Kernel(const model::ReducedModel& m, const ShootingProblem& pb) : pb_(pb) {
    r_ = m.order();
    m_ = static_cast<int>(pb.blocks.size());
    nch_ = static_cast<int>(m.channels.size());
    nt_ = kStages * nch_;
    c_bit_ = m.c_bit;
    c_torque_ = m.c_torque;
    e_bit_ = m.e_bit;
    d_bit_ = m.d_bit;
    e_torque_ = m.e_torque;
    d_torque_ = m.d_torque;
    for (const auto& c : m.channels) ch_.push_back(Channel{c.cy, c.du, c.dy, c.g_torque, c.law});
    if constexpr (C == Eigen::Dynamic) cache_.resize(ch_.size());
    if (pb.integrator == Integrator::kAuto)
      throw InputError("nmpc.integrator", "\"auto\" must be resolved before the kernel is built");
    ros_ = pb.integrator == Integrator::kRosenbrock;
    if (ros_ && nch_ > 1)
      throw InputError("nmpc.integrator", "rosenbrock takes at most one friction channel");
    for (double h : pb.h) maps_.push_back(build(m, h, pb.integrator));
    total_steps_ = pb.total_steps();
    // The inputs' interpolation weights at each step's three input times (inputs()).
    th_.reserve(static_cast<std::size_t>(3 * total_steps_));
    for (int k : pb.steps)
      for (int i = 0; i < k; ++i)
        for (int q = 0; q < 3; ++q) th_.push_back((i + 0.5 * q) / k);
    fw_.x.setZero(r_);
    fw_.xn.setZero(r_);
    fw_.lz.setZero(r_);
    bw_.lam.setZero(r_);
    bw_.lx.setZero(r_);
    bw_.lz.setZero(r_);
    bw_.gx.setZero(r_);
    if (ros_) {
      ros_s_.setZero(total_steps_);
      ros_c_.setZero(total_steps_);
      ros_y_.setZero(total_steps_);
      ros_d_.setZero(total_steps_);
    }
    fw_.vb.setZero(nt_);
    fw_.T.setZero(nt_);
    bw_.muT.setZero(nt_);
    slope_.setZero(nt_, total_steps_);
    ga_.setZero(total_steps_);
    gw_.setZero(total_steps_);
    gwc_.setZero(nch_, total_steps_);
    gon_.assign(static_cast<std::size_t>((1 + nch_) * total_steps_), 0);
    gu_.setZero(total_steps_);
    g_.setZero(m_);
    p_.setZero(m_);
    x0_.setZero(r_);
    shape_ = R == Eigen::Dynamic || C == Eigen::Dynamic
                 ? "dynamic"
                 : std::to_string(R) + "x" + (M == Eigen::Dynamic ? "n" : std::to_string(M));
  }

  const char* shape() const noexcept override { return shape_.c_str(); }

  double evaluate(const double* p, double* grad, const ShootingStart& st) noexcept override {
    const bool want = grad != nullptr;
    // NLopt's SLSQP evaluates a line-search point without the gradient and, when the search
    // accepts it, the same point again with it. The forward pass therefore always keeps what
    // the backward sweep needs, and a repeat at the same knots and start only sweeps back.
    double J = want && same_as_stored(p, st) ? stored_J_ : forward(p, st);
    if (want) {
      backward(p, st);
      g_ /= pb_.horizon;
    }
    double prev = st.u_prev;
    for (int j = 0; j < m_; ++j) {
      const double du = p[j] - prev;
      J += pb_.r_du * du * du;
      if (want) {
        g_(j) += 2.0 * pb_.r_du * du;
        if (j > 0) g_(j - 1) -= 2.0 * pb_.r_du * du;
      }
      prev = p[j];
    }
    if (want)
      for (int j = 0; j < m_; ++j) grad[j] = g_(j);
    return J;
  }

 private:
  bool same_as_stored(const double* p, const ShootingStart& st) const {
    if (!stored_) return false;
    for (int j = 0; j < m_; ++j)
      if (p[j] != p_(j)) return false;
    return st.x0->size() == x0_.size() && *st.x0 == x0_ && st.disturbance == st_.disturbance &&
           st.bias == st_.bias && st.target == st_.target && st.u_prev == st_.u_prev &&
           st.torque_ref == st_.torque_ref && st.wave_scale == st_.wave_scale &&
           st.torque_scale == st_.torque_scale && st.band_scale == st_.band_scale;
  }

  // The prediction and its cost over the horizon (without the move penalty), keeping the
  // friction slopes and the cost's direct derivatives at each step for backward(): their scalar
  // weights only (ga_, gw_, gwc_; backward() forms dJ/dx from them as these lines did), which
  // keeps three R-vector stores per step off the forward pass, the one every evaluation runs.
  // flatten: the pass is one function, so the vectors stay in registers (Fwd).
  [[gnu::flatten]] double forward(const double* p, const ShootingStart& st) {
    Fwd local;
    Fwd& w = kFixed ? local : fw_;
    w.x = *st.x0;
    for (auto& c : cache_) c = Cached{};
    const double r = st.target, band = pb_.band * st.band_scale * std::abs(r), tmax = pb_.torque_max;
    const bool limit_on = std::isfinite(tmax) && pb_.rho_torque > 0;
    const double qw = pb_.q_wave * st.wave_scale;
    const double qt = pb_.q_torque * st.torque_scale;
    const bool torque_on = limit_on || qt > 0 || qw > 0;
    double J = 0;
    const int segs = static_cast<int>(pb_.steps.size());
    const std::size_t nf = static_cast<std::size_t>(1 + nch_);
    int n = 0;  // step index over the whole horizon
    for (int s = 0; s < segs; ++s) {
      const int k = pb_.steps[static_cast<std::size_t>(s)];
      const double h = pb_.h[static_cast<std::size_t>(s)];
      const SegmentMap& map = maps_[static_cast<std::size_t>(s)];
      for (int i = 0; i < k; ++i, ++n) {
        Input u[3];
        inputs(s, n, p, st, u);
        if (ros_)
          ros_step(w, map, h, st.disturbance, u, n);
        else
          step(w, map, st.disturbance, u, n);
        const Vec& x = w.x;
        const Input& ue = u[2];  // the input at the step's end, where x now is
        const double e = c_bit_.dot(x) + e_bit_ * ue.u + d_bit_ + st.bias - r;
        double coef = pb_.q * e;
        J += h * pb_.q * e * e;
        const double over = std::abs(e) - band;
        if (over > 0) {
          J += h * pb_.rho_band * over * over;
          coef += pb_.rho_band * over * (e > 0 ? 1.0 : -1.0);
        }
        // dJ/dx and the direct dJ/du at the step's end, for the backward sweep
        double gu = 2.0 * h * coef * e_bit_;
        ga_(n) = 2.0 * h * coef;  // dJ/dx = ga c_bit' (+ the torque terms' below)
        unsigned char* on = &gon_[nf * static_cast<std::size_t>(n)];
        for (std::size_t j = 0; j < nf; ++j) on[j] = 0;
        if (torque_on) {
          double T = c_torque_.dot(x) + d_torque_ + e_torque_ * ue.u;
          for (std::size_t j = 0; j < ch_.size(); ++j) {
            const Channel& c = ch_[j];
            if (c.g_torque == 0) continue;
            T += c.g_torque * friction(j, speed(c, x, ue.u)).T;
          }
          // dJ/dT: the soft torque limit's hinge and the wave term
          double cT = 0;
          const double ot = T - tmax;
          if (limit_on && ot > 0) {
            J += h * pb_.rho_torque * ot * ot;
            cT += pb_.rho_torque * ot;
          }
          if (qt > 0) {
            const double dT = T - st.torque_ref;
            J += h * qt * dT * dT;
            cT += qt * dT;
          }
          double cW = 0;  // dJ/dT of the downward wave, which also depends on u
          if (qw > 0) {
            const double dW = T - st.torque_ref + pb_.z_wave * (ue.u - r);
            J += h * qw * dW * dW;
            cW = qw * dW;
            cT += cW;
          }
          if (cT != 0) {
            // dT/dx = c_torque + sum_c g_c slope_c cy_c, dT/du = e_torque + sum_c g_c slope_c du_c
            const double wt = 2.0 * h * cT;
            gw_(n) = wt;
            on[0] = 1;
            gu += wt * e_torque_;
            for (std::size_t j = 0; j < ch_.size(); ++j) {
              const Channel& c = ch_[j];
              if (c.g_torque == 0) continue;
              const double gs = c.g_torque * cache_[j].slope;  // friction() above set it
              if (gs == 0) continue;
              gwc_(static_cast<Eigen::Index>(j), n) = wt * gs;
              on[1 + j] = 1;
              gu += wt * gs * c.du;
            }
          }
          gu += 2.0 * h * cW * pb_.z_wave;
        }
        gu_(n) = gu;
      }
    }
    J /= pb_.horizon;
    for (int j = 0; j < m_; ++j) p_(j) = p[j];
    x0_ = *st.x0;
    st_ = st;
    st_.x0 = nullptr;
    stored_J_ = J;
    stored_ = true;
    return J;
  }

  // dJ/dx at step n's end from the weights forward() kept: the same operations, in the same
  // order, as forming it there.
  void direct_gx(Bwd& b, int n) const {
    const std::size_t nf = static_cast<std::size_t>(1 + nch_);
    const unsigned char* on = &gon_[nf * static_cast<std::size_t>(n)];
    b.gx.noalias() = ga_(n) * c_bit_.transpose();
    if (!on[0]) return;
    b.gx.noalias() += gw_(n) * c_torque_.transpose();
    for (std::size_t j = 0; j < ch_.size(); ++j)
      if (on[1 + j]) b.gx.noalias() += gwc_(static_cast<Eigen::Index>(j), n) * ch_[j].cy.transpose();
  }

  static double speed(const Channel& c, const Vec& x, double u) {
    return c.cy.dot(x) + c.du * u + c.dy;
  }
  // The inputs at step n (of segment s): linear on a block from its start knot to its end knot
  // (the first block starts at the setpoint in force), constant on the hold segment. The
  // weights th_ are the constructor's (i + q/2) / k, step i of the segment's k.
  void inputs(int s, int n, const double* p, const ShootingStart& st, Input u[3]) const {
    const bool hold = s >= m_;
    const double v0 = hold ? p[m_ - 1] : (s == 0 ? st.u_prev : p[s - 1]);
    const double v1 = hold ? p[m_ - 1] : p[s];
    const double* ths = &th_[3 * static_cast<std::size_t>(n)];
    for (int q = 0; q < 3; ++q) {
      const double th = ths[q];
      u[q].u = hold ? v1 : v0 + th * (v1 - v0);
      u[q].i0 = hold ? m_ - 1 : s - 1;
      u[q].w0 = hold ? 1.0 : 1.0 - th;
      u[q].i1 = hold ? -1 : s;
      u[q].w1 = th;
    }
  }
  template <class G>
  static void add_input(G&& row, const Input& u, double k) {
    if (k == 0) return;
    if (u.i0 >= 0) row(u.i0) += k * u.w0;
    if (u.i1 >= 0) row(u.i1) += k * u.w1;
  }
  // Channel j's torque and slope at speed v, from the cache when v is the same.
  const Cached& friction(std::size_t j, double v) {
    Cached& f = cache_[j];
    if (v != f.v) {
      ch_[j].law.torque_and_slope(v, f.T, f.slope);
      f.v = v;
    }
    return f;
  }

  // The step map in the kernel's sizes (step_map() builds it).
  static SegmentMap build(const model::ReducedModel& m, double h, Integrator integ) {
    const StepMap d = step_map(m, h, integ);
    SegmentMap s;
    s.Phi = d.Phi;
    s.MT = d.MT;
    s.NU = d.NU;
    s.c1 = d.c1;
    s.cd = d.cd;
    s.Vx = d.Vx;
    s.VT = d.VT;
    s.Vu = d.Vu;
    s.v1 = d.v1;
    s.vd = d.vd;
    s.WA = d.WA;
    s.WB = d.WB;
    s.w0 = d.w0;
    s.wa = d.wa;
    s.wd = d.wd;
    s.kappa = d.kappa;
    return s;
  }

  // The stage speeds and torques T_: the scalar chain. The friction slopes are kept for step
  // n's backward sweep.
  void stage_torques(Fwd& w, const SegmentMap& mp, double d, const Input u[3],
                     const Eigen::Vector3d& uq, int n) {
    w.vb.noalias() = mp.Vx * w.x;
    w.vb.noalias() += mp.Vu * uq;
    w.vb += mp.v1 + d * mp.vd;
    if constexpr (C == 1) {
      one_channel_torques(w, mp, u, n);
      return;
    }
    const int nch = nch_;
    for (int i = 0; i < kStages; ++i) {
      for (int c = 0; c < nch; ++c) {
        const int idx = i * nch + c;
        // Stage 1 is the step's start: its speed computed as at the last step's end (cache).
        const double v = i == 0 ? speed(ch_[static_cast<std::size_t>(c)], w.x, u[0].u)
                                : w.vb(idx) + mp.VT.row(idx).head(i * nch).dot(w.T.head(i * nch));
        const Cached& f = friction(static_cast<std::size_t>(c), v);
        w.T(idx) = f.T;
        slope_(idx, n) = f.slope;
      }
    }
  }

  // stage_torques() for one channel, the chain unrolled: the torques and the cache stay in
  // registers between the stages instead of going through T and cache_ in memory (a store and a
  // reload on the serial chain at each stage). The same operations in the same order as the
  // loop (its dot over the earlier stages is a left-to-right sum), so the same bits.
  void one_channel_torques(Fwd& w, const SegmentMap& mp, const Input u[3], int n) {
    const Channel& ch = ch_[0];
    Cached c = cache_[0];
    const auto law = [&](double v) {
      if (v != c.v) {
        ch.law.torque_and_slope(v, c.T, c.slope);
        c.v = v;
      }
    };
    law(speed(ch, w.x, u[0].u));  // the step's start: as at the last step's end (cached)
    const double T0 = c.T, s0 = c.slope;
    law(w.vb(1) + mp.VT(1, 0) * T0);
    const double T1 = c.T, s1 = c.slope;
    law(w.vb(2) + (mp.VT(2, 0) * T0 + mp.VT(2, 1) * T1));
    const double T2 = c.T, s2 = c.slope;
    law(w.vb(3) + ((mp.VT(3, 0) * T0 + mp.VT(3, 1) * T1) + mp.VT(3, 2) * T2));
    w.T(0) = T0;
    w.T(1) = T1;
    w.T(2) = T2;
    w.T(3) = c.T;
    slope_(0, n) = s0;
    slope_(1, n) = s1;
    slope_(2, n) = s2;
    slope_(3, n) = c.slope;
    cache_[0] = c;
  }

  // One RK4 step of x_ through the affine map, keeping what step n's backward sweep needs.
  void step(Fwd& w, const SegmentMap& mp, double d, const Input u[3], int n) {
    const Eigen::Vector3d uq(u[0].u, u[1].u, u[2].u);
    if constexpr (C != 0) stage_torques(w, mp, d, u, uq, n);
    w.xn.noalias() = mp.Phi * w.x;
    w.xn.noalias() += mp.MT * w.T;
    w.xn.noalias() += mp.NU * uq;
    w.xn += mp.c1 + d * mp.cd;
    w.x = w.xn;
  }

  // One linearly implicit midpoint step (Integrator::kRosenbrock):
  //   v = cy x + du u0 + dy, (T, s) = law(v), T~ = T + s du (u_mid - u0)
  //   z = W (A x + B u_mid + f0 + E T~ + E0 d)        (f at t + h/2, friction linearised)
  //   x+ = x + h (z + q W E),  q = (h/2) s (cy z) / (1 - (h/2) s kappa)
  // the second line and the q term being (I - h/2 (A + s E cy))^-1 f by Sherman-Morrison. The
  // law at the step's start is the one at the last step's end, where the cost read the outputs
  // (cached): one law per step. Keeps s, the law's curvature, cy z and the denominator for the
  // step's adjoint.
  void ros_step(Fwd& w, const SegmentMap& mp, double h, double d, const Input u[3], int n) {
    const double u0 = u[0].u, um = u[1].u;
    w.lz.noalias() = mp.WA * w.x;
    w.lz += mp.WB * um + mp.w0 + d * mp.wd;
    if (nch_ == 1) {
      const Channel& c = ch_[0];
      const double v = speed(c, w.x, u0);
      const Cached& f = friction(0, v);
      const double sl = f.slope;
      w.lz += (f.T + sl * c.du * (um - u0)) * mp.wa;
      const double y = c.cy.dot(w.lz);
      const double D = 1.0 - 0.5 * h * sl * mp.kappa;
      const double q = 0.5 * h * sl * y / D;
      ros_s_(n) = sl;
      ros_c_(n) = c.law.curvature(v);
      ros_y_(n) = y;
      ros_d_(n) = D;
      w.x += h * w.lz + (h * q) * mp.wa;
    } else {
      w.x += h * w.lz;
    }
  }

  // The adjoint of ros_step: b.lam = dJ/dx+ in, dJ/dx out; the inputs' parts into g_.
  void ros_adjoint(Bwd& b, const SegmentMap& mp, double h, const Input u[3], int n) {
    b.lx = b.lam;
    double g0 = 0, gm = 0;
    if (nch_ == 1) {
      const Channel& c = ch_[0];
      const double sl = ros_s_(n), y = ros_y_(n), D = ros_d_(n);
      const double alpha = h * b.lam.dot(mp.wa);
      b.lz = h * b.lam;
      b.lz.noalias() += (alpha * 0.5 * h * sl / D) * c.cy.transpose();  // through y = cy z
      double lam_s = alpha * 0.5 * h * y / (D * D);                      // through q's s and D
      const double lam_t = mp.wa.dot(b.lz);                              // dz/dT~ = W E
      lam_s += lam_t * c.du * (u[1].u - u[0].u);
      gm += lam_t * sl * c.du;
      g0 -= lam_t * sl * c.du;
      const double lam_v = lam_t * sl + lam_s * ros_c_(n);
      b.lx.noalias() += lam_v * c.cy.transpose();
      g0 += lam_v * c.du;
    } else {
      b.lz = h * b.lam;
    }
    b.lx.noalias() += mp.WA.transpose() * b.lz;
    gm += mp.WB.dot(b.lz);
    add_input(g_, u[0], g0);
    add_input(g_, u[1], gm);
    b.lam = b.lx;
  }

  // The gradient by the adjoint of the steps, last to first: b.lam is dJ/dx at a step's end.
  // Through one step, x+ depends on x, the stage inputs and the stage torques; each torque on
  // its stage speed (slope), and that on x, the inputs and the earlier stages' torques. So the
  // torques' adjoints are taken latest stage first. Unlike forward sensitivities (one column
  // per move), a step costs the same for any number of moves.
  [[gnu::flatten]] void backward(const double* p, const ShootingStart& st) {
    Bwd local;
    Bwd& b = kFixed ? local : bw_;
    g_.setZero();
    b.lam.setZero(r_);
    int n = total_steps_;
    const int nch = nch_;
    for (int s = static_cast<int>(pb_.steps.size()) - 1; s >= 0; --s) {
      const SegmentMap& mp = maps_[static_cast<std::size_t>(s)];
      for (int i = pb_.steps[static_cast<std::size_t>(s)] - 1; i >= 0; --i) {
        --n;
        Input u[3];
        inputs(s, n, p, st, u);
        direct_gx(b, n);
        b.lam += b.gx;
        add_input(g_, u[2], gu_(n));
        if (ros_) {
          ros_adjoint(b, mp, pb_.h[static_cast<std::size_t>(s)], u, n);
          continue;
        }
        b.lx.noalias() = mp.Phi.transpose() * b.lam;
        Eigen::Vector3d mu = mp.NU.transpose() * b.lam;
        if constexpr (C == 1) {
          one_channel_adjoint(b, mp, mu, n);
        } else if constexpr (C != 0) {
          b.muT.noalias() = mp.MT.transpose() * b.lam;
          for (int idx = nt_ - 1; idx >= 0; --idx) {
            const double a = b.muT(idx) * slope_(idx, n);  // adjoint of the stage speed
            if (a == 0) continue;
            b.lx.noalias() += a * mp.Vx.row(idx).transpose();
            mu.noalias() += a * mp.Vu.row(idx).transpose();
            const int before = (idx / nch) * nch;  // the torques of earlier stages
            if (before > 0) b.muT.head(before) += a * mp.VT.row(idx).head(before).transpose();
          }
        }
        for (int q = 0; q < 3; ++q) add_input(g_, u[q], mu(q));
        b.lam = b.lx;
      }
    }
  }

  // The stage torques' part of backward()'s step for one channel, unrolled (the torques'
  // adjoints in registers); the same operations in the same order as its loop.
  void one_channel_adjoint(Bwd& b, const SegmentMap& mp, Eigen::Vector3d& mu, int n) const {
    b.muT.noalias() = mp.MT.transpose() * b.lam;
    double m0 = b.muT(0), m1 = b.muT(1), m2 = b.muT(2);
    const auto speed_adjoint = [&](int idx, double a) {  // a: the stage speed's adjoint
      b.lx.noalias() += a * mp.Vx.row(idx).transpose();
      mu.noalias() += a * mp.Vu.row(idx).transpose();
    };
    const double a3 = b.muT(3) * slope_(3, n);
    if (a3 != 0) {
      speed_adjoint(3, a3);
      m0 += a3 * mp.VT(3, 0);  // the earlier stages' torques
      m1 += a3 * mp.VT(3, 1);
      m2 += a3 * mp.VT(3, 2);
    }
    const double a2 = m2 * slope_(2, n);
    if (a2 != 0) {
      speed_adjoint(2, a2);
      m0 += a2 * mp.VT(2, 0);
      m1 += a2 * mp.VT(2, 1);
    }
    const double a1 = m1 * slope_(1, n);
    if (a1 != 0) {
      speed_adjoint(1, a1);
      m0 += a1 * mp.VT(1, 0);
    }
    const double a0 = m0 * slope_(0, n);
    if (a0 != 0) speed_adjoint(0, a0);
  }

  ShootingProblem pb_;
  int r_ = 0, m_ = 0, nch_ = 0, nt_ = 0;
  Row c_bit_, c_torque_;
  double e_bit_ = 0, d_bit_ = 0, e_torque_ = 0, d_torque_ = 0;
  std::vector<Channel> ch_;
  CacheStore cache_;
  std::vector<SegmentMap> maps_;
  Fwd fw_;  // the passes' vectors with dynamic sizes (Fwd, Bwd)
  Bwd bw_;
  std::vector<double> th_;  // input weights, 3 a step (inputs())
  bool ros_ = false;
  Eigen::RowVectorXd ros_s_, ros_c_, ros_y_, ros_d_;  // per step (ros_step)
  int total_steps_ = 0;
  Eigen::Matrix<double, NT, Eigen::Dynamic> slope_;  // friction slope per (stage, channel), step
  // dJ/dx at each step's end (direct terms) as ga c_bit' + gw c_torque' + sum_c gwc_c cy_c',
  // the torque terms where gon_ (1 + channels a step) says forward() added them.
  Eigen::RowVectorXd ga_, gw_;
  Eigen::MatrixXd gwc_;
  std::vector<unsigned char> gon_;
  Eigen::RowVectorXd gu_;                            // dJ/du at each step's end (direct terms)
  Grad g_;
  // The knots, start and cost of the last forward pass (same_as_stored()).
  Grad p_;
  Vec x0_;
  ShootingStart st_;
  double stored_J_ = 0;
  bool stored_ = false;
  std::string shape_;
};

template <int R, int C>
std::unique_ptr<ShootingCost> by_moves(const model::ReducedModel& m, const ShootingProblem& pb) {
  switch (pb.blocks.size()) {
    case 1: return std::make_unique<Kernel<R, 1, C>>(m, pb);
    case 3: return std::make_unique<Kernel<R, 3, C>>(m, pb);
    case 5: return std::make_unique<Kernel<R, 5, C>>(m, pb);
    // The adjoint's cost does not grow with the moves: a fixed order is what matters.
    default: return std::make_unique<Kernel<R, Eigen::Dynamic, C>>(m, pb);
  }
}

template <int R>
std::unique_ptr<ShootingCost> by_channels(const model::ReducedModel& m,
                                          const ShootingProblem& pb) {
  switch (m.channels.size()) {
    case 0: return by_moves<R, 0>(m, pb);  // the linear MPC's model
    case 1: return by_moves<R, 1>(m, pb);  // the bit
    default: return nullptr;
  }
}


}  // namespace stickslip::control::shooting_detail

// 0 (the fuzz build): only the dynamic kernel, which computes the same; its compile time is a
// fraction of the 56 fixed-size ones'.
#ifndef STICKSLIP_SHOOTING_FIXED_KERNELS
#define STICKSLIP_SHOOTING_FIXED_KERNELS 1
#endif

#if STICKSLIP_SHOOTING_FIXED_KERNELS
namespace stickslip::control::shooting_detail {
// Instantiated in shooting_fixed_r<R>.cpp.
extern template std::unique_ptr<ShootingCost> by_channels<2>(const model::ReducedModel&, const ShootingProblem&);
extern template std::unique_ptr<ShootingCost> by_channels<3>(const model::ReducedModel&, const ShootingProblem&);
extern template std::unique_ptr<ShootingCost> by_channels<4>(const model::ReducedModel&, const ShootingProblem&);
extern template std::unique_ptr<ShootingCost> by_channels<5>(const model::ReducedModel&, const ShootingProblem&);
extern template std::unique_ptr<ShootingCost> by_channels<6>(const model::ReducedModel&, const ShootingProblem&);
extern template std::unique_ptr<ShootingCost> by_channels<7>(const model::ReducedModel&, const ShootingProblem&);
extern template std::unique_ptr<ShootingCost> by_channels<8>(const model::ReducedModel&, const ShootingProblem&);
}  // namespace stickslip::control::shooting_detail
#endif
