// Single-shooting cost with exact forward sensitivities, templated on sizes (shooting.hpp).
#include "stickslip/control/shooting.hpp"

#include <cmath>
#include <string>

#include "stickslip/common/error.hpp"
#include "stickslip/control/predictor.hpp"

namespace stickslip::control {

namespace {

template <int R, int M>
class Kernel final : public ShootingCost {
  using Vec = Eigen::Matrix<double, R, 1>;
  using Row = Eigen::Matrix<double, 1, R>;
  using Mat = Eigen::Matrix<double, R, R>;
  using Sens = Eigen::Matrix<double, R, M>;   // dx/dp
  using Grad = Eigen::Matrix<double, 1, M>;

  struct Channel {
    Vec E;
    Row cy;
    double du = 0, dy = 0, g_torque = 0;
    plant::FrictionLaw law;
  };

  // The input at an RK4 stage: u = (1 - th) v0 + th v1 on a block, du/dp_{i0} = w0,
  // du/dp_{i1} = w1 (index < 0: none).
  struct Input {
    double u = 0, w0 = 0, w1 = 0;
    int i0 = -1, i1 = -1;
  };

 public:
  Kernel(const model::ReducedModel& m, const ShootingProblem& pb) : pb_(pb) {
    r_ = m.order();
    m_ = static_cast<int>(pb.blocks.size());
    A_ = m.A;
    B_ = m.B;
    f0_ = m.f0;
    ed_ = disturbance_direction(m);
    c_bit_ = m.c_bit;
    c_torque_ = m.c_torque;
    e_bit_ = m.e_bit;
    d_bit_ = m.d_bit;
    e_torque_ = m.e_torque;
    d_torque_ = m.d_torque;
    for (const auto& c : m.channels) ch_.push_back(Channel{c.E, c.cy, c.du, c.dy, c.g_torque, c.law});
    for (auto* v : {&x_, &xs_, &k1_, &k2_, &k3_, &k4_}) v->setZero(r_);
    for (auto* s : {&S_, &Ss_, &K1_, &K2_, &K3_, &K4_}) s->setZero(r_, m_);
    row_.setZero(m_);
    g_.setZero(m_);
    shape_ = R == Eigen::Dynamic ? "dynamic" : std::to_string(R) + "x" + std::to_string(M);
  }

  const char* shape() const noexcept override { return shape_.c_str(); }

