#include "stickslip/reduction/plant_reduce.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/common/error.hpp"
#include "stickslip/plant/dynamics.hpp"
#include "stickslip/plant/linearize.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::reduction {

using Eigen::MatrixXd;
using Eigen::VectorXd;

VectorXd PlantAffine::rhs(const VectorXd& x, double u) const {
  VectorXd f = A0 * x + B0 * u + fc;
  for (const auto& c : channels) f += c.g * c.law.torque(x(c.state));
  return f;
}

PlantAffine decompose(const plant::Model& m, const plant::Params& p) {
  const plant::Layout L = plant::Layout::of(m);
  const int n = L.size();
  PlantAffine pa;
  pa.n = n;
  plant::Params p0 = p;
  p0.bit.mu = 0;
  p0.bit.D = 0;
  p0.wall_normal.clear();
  const plant::LinearModel l0 = plant::linearize(m, p0, 0.0);
  pa.A0 = l0.A;
  pa.B0 = l0.B.col(0);
  pa.c_bit = l0.C.row(0);
  pa.c_torque = l0.C.row(1);
  pa.e_torque = l0.D(1, 0);
  {
    PlantAffine::Channel c;
    c.element = L.n - 1;
    c.state = L.thesis_index(L.w(L.n - 1));
    c.g = VectorXd::Zero(n);
    c.g(c.state) = -1.0 / m.j[static_cast<size_t>(c.element)];
    c.law = p.bit;
    pa.channels.push_back(c);
  }
  for (int i = 0; i < L.n && !p.wall_normal.empty(); ++i) {
    if (p.wall_normal[static_cast<size_t>(i)] == 0) continue;
    PlantAffine::Channel c;
    c.element = i;
    c.state = L.thesis_index(L.w(i));
    c.g = VectorXd::Zero(n);
    c.g(c.state) = -1.0 / m.j[static_cast<size_t>(i)];
    c.law = p.wall;
    c.law.normal = p.wall_normal[static_cast<size_t>(i)];
    c.law.radius = p.wall_radius[static_cast<size_t>(i)];
    pa.channels.push_back(c);
  }
  pa.fc = VectorXd::Zero(n);
  // fc from f(0, 0) and a check at a few other points
  auto plant_rhs = [&](const VectorXd& x, double u) {
    const std::vector<double> xl = plant::from_thesis_order(m, x);
    std::vector<double> xd(static_cast<size_t>(n));
    plant::rhs(m, p, xl.data(), plant::Input{u, 0.0}, xd.data());
    return plant::to_thesis_order(m, xd.data());
  };
  pa.fc = plant_rhs(VectorXd::Zero(n), 0.0) - pa.rhs(VectorXd::Zero(n), 0.0);
  for (double omega : {0.3, 3.0, 10.0, 25.0}) {
    const std::vector<double> xs = plant::steady_state(m, p, omega);
    VectorXd x = plant::to_thesis_order(m, xs.data());
    for (int i = 0; i < n; ++i) x(i) *= 1.0 + 0.01 * std::sin(1.7 * i + omega);
    const VectorXd a = plant_rhs(x, omega * 1.01), b = pa.rhs(x, omega * 1.01);
    const double scale = 1.0 + plant_rhs(x, 0.0).cwiseAbs().maxCoeff() + a.cwiseAbs().maxCoeff();
    if ((a - b).cwiseAbs().maxCoeff() > 1e-8 * scale)
      throw InputError(m.name, "the plant's right-hand side is not affine apart from the friction "
                               "laws (PI torque saturated?); the reduced model would be wrong");
  }
  return pa;
}

