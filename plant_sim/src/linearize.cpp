#include "stickslip/plant/linearize.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "stickslip/plant/dynamics.hpp"

namespace stickslip::plant {

Eigen::VectorXd to_thesis_order(const Model& m, const double* x) {
  const Layout L = Layout::of(m);
  Eigen::VectorXd out(L.size());
  for (int s = 0; s < L.size(); ++s) out(L.thesis_index(s)) = x[s];
  return out;
}

std::vector<double> from_thesis_order(const Model& m, const Eigen::VectorXd& x) {
  const Layout L = Layout::of(m);
  std::vector<double> out(L.size());
  for (int s = 0; s < L.size(); ++s) out[s] = x(L.thesis_index(s));
  return out;
}

LinearModel linearize(const Model& m, const Params& p, double omega) {
  const Layout L = Layout::of(m);
  const int n = L.size();
  const std::vector<double> xs = steady_state(m, p, omega);
  const Input in{omega, 0.0};
  LinearModel lm;
  lm.A = Eigen::MatrixXd::Zero(n, n);
  lm.B = Eigen::MatrixXd::Zero(n, 1);
  jacobian(
      m, p, xs.data(), in,
      [&](int r, int c, double v) { lm.A(L.thesis_index(r), L.thesis_index(c)) += v; },
      [&](int r, double v) { lm.B(L.thesis_index(r), 0) += v; });
  lm.C = Eigen::MatrixXd::Zero(2, n);
  lm.D = Eigen::MatrixXd::Zero(2, 1);
  lm.C(0, L.thesis_index(L.w(L.n - 1))) = 1.0;
  // surface torque = c0 (w_top - w0) + k0 phi0
  lm.C(1, L.thesis_index(L.w(0))) = -m.c[0];
  lm.C(1, L.thesis_index(L.phi(0))) = m.k[0];
  if (m.has_drive())
    lm.C(1, L.thesis_index(L.w_td())) = m.c[0];
  else
    lm.D(1, 0) = m.c[0];
  lm.x0 = to_thesis_order(m, xs.data());
  lm.u0 = omega;
  const Outputs o = outputs(m, p, xs.data(), in);
  lm.y0 << o.bit_speed, o.surface_torque;
  return lm;
}

double Mode::period() const { return 2.0 * std::numbers::pi / frequency; }

std::vector<Mode> modes(const Eigen::MatrixXd& A) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  std::vector<Mode> out;
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    const auto l = es.eigenvalues()(i);
    if (l.imag() > 1e-9) out.push_back({l.imag(), -l.real() / std::abs(l)});
  }
  std::sort(out.begin(), out.end(), [](auto a, auto b) { return a.frequency < b.frequency; });
  return out;
}

std::vector<double> fixed_top_frequencies(const Model& m) {
  const int n = m.elements();
  // K: spring i joins element i-1 (or the fixed top) to element i.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    K(i, i) += m.k[i];
    if (i + 1 < n) {
      K(i, i) += m.k[i + 1];
      K(i, i + 1) -= m.k[i + 1];
      K(i + 1, i) -= m.k[i + 1];
    }
  }
  Eigen::VectorXd jinv_sqrt(n);
  for (int i = 0; i < n; ++i) jinv_sqrt(i) = 1.0 / std::sqrt(m.j[i]);
  const Eigen::MatrixXd S = jinv_sqrt.asDiagonal() * K * jinv_sqrt.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S, Eigen::EigenvaluesOnly);
  std::vector<double> f;
  for (int i = 0; i < n; ++i) f.push_back(std::sqrt(std::max(0.0, es.eigenvalues()(i))));
  return f;
}

}  // namespace stickslip::plant