  double evaluate(const double* p, double* grad, const ShootingStart& st) noexcept override {
    x_ = *st.x0;
    const bool want = grad != nullptr;
    if (want) {
      S_.setZero();
      g_.setZero();
    }
    const double r = st.target, band = pb_.band * std::abs(r), tmax = pb_.torque_max;
    const bool limit_on = std::isfinite(tmax) && pb_.rho_torque > 0;
    const double qw = pb_.q_wave * st.wave_scale;
    const bool torque_on = limit_on || pb_.q_torque > 0 || qw > 0;
    double J = 0;
    const int segs = static_cast<int>(pb_.steps.size());
    for (int s = 0; s < segs; ++s) {
      const bool hold = s >= m_;
      const double v0 = hold ? p[m_ - 1] : (s == 0 ? st.u_prev : p[s - 1]);
      const double v1 = hold ? p[m_ - 1] : p[s];
      const int i0 = hold ? m_ - 1 : s - 1, i1 = hold ? -1 : s;
      const int k = pb_.steps[static_cast<std::size_t>(s)];
      const double h = pb_.h[static_cast<std::size_t>(s)];
      // Block s's input depends on p_0..p_s only, so the sensitivity columns after s are
      // still zero: propagate the first nc.
      const int nc = hold ? m_ : s + 1;
      for (int i = 0; i < k; ++i) {
        Input u[3];
        for (int q = 0; q < 3; ++q) {
          const double th = (i + 0.5 * q) / k;
          u[q].u = hold ? v1 : v0 + th * (v1 - v0);
          u[q].i0 = i0;
          u[q].w0 = hold ? 1.0 : 1.0 - th;
          u[q].i1 = i1;
          u[q].w1 = th;
        }
        rk4(h, st.disturbance, u, want ? nc : 0);
        const Input& ue = u[2];  // the input at the step's end, where x_ now is
        const double e = c_bit_.dot(x_) + e_bit_ * ue.u + d_bit_ + st.bias - r;
        double coef = pb_.q * e;
        J += h * pb_.q * e * e;
        const double over = std::abs(e) - band;
        if (over > 0) {
          J += h * pb_.rho_band * over * over;
          coef += pb_.rho_band * over * (e > 0 ? 1.0 : -1.0);
        }
        if (want) {
          row_.head(nc).noalias() = c_bit_ * S_.leftCols(nc);
          add_input(row_, ue, e_bit_);
          g_.head(nc) += (2.0 * h * coef) * row_.head(nc);
        }
        if (torque_on) {
          double T = c_torque_.dot(x_) + d_torque_ + e_torque_ * ue.u;
          for (const auto& c : ch_)
            if (c.g_torque != 0) T += c.g_torque * c.law.torque(speed(c, x_, ue.u));
          // dJ/dT: the soft torque limit's hinge and the wave term
          double cT = 0;
          const double ot = T - tmax;
          if (limit_on && ot > 0) {
            J += h * pb_.rho_torque * ot * ot;
            cT += pb_.rho_torque * ot;
          }
          if (pb_.q_torque > 0) {
            const double dT = T - st.torque_ref;
            J += h * pb_.q_torque * dT * dT;
            cT += pb_.q_torque * dT;
          }
          double cW = 0;  // dJ/dT of the downward wave, which also depends on u
          if (qw > 0) {
            const double dW = T - st.torque_ref + pb_.z_wave * (ue.u - r);
            J += h * qw * dW * dW;
            cW = qw * dW;
            cT += cW;
          }
          if (want && cT != 0) {
            // dT/dp = c_torque S + e_torque du/dp + sum_c g_c slope_c (cy_c S + du_c du/dp)
            row_.head(nc).noalias() = c_torque_ * S_.leftCols(nc);
            add_input(row_, ue, e_torque_);
            for (const auto& c : ch_) {
              if (c.g_torque == 0) continue;
              const double gs = c.g_torque * c.law.slope(speed(c, x_, ue.u));
              if (gs == 0) continue;
              row_.head(nc).noalias() += gs * (c.cy * S_.leftCols(nc));
              add_input(row_, ue, gs * c.du);
            }
            g_.head(nc) += (2.0 * h * cT) * row_.head(nc);
          }
          if (want && cW != 0) add_input(g_, ue, 2.0 * h * cW * pb_.z_wave);
        }
      }
    }
    J /= pb_.horizon;
    if (want) g_ /= pb_.horizon;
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
  static double speed(const Channel& c, const Vec& x, double u) {
    return c.cy.dot(x) + c.du * u + c.dy;
  }
  static void add_input(Grad& row, const Input& u, double k) {
    if (k == 0) return;
    if (u.i0 >= 0) row(u.i0) += k * u.w0;
    if (u.i1 >= 0) row(u.i1) += k * u.w1;
  }

  // xdot = A x + B u + f0 + d E0 + sum_c E_c T_c(v_c), and (nc > 0) the first nc columns of its
  // sensitivity K = A S + B du/dp + sum_c slope_c E_c (cy_c S + du_c du/dp).
  void stage(const Vec& x, const Sens& S, int nc, const Input& u, double d, Vec& k, Sens& K) {
    k.noalias() = A_ * x;
    k += B_ * u.u + f0_ + d * ed_;
    if (nc > 0) {
      K.leftCols(nc).noalias() = A_ * S.leftCols(nc);
      if (u.i0 >= 0) K.col(u.i0) += u.w0 * B_;
      if (u.i1 >= 0) K.col(u.i1) += u.w1 * B_;
    }
    for (const auto& c : ch_) {
      const double v = speed(c, x, u.u);
      if (nc == 0) {
        k += c.law.torque(v) * c.E;
        continue;
      }
      double T, sl;
      c.law.torque_and_slope(v, T, sl);
      k += T * c.E;
      if (sl == 0) continue;
      row_.head(nc).noalias() = sl * (c.cy * S.leftCols(nc));
      add_input(row_, u, sl * c.du);
      K.leftCols(nc).noalias() += c.E * row_.head(nc);
    }
  }

  void rk4(double h, double d, const Input u[3], int nc) {
    const double h2 = 0.5 * h;
    stage(x_, S_, nc, u[0], d, k1_, K1_);
    xs_ = x_ + h2 * k1_;
    if (nc) Ss_.leftCols(nc) = S_.leftCols(nc) + h2 * K1_.leftCols(nc);
    stage(xs_, Ss_, nc, u[1], d, k2_, K2_);
    xs_ = x_ + h2 * k2_;
    if (nc) Ss_.leftCols(nc) = S_.leftCols(nc) + h2 * K2_.leftCols(nc);
    stage(xs_, Ss_, nc, u[1], d, k3_, K3_);
    xs_ = x_ + h * k3_;
    if (nc) Ss_.leftCols(nc) = S_.leftCols(nc) + h * K3_.leftCols(nc);
    stage(xs_, Ss_, nc, u[2], d, k4_, K4_);
    x_ += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    if (nc)
      S_.leftCols(nc) += (h / 6.0) * (K1_.leftCols(nc) + 2.0 * K2_.leftCols(nc) +
                                      2.0 * K3_.leftCols(nc) + K4_.leftCols(nc));
  }

  ShootingProblem pb_;
  int r_ = 0, m_ = 0;
  Mat A_;
  Vec B_, f0_, ed_;
  Row c_bit_, c_torque_;
  double e_bit_ = 0, d_bit_ = 0, e_torque_ = 0, d_torque_ = 0;
  std::vector<Channel> ch_;
  Vec x_, xs_, k1_, k2_, k3_, k4_;
  Sens S_, Ss_, K1_, K2_, K3_, K4_;
  Grad row_, g_;
  std::string shape_;
};

template <int R>
std::unique_ptr<ShootingCost> by_moves(const model::ReducedModel& m, const ShootingProblem& pb) {
  switch (pb.blocks.size()) {
    case 1: return std::make_unique<Kernel<R, 1>>(m, pb);
    case 3: return std::make_unique<Kernel<R, 3>>(m, pb);
    case 5: return std::make_unique<Kernel<R, 5>>(m, pb);
    default: return nullptr;
  }
}

}  // namespace

std::unique_ptr<ShootingCost> make_shooting_cost(const model::ReducedModel& m,
                                                 const ShootingProblem& pb, KernelChoice choice) {
  const std::size_t moves = pb.blocks.size();
  if (moves < 1) throw InputError("nmpc.blocks", "needs at least one move");
  if (pb.steps.size() != pb.h.size() || pb.steps.size() < moves || pb.steps.size() > moves + 1)
    throw InputError("nmpc", "shooting problem: one RK4 step count and size per segment");
  if (m.order() < 1) throw InputError("nmpc", "the reduced model has no state");
  if (choice == KernelChoice::kAuto) {
    std::unique_ptr<ShootingCost> k;
    switch (m.order()) {
      case 2: k = by_moves<2>(m, pb); break;
      case 4: k = by_moves<4>(m, pb); break;
      case 6: k = by_moves<6>(m, pb); break;
      default: break;
    }
    if (k) return k;
  }
  return std::make_unique<Kernel<Eigen::Dynamic, Eigen::Dynamic>>(m, pb);
}

}  // namespace stickslip::control