Scaling make_scaling(const plant::Model& m, const plant::Params& p, double omega) {
  const plant::Layout L = plant::Layout::of(m);
  const std::vector<double> xs = plant::steady_state(m, p, omega);
  Scaling s;
  s.x = VectorXd::Zero(L.size());
  const double wscale = std::abs(omega) > 1e-9 ? std::abs(omega) : 1.0;
  double max_twist = 0;
  for (int i = 0; i < L.n; ++i) max_twist = std::max(max_twist, std::abs(xs[static_cast<size_t>(L.phi(i))]));
  const double tscale = std::abs(plant::steady_torque(m, p, omega));
  const double law_scale = std::abs(p.bit.scale());
  for (int st = 0; st < L.size(); ++st) {
    const int ti = L.thesis_index(st);
    const double v = std::abs(xs[static_cast<size_t>(st)]);
    double ref, fallback;
    const bool is_speed = (st >= L.off && (st - L.off) % 2 == 1) || (m.has_drive() && st == L.w_td());
    if (is_speed) {
      ref = wscale;
      fallback = wscale;
    } else if (st >= L.off) {
      const int e = (st - L.off) / 2;
      ref = max_twist;
      const double k = m.k[static_cast<size_t>(e)];
      fallback = max_twist > 0 ? max_twist : (law_scale > 0 ? law_scale / k : 1e-3);
    } else {  // PI integrator: holds torque / ki
      ref = tscale / m.drive.ki;
      fallback = law_scale > 0 ? law_scale / m.drive.ki : 1e-3;
    }
    if (v > 1e-6 * ref && v > 0) {
      s.x(ti) = v;
    } else {
      s.x(ti) = fallback;
      s.replaced.push_back(ti);
    }
  }
  s.u = wscale;
  s.y(0) = wscale;
  s.y(1) = tscale > 1e-9 ? tscale : (law_scale > 0 ? law_scale : 1.0);
  return s;
}

model::ReducedModel project_truncation(const PlantAffine& pa, const MatrixXd& V,
                                       const MatrixXd& W, const VectorXd& x_ss, double u_ss) {
  model::ReducedModel rm;
  const long r = V.cols();
  rm.A = W * pa.A0 * V;
  rm.B = W * pa.B0;
  rm.f0 = W * (pa.A0 * x_ss + pa.fc);
  for (const auto& c : pa.channels) {
    model::FrictionChannel fc;
    fc.E = W * c.g;
    fc.cy = V.row(c.state);
    fc.dy = x_ss(c.state);
    fc.law = c.law;
    fc.element = c.element;
    rm.channels.push_back(fc);
  }
  rm.c_bit = pa.c_bit * V;
  rm.d_bit = pa.c_bit.dot(x_ss);
  rm.c_torque = pa.c_torque * V;
  rm.d_torque = pa.c_torque.dot(x_ss);
  rm.e_torque = pa.e_torque;
  rm.x_op = VectorXd::Zero(r);
  rm.u_op = u_ss;
  return rm;
}

model::ReducedModel project_residualization(const PlantAffine& pa, const MatrixXd& T,
                                            const MatrixXd& Ti, int r, const VectorXd& x_ss,
                                            double u_ss, double* loop_gain) {
  const long k = T.cols(), q = k - r;
  if (q <= 0) {
    if (loop_gain) *loop_gain = 0;
    return project_truncation(pa, T, Ti, x_ss, u_ss);
  }
  const MatrixXd Az = Ti * pa.A0 * T;
  const VectorXd Bz = Ti * pa.B0, fz = Ti * (pa.A0 * x_ss + pa.fc);
  const MatrixXd A22 = Az.bottomRightCorner(q, q);
  Eigen::PartialPivLU<MatrixXd> lu(A22);
  if (!(lu.rcond() > 1e-14))
    throw InputError("residualization", "A22 of the discarded balanced states is singular");
  const MatrixXd A12 = Az.topRightCorner(r, q);
  const MatrixXd X = lu.solve(Az.bottomLeftCorner(q, r));  // A22^-1 A21
  const VectorXd Y = lu.solve(Bz.tail(q)), Fz = lu.solve(fz.tail(q));
  model::ReducedModel rm;
  rm.A = Az.topLeftCorner(r, r) - A12 * X;
  rm.B = Bz.head(r) - A12 * Y;
  rm.f0 = fz.head(r) - A12 * Fz;
  // z2 = -(X z1 + Y u + sum_c G_c v_c + Fz), G_c = A22^-1 E2_c
  std::vector<VectorXd> G;
  for (const auto& c : pa.channels) G.push_back(lu.solve((Ti * c.g).tail(q)));
  const MatrixXd T1 = T.leftCols(r), T2 = T.rightCols(q);
  double worst = 0;
  for (size_t ci = 0; ci < pa.channels.size(); ++ci) {
    const auto& c = pa.channels[ci];
    const VectorXd Ez = Ti * c.g;
    model::FrictionChannel fc;
    fc.E = Ez.head(r) - A12 * G[ci];
    const Eigen::RowVectorXd c1 = T1.row(c.state), c2 = T2.row(c.state);
    const double w_ss = x_ss(c.state);
    // speed a = c1' z1 + du u + dy, exact at the operating point; the channel's own torque acts
    // back on its speed through z2 (self = -c2 G_c): linearized at the operating point and
    // solved, w - w_ss = (a - w_ss) / (1 - self T'(w_ss)), so the linearization (and its DC
    // gain) is exact; cross-channel deviations through z2 are dropped.
    const double self = -c2.dot(G[ci]);
    const double L = self * c.law.slope(w_ss);
    if (!(std::abs(1.0 - L) > 1e-6))
      throw InputError("residualization", "the bit channel's loop through the discarded states is singular");
    const double kl = 1.0 / (1.0 - L);
    fc.cy = kl * (c1 - c2 * X);
    fc.du = -kl * c2.dot(Y);
    fc.dy = w_ss - fc.du * u_ss;  // (a - w_ss) vanishes at the operating point
    fc.law = c.law;
    fc.element = c.element;
    worst = std::max(worst, std::abs(L));
    // surface torque's direct dependence on this channel's torque
    fc.g_torque = -(pa.c_torque * T2).dot(G[ci]);
    rm.channels.push_back(fc);
  }
  if (loop_gain) *loop_gain = worst;
  const Eigen::RowVectorXd ct2 = pa.c_torque * T2;
  // the bit speed is channel 0's speed
  rm.c_bit = rm.channels[0].cy;
  rm.e_bit = rm.channels[0].du;
  rm.d_bit = rm.channels[0].dy;
  rm.c_torque = pa.c_torque * T1 - ct2 * X;
  rm.e_torque = pa.e_torque - ct2.dot(Y);
  rm.d_torque = pa.c_torque.dot(x_ss) - ct2.dot(Fz);
  rm.x_op = VectorXd::Zero(r);
  rm.u_op = u_ss;
  return rm;
}

