// The shooting kernel with linearly implicit midpoint steps (shooting.hpp,
// Integrator::kRosenbrock): one friction law per step, at most one friction channel.
#include "shooting_kernel.hpp"

#include "stickslip/common/error.hpp"

namespace stickslip::control::shooting_detail {

namespace {

// One step of size h: W = (I - h/2 A)^-1 times each forcing, and kappa = cy W E of the one
// friction channel.
template <int R>
struct RosenbrockMap {
  Eigen::Matrix<double, R, R> WA;
  Eigen::Matrix<double, R, 1> WB, w0, wa, wd;
  double kappa = 0;
};

template <int R>
RosenbrockMap<R> build_rosenbrock_map(const model::ReducedModel& m, double h) {
  const int r = m.order();
  const Eigen::MatrixXd W =
      (Eigen::MatrixXd::Identity(r, r) - (0.5 * h) * m.A).partialPivLu().inverse();
  RosenbrockMap<R> s;
  s.WA = W * m.A;
  s.WB = W * m.B;
  s.w0 = W * m.f0;
  s.wd = W * disturbance_direction(m);
  if (!m.channels.empty()) {
    s.wa = W * m.channels[0].E;
    s.kappa = m.channels[0].cy.dot(s.wa);
  } else {
    s.wa.setZero(r);
  }
  return s;
}

template <int R, int M, int C>
class RosenbrockKernel final : public KernelBase<RosenbrockKernel<R, M, C>, R, M, C> {
  using Base = KernelBase<RosenbrockKernel<R, M, C>, R, M, C>;
  friend Base;
  using Base::ch_, Base::x_, Base::lam_, Base::lx_, Base::g_, Base::nch_, Base::r_,
      Base::total_steps_;

 public:
  RosenbrockKernel(const model::ReducedModel& m, const ShootingProblem& pb) : Base(m, pb) {
    if (nch_ > 1)
      throw InputError("nmpc.integrator", "rosenbrock takes at most one friction channel");
    for (double h : pb.h) maps_.push_back(build_rosenbrock_map<R>(m, h));
    lz_.setZero(r_);
    ros_s_.setZero(total_steps_);
    ros_c_.setZero(total_steps_);
    ros_y_.setZero(total_steps_);
    ros_d_.setZero(total_steps_);
  }

 private:
  // One linearly implicit midpoint step:
  //   v = cy x + du u0 + dy, (T, s) = law(v), T~ = T + s du (u_mid - u0)
  //   z = W (A x + B u_mid + f0 + E T~ + E0 d)        (f at t + h/2, friction linearised)
  //   x+ = x + h (z + q W E),  q = (h/2) s (cy z) / (1 - (h/2) s kappa)
  // the second line and the q term being (I - h/2 (A + s E cy))^-1 f by Sherman-Morrison. The
  // law at the step's start is the one at the last step's end, where the cost read the outputs
  // (cached): one law per step. Keeps s, the law's curvature, cy z and the denominator for the
  // step's adjoint.
  void advance(int s, double h, double d, const Input u[3], int n) {
    const RosenbrockMap<R>& mp = maps_[static_cast<std::size_t>(s)];
    const double u0 = u[0].u, um = u[1].u;
    lz_.noalias() = mp.WA * x_;
    lz_ += mp.WB * um + mp.w0 + d * mp.wd;
    if (nch_ == 1) {
      const typename Base::Channel& c = ch_[0];
      const double v = Base::speed(c, x_, u0);
      const Cached& f = this->friction(0, v);
      const double sl = f.slope;
      lz_ += (f.T + sl * c.du * (um - u0)) * mp.wa;
      const double y = c.cy.dot(lz_);
      const double D = 1.0 - 0.5 * h * sl * mp.kappa;
      const double q = 0.5 * h * sl * y / D;
      ros_s_(n) = sl;
      ros_c_(n) = c.law.curvature(v);
      ros_y_(n) = y;
      ros_d_(n) = D;
      x_ += h * lz_ + (h * q) * mp.wa;
    } else {
      x_ += h * lz_;
    }
  }

  // The adjoint of advance(): lam_ = dJ/dx+ in, dJ/dx out; the inputs' parts into g_.
  void adjoint(int s, double h, const Input u[3], int n) {
    const RosenbrockMap<R>& mp = maps_[static_cast<std::size_t>(s)];
    lx_ = lam_;
    double g0 = 0, gm = 0;
    if (nch_ == 1) {
      const typename Base::Channel& c = ch_[0];
      const double sl = ros_s_(n), y = ros_y_(n), D = ros_d_(n);
      const double alpha = h * lam_.dot(mp.wa);
      lz_ = h * lam_;
      lz_.noalias() += (alpha * 0.5 * h * sl / D) * c.cy.transpose();  // through y = cy z
      double lam_s = alpha * 0.5 * h * y / (D * D);                     // through q's s and D
      const double lam_t = mp.wa.dot(lz_);                              // dz/dT~ = W E
      lam_s += lam_t * c.du * (u[1].u - u[0].u);
      gm += lam_t * sl * c.du;
      g0 -= lam_t * sl * c.du;
      const double lam_v = lam_t * sl + lam_s * ros_c_(n);
      lx_.noalias() += lam_v * c.cy.transpose();
      g0 += lam_v * c.du;
    } else {
      lz_ = h * lam_;
    }
    lx_.noalias() += mp.WA.transpose() * lz_;
    gm += mp.WB.dot(lz_);
    Base::add_input(g_, u[0], g0);
    Base::add_input(g_, u[1], gm);
    lam_ = lx_;
  }

  std::vector<RosenbrockMap<R>> maps_;
  typename Base::Vec lz_;
  Eigen::RowVectorXd ros_s_, ros_c_, ros_y_, ros_d_;  // per step (advance)
};

}  // namespace

std::unique_ptr<ShootingCost> make_rosenbrock_cost(const model::ReducedModel& m,
                                                   const ShootingProblem& pb,
                                                   KernelChoice choice) {
  return make_kernel<RosenbrockKernel>(m, pb, choice);
}

}  // namespace stickslip::control::shooting_detail
