#pragma once
// What the two shooting kernels share (shooting.hpp): the cost over the horizon, its direct
// derivatives, the input interpolation, the friction cache and the adjoint sweep's frame. How a
// step advances the state and how its adjoint runs is the integrator's: shooting_rk4.cpp and
// shooting_rosenbrock.cpp, one translation unit each (each instantiates every fixed shape).
//
// The forward pass keeps the cost's direct derivatives at each step (and the integrator its
// friction slopes), in buffers sized by the constructor, so a gradient asked for at the point
// just evaluated (SLSQP does so after each line search) is the backward sweep alone.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "stickslip/control/predictor.hpp"
#include "stickslip/control/shooting.hpp"

namespace stickslip::control::shooting_detail {

constexpr int kStages = 4;  // RK4's; the Rosenbrock step reads the same three input times
constexpr std::array<int, kStages> kStageInput{0, 1, 1, 2};  // u at t, t + h/2, t + h/2, t + h

// The input at a stage: u = (1 - th) v0 + th v1 on a block, du/dp_{i0} = w0,
// du/dp_{i1} = w1 (index < 0: none).
struct Input {
  double u = 0, w0 = 0, w1 = 0;
  int i0 = -1, i1 = -1;
};

// The friction torque and slope last computed for a channel, at speed v. The state at a
// step's end, where the outputs are read, is the next step's first stage: the law is
// evaluated there once (reused only when the speed is bitwise the same).
struct Cached {
  double v = NAN, T = 0, slope = 0;
};

// What the cost's terms need, fixed for one forward pass.
struct CostTerms {
  double r = 0, band = 0, tmax = 0, qw = 0;
  bool limit_on = false, torque_on = false;
};

// Derived: the integrator's kernel, with advance(s, h, d, u, n) (one step of x_ on segment s,
// keeping what step n's adjoint needs) and adjoint(s, h, u, n) (lam_ = dJ/dx+ in, dJ/dx out,
// the inputs' parts into g_). C: friction channels (Eigen::Dynamic: any; nch_ at run time).
template <class Derived, int R, int M, int C>
class KernelBase : public ShootingCost {
 protected:
  using Vec = Eigen::Matrix<double, R, 1>;
  using Row = Eigen::Matrix<double, 1, R>;
  using Mat = Eigen::Matrix<double, R, R>;
  using Grad = Eigen::Matrix<double, 1, M>;

  struct Channel {
    Row cy;
    double du = 0, dy = 0, g_torque = 0;
    plant::FrictionLaw law;
  };