namespace {
class PlantSource : public TrajectorySource {
 public:
  PlantSource(const plant::Model& m, const plant::SimOptions& so, const Scaling& s,
              const VectorXd& x_ss, double u_ss, const Eigen::Vector2d& y_ss)
      : model_(m), sim_(model_, so), s_(s), x_ss_(x_ss), u_ss_(u_ss), y_ss_(y_ss) {
    model_.drive.slew_limit = 1e12;  // the command never moves, but never rate-limit it
  }
  int states() const override { return static_cast<int>(x_ss_.size()); }
  int outputs() const override { return 2; }
  bool run(const VectorXd& dx0, const std::vector<double>& t, MatrixXd* dX, MatrixXd& dY,
           VectorXd& xe) override {
    const long N = static_cast<long>(t.size()), n = x_ss_.size();
    const VectorXd x0 = x_ss_ + s_.x.cwiseProduct(dx0);
    sim_.reset(plant::from_thesis_order(model_, x0), u_ss_);
    if (dX) dX->resize(n, N);
    dY.resize(2, N);
    for (long k = 0; k < N; ++k) {
      if (k > 0 && sim_.step(t[static_cast<size_t>(k)] - t[static_cast<size_t>(k - 1)], u_ss_) !=
                       plant::SimStatus::Ok)
        return false;
      const VectorXd x = plant::to_thesis_order(model_, sim_.state());
      xe = (x - x_ss_).cwiseQuotient(s_.x);
      if (!xe.allFinite() || xe.cwiseAbs().maxCoeff() > 1e6) return false;
      if (dX) dX->col(k) = xe;
      dY(0, k) = (sim_.outputs().bit_speed - y_ss_(0)) / s_.y(0);
      dY(1, k) = (sim_.outputs().surface_torque - y_ss_(1)) / s_.y(1);
    }
    return true;
  }

 private:
  plant::Model model_;  // a copy: the simulator keeps a reference to it
  plant::Simulator sim_;
  Scaling s_;
  VectorXd x_ss_;
  double u_ss_;
  Eigen::Vector2d y_ss_;
};

}  // namespace

SourceFactory plant_source(const plant::Model& m, const plant::SimOptions& so, const Scaling& s,
                           const VectorXd& x_ss, double u_ss, const Eigen::Vector2d& y_ss) {
  return [=, &m]() -> std::unique_ptr<TrajectorySource> {
    return std::make_unique<PlantSource>(m, so, s, x_ss, u_ss, y_ss);
  };
}

}  // namespace stickslip::reduction