 public:
  KernelBase(const model::ReducedModel& m, const ShootingProblem& pb) : pb_(pb) {
    r_ = m.order();
    m_ = static_cast<int>(pb.blocks.size());
    nch_ = static_cast<int>(m.channels.size());
    c_bit_ = m.c_bit;
    c_torque_ = m.c_torque;
    e_bit_ = m.e_bit;
    d_bit_ = m.d_bit;
    e_torque_ = m.e_torque;
    d_torque_ = m.d_torque;
    for (const auto& c : m.channels) ch_.push_back(Channel{c.cy, c.du, c.dy, c.g_torque, c.law});
    cache_.resize(ch_.size());
    for (int k : pb.steps) total_steps_ += k;
    x_.setZero(r_);
    lam_.setZero(r_);
    lx_.setZero(r_);
    gx_.setZero(r_, total_steps_);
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

 protected:
  Derived& self() { return static_cast<Derived&>(*this); }

  bool same_as_stored(const double* p, const ShootingStart& st) const {
    if (!stored_) return false;
    for (int j = 0; j < m_; ++j)
      if (p[j] != p_(j)) return false;
    return st.x0->size() == x0_.size() && *st.x0 == x0_ && st.disturbance == st_.disturbance &&
           st.bias == st_.bias && st.target == st_.target && st.u_prev == st_.u_prev &&
           st.torque_ref == st_.torque_ref && st.wave_scale == st_.wave_scale;
  }

  CostTerms cost_terms(const ShootingStart& st) const {
    CostTerms t;
    t.r = st.target;
    t.band = pb_.band * std::abs(t.r);
    t.tmax = pb_.torque_max;
    t.limit_on = std::isfinite(t.tmax) && pb_.rho_torque > 0;
    t.qw = pb_.q_wave * st.wave_scale;
    t.torque_on = t.limit_on || pb_.q_torque > 0 || t.qw > 0;
    return t;
  }

  // The prediction and its cost over the horizon (without the move penalty), keeping the
  // cost's direct derivatives at each step for backward() (the integrator keeps its own).
  double forward(const double* p, const ShootingStart& st) {
    x_ = *st.x0;
    for (auto& c : cache_) c = Cached{};
    const CostTerms terms = cost_terms(st);
    double J = 0;
    const int segs = static_cast<int>(pb_.steps.size());
    int n = 0;  // step index over the whole horizon
    for (int s = 0; s < segs; ++s) {
      const int k = pb_.steps[static_cast<std::size_t>(s)];
      const double h = pb_.h[static_cast<std::size_t>(s)];
      for (int i = 0; i < k; ++i, ++n) {
        Input u[3];
        inputs(s, i, p, st, u);
        self().advance(s, h, st.disturbance, u, n);
        step_cost(J, h, u[2].u, st, terms, n);  // at the step's end, where x_ now is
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

  // The bit-speed terms at step n's end (input u), added to J; dJ/dx and the direct dJ/du
  // there into gx_ and gu_ for the backward sweep.
  void step_cost(double& J, double h, double u, const ShootingStart& st, const CostTerms& t,
                 int n) {
    const double e = c_bit_.dot(x_) + e_bit_ * u + d_bit_ + st.bias - t.r;
    double coef = pb_.q * e;
    J += h * pb_.q * e * e;
    const double over = std::abs(e) - t.band;
    if (over > 0) {
      J += h * pb_.rho_band * over * over;
      coef += pb_.rho_band * over * (e > 0 ? 1.0 : -1.0);
    }
    double gu = 2.0 * h * coef * e_bit_;
    gx_.col(n).noalias() = (2.0 * h * coef) * c_bit_.transpose();
    if (t.torque_on) torque_cost(J, gu, h, u, st, t, n);
    gu_(n) = gu;
  }

  // The surface-torque terms (soft limit, the wave at the top, the wave sent down) at step n's
  // end, added to J, gu and gx_.col(n).
  void torque_cost(double& J, double& gu, double h, double u, const ShootingStart& st,
                   const CostTerms& t, int n) {
    double T = c_torque_.dot(x_) + d_torque_ + e_torque_ * u;
    for (std::size_t j = 0; j < ch_.size(); ++j) {
      const Channel& c = ch_[j];
      if (c.g_torque == 0) continue;
      T += c.g_torque * friction(j, speed(c, x_, u)).T;
    }
    // dJ/dT: the soft torque limit's hinge and the wave term
    double cT = 0;
    const double ot = T - t.tmax;
    if (t.limit_on && ot > 0) {
      J += h * pb_.rho_torque * ot * ot;
      cT += pb_.rho_torque * ot;
    }
    if (pb_.q_torque > 0) {
      const double dT = T - st.torque_ref;
      J += h * pb_.q_torque * dT * dT;
      cT += pb_.q_torque * dT;
    }
    double cW = 0;  // dJ/dT of the downward wave, which also depends on u
    if (t.qw > 0) {
      const double dW = T - st.torque_ref + pb_.z_wave * (u - t.r);
      J += h * t.qw * dW * dW;
      cW = t.qw * dW;
      cT += cW;
    }
    if (cT != 0) torque_gradient(gu, 2.0 * h * cT, n);
    gu += 2.0 * h * cW * pb_.z_wave;
  }

  // dT/dx = c_torque + sum_c g_c slope_c cy_c, dT/du = e_torque + sum_c g_c slope_c du_c, times w.
  void torque_gradient(double& gu, double w, int n) {
    gx_.col(n).noalias() += w * c_torque_.transpose();
    gu += w * e_torque_;
    for (std::size_t j = 0; j < ch_.size(); ++j) {
      const Channel& c = ch_[j];
      if (c.g_torque == 0) continue;
      const double gs = c.g_torque * cache_[j].slope;  // friction() in torque_cost set it
      if (gs == 0) continue;
      gx_.col(n).noalias() += (w * gs) * c.cy.transpose();
      gu += w * gs * c.du;
    }
  }

  static double speed(const Channel& c, const Vec& x, double u) {
    return c.cy.dot(x) + c.du * u + c.dy;
  }
  // The inputs at step i of segment s: linear on a block from its start knot to its end knot
  // (the first block starts at the setpoint in force), constant on the hold segment.
  void inputs(int s, int i, const double* p, const ShootingStart& st, Input u[3]) const {
    const bool hold = s >= m_;
    const double v0 = hold ? p[m_ - 1] : (s == 0 ? st.u_prev : p[s - 1]);
    const double v1 = hold ? p[m_ - 1] : p[s];
    const int k = pb_.steps[static_cast<std::size_t>(s)];
    for (int q = 0; q < 3; ++q) {
      const double th = (i + 0.5 * q) / k;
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

  // The gradient by the adjoint of the steps, last to first: lam_ is dJ/dx at a step's end,
  // where the cost's direct derivatives enter; the integrator takes it through the step.
  void backward(const double* p, const ShootingStart& st) {
    g_.setZero();
    lam_.setZero();
    int n = total_steps_;
    for (int s = static_cast<int>(pb_.steps.size()) - 1; s >= 0; --s) {
      const double h = pb_.h[static_cast<std::size_t>(s)];
      for (int i = pb_.steps[static_cast<std::size_t>(s)] - 1; i >= 0; --i) {
        --n;
        Input u[3];
        inputs(s, i, p, st, u);
        lam_ += gx_.col(n);
        add_input(g_, u[2], gu_(n));
        self().adjoint(s, h, u, n);
      }
    }
  }

  ShootingProblem pb_;
  int r_ = 0, m_ = 0, nch_ = 0;
  Row c_bit_, c_torque_;
  double e_bit_ = 0, d_bit_ = 0, e_torque_ = 0, d_torque_ = 0;
  std::vector<Channel> ch_;
  std::vector<Cached> cache_;
  Vec x_, lam_, lx_;
  int total_steps_ = 0;
  Eigen::Matrix<double, R, Eigen::Dynamic> gx_;  // dJ/dx at each step's end (direct terms)
  Eigen::RowVectorXd gu_;                        // dJ/du at each step's end (direct terms)
  Grad g_;
  // The knots, start and cost of the last forward pass (same_as_stored()).
  Grad p_;
  Vec x0_;
  ShootingStart st_;
  double stored_J_ = 0;
  bool stored_ = false;
  std::string shape_;
};

// The kernel for the model's shape: fixed sizes for the common ones, Eigen::Dynamic otherwise.
template <template <int, int, int> class K, int R, int C>
std::unique_ptr<ShootingCost> by_moves(const model::ReducedModel& m, const ShootingProblem& pb) {
  switch (pb.blocks.size()) {
    case 1: return std::make_unique<K<R, 1, C>>(m, pb);
    case 3: return std::make_unique<K<R, 3, C>>(m, pb);
    case 5: return std::make_unique<K<R, 5, C>>(m, pb);
    // The adjoint's cost does not grow with the moves: a fixed order is what matters.
    default: return std::make_unique<K<R, Eigen::Dynamic, C>>(m, pb);
  }
}

template <template <int, int, int> class K, int R>
std::unique_ptr<ShootingCost> by_channels(const model::ReducedModel& m,
                                          const ShootingProblem& pb) {
  switch (m.channels.size()) {
    case 0: return by_moves<K, R, 0>(m, pb);  // the linear MPC's model
    case 1: return by_moves<K, R, 1>(m, pb);  // the bit
    default: return nullptr;
  }
}

template <template <int, int, int> class K>
std::unique_ptr<ShootingCost> make_kernel(const model::ReducedModel& m, const ShootingProblem& pb,
                                          KernelChoice choice) {
  if (choice == KernelChoice::kAuto) {
    std::unique_ptr<ShootingCost> k;
    switch (m.order()) {
      case 2: k = by_channels<K, 2>(m, pb); break;
      case 4: k = by_channels<K, 4>(m, pb); break;
      case 6: k = by_channels<K, 6>(m, pb); break;
      default: break;
    }
    if (k) return k;
  }
  return std::make_unique<K<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>>(m, pb);
}

// One kernel per integrator (shooting_rk4.cpp, shooting_rosenbrock.cpp).
std::unique_ptr<ShootingCost> make_rk4_cost(const model::ReducedModel& m,
                                            const ShootingProblem& pb, KernelChoice choice);
std::unique_ptr<ShootingCost> make_rosenbrock_cost(const model::ReducedModel& m,
                                                   const ShootingProblem& pb,
                                                   KernelChoice choice);

}  // namespace stickslip::control::shooting_detail
