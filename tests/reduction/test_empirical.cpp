// Empirical Gramians: equal to the Lyapunov ones on the linearized 86-state string (simulated by
// the plant library's CVODE simulator), and thesis Example 3.2 (a nonlinear 2-state system).
#include <catch2/catch.hpp>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/linearize.hpp"
#include "stickslip/reduction/balance.hpp"
#include "stickslip/reduction/empirical.hpp"
#include "stickslip/reduction/plant_reduce.hpp"
#include "stickslip/reduction/validate.hpp"

using namespace stickslip;
using namespace stickslip::reduction;
using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST_CASE("empirical Gramians of the linearized thesis string equal the Lyapunov Gramians") {
  const ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_TEST_DATA) + "/../config/thesis-1200m.toml");
  plant::Model m = plant::load_model(doc.root());
  const plant::SimOptions so = plant::load_sim_options(doc.root());
  const double w = 10;
  // a linear bit law with the slope of the nonlinear one at w: the plant becomes linear
  const double slope = m.nominal.bit.slope(w);
  m.nominal.bit = plant::FrictionLaw{};
  m.nominal.bit.D = slope;  // T = D w with omega1 = inf
  const plant::LinearModel lin = plant::linearize(m, m.nominal, w);
  const Scaling sc = make_scaling(m, m.nominal, w);
  const MatrixXd Sx = sc.x.asDiagonal(), Sxi = sc.x.cwiseInverse().asDiagonal();
  const MatrixXd At = Sxi * lin.A * Sx, Ct = sc.y.cwiseInverse().asDiagonal() * lin.C * Sx;
  const VectorXd Bt = Sxi * lin.B.col(0) * sc.u;
  const MatrixXd Wc = controllability_gramian(At, Bt), Wo = observability_gramian(At, Ct);
  EmpiricalOptions o;
  o.sizes = {0.02};
  o.horizon = 2.0;
  o.tail_A = &At;
  o.tail_C = &Ct;
  const EmpiricalGramians g =
      empirical_gramians(plant_source(m, so, sc, lin.x0, w, lin.y0), Bt, o);
  const MatrixXd Ec = g.Wc({0}), Eo = g.Wo({0});
  INFO("Wc rel err " << (Ec - Wc).norm() / Wc.norm() << ", Wo rel err " << (Eo - Wo).norm() / Wo.norm());
  CHECK((Ec - Wc).norm() / Wc.norm() < 5e-3);
  CHECK((Eo - Wo).norm() / Wo.norm() < 5e-3);
  const Balancing be = balance(Ec, Eo), bl = balance(Wc, Wo);
  for (int i = 0; i < 6; ++i) CHECK(be.sigma(i) == Approx(bl.sigma(i)).epsilon(1e-2));
  CHECK(g.simulations == 2 * 87);
}

namespace {
VectorXd f32(const VectorXd& x, double u) {
  VectorXd f(2);
  f << -x(0) * x(1) - x(0) + u, x(0) * x(0) - x(1);
  return f;
}
VectorXd h32(const VectorXd& x) { return x.head(1); }
}  // namespace

TEST_CASE("Example 3.2: a stable 1-state model close to the full one on a 10 % input step") {
  // steady state at u = 1: x1^3 + x1 = 1, x2 = x1^2
  double x1 = 0.7;
  for (int i = 0; i < 50; ++i) x1 -= (x1 * x1 * x1 + x1 - 1) / (3 * x1 * x1 + 1);
  VectorXd xs(2);
  xs << x1, x1 * x1;
  const double us = 1;
  REQUIRE(f32(xs, us).norm() < 1e-12);
  // thesis scaling: x = Tx xt, u = Tu ut
  const VectorXd Tx = xs;
  auto ft = [&](const VectorXd& xt, double ut) -> VectorXd {
    return f32(Tx.cwiseProduct(xt), us * ut).cwiseQuotient(Tx);
  };
  auto ht = [&](const VectorXd& xt) -> VectorXd { return h32(Tx.cwiseProduct(xt)); };
  const VectorXd xst = VectorXd::Ones(2);
  VectorXd bt(2);
  bt << us / Tx(0), 0;  // df/du, scaled
  EmpiricalOptions o;
  o.sizes = {0.1};  // one small size, two directions (as in the thesis)
  o.horizon = 30;
  o.dt_min = 1e-3;
  o.dt_max = 0.01;
  const EmpiricalGramians g = empirical_gramians(function_source(ft, ht, xst, 1.0), bt, o);
  const Balancing b = balance(g.Wc({0}), g.Wo({0}));
  REQUIRE(b.rank == 2);
  CHECK(b.sigma(0) > 3 * b.sigma(1));  // one dominant state
  const VectorXd T1 = b.T.col(0);
  const Eigen::RowVectorXd W1 = b.Tinv.row(0);
  // truncation (eq. 3.23) and residualization (xbar2' = 0, solved by Newton at every call)
  const VectorXd T2 = b.T.col(1);
  const Eigen::RowVectorXd W2 = b.Tinv.row(1);
  auto z2_of = [&](double z, double ut) {
    double z2 = 0;
    for (int i = 0; i < 30; ++i) {
      const double gz = W2.dot(ft(xst + T1 * z + T2 * z2, ut));
      const double dg = (W2.dot(ft(xst + T1 * z + T2 * (z2 + 1e-7), ut)) - gz) / 1e-7;
      z2 -= gz / dg;
    }
    return z2;
  };
  auto fr = [&](double z, double ut) { return W1.dot(ft(xst + T1 * z, ut)); };
  auto fres = [&](double z, double ut) { return W1.dot(ft(xst + T1 * z + T2 * z2_of(z, ut), ut)); };
  // stable: d/dz of the reduced rhs at its equilibrium (z = 0 at u = 1)
  CHECK(std::abs(fr(0, 1.0)) < 1e-12);
  CHECK((fr(1e-6, 1.0) - fr(-1e-6, 1.0)) / 2e-6 < 0);
  // 10 % step in u; RK4 for both
  const double dt = 0.001;
  VectorXd x = xst;
  double z = 0, zs = 0;
  std::vector<double> yf, yr, ys;
  for (int k = 0; k < 15000; ++k) {
    const double ut = 1.1;
    auto step = [&](auto&& fn, auto s) -> decltype(s) {
      using S = decltype(s);
      const S k1 = fn(s, ut), k2 = fn(S(s + 0.5 * dt * k1), ut), k3 = fn(S(s + 0.5 * dt * k2), ut),
              k4 = fn(S(s + dt * k3), ut);
      return S(s + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4));
    };
    x = step(ft, x);
    z = step(fr, z);
    zs = step(fres, zs);
    yf.push_back(ht(x)(0));
    yr.push_back(ht(xst + T1 * z)(0));
    ys.push_back(ht(xst + T1 * zs + T2 * z2_of(zs, ut))(0));
  }
  const double dy_full = yf.back() - xs(0), err_end = std::abs(yr.back() - yf.back());
  const double err_res = std::abs(ys.back() - yf.back());
  std::vector<double> df, dr, ds;  // deviations from the start
  for (size_t k = 0; k < yf.size(); ++k) {
    df.push_back(yf[k] - xs(0));
    dr.push_back(yr[k] - xs(0));
    ds.push_back(ys[k] - xs(0));
  }
  double max_dev = 0;
  for (size_t k = 0; k < yf.size(); ++k) max_dev = std::max(max_dev, std::abs(yr[k] - yf[k]));
  INFO("full dy " << dy_full << ", truncated: end error " << err_end << ", max error " << max_dev
                  << "; residualized: end error " << err_res << ", fit " << nrmse_fit(df, ds));
  CHECK(dy_full > 0.03);
  // truncation: the thesis's Fig. 3.5, some dynamics lost and a steady-state error, but close
  CHECK(err_end < 0.35 * dy_full);
  CHECK(max_dev < 0.4 * dy_full);
  // residualization keeps the steady state
  CHECK(err_res < 0.02 * dy_full);
  CHECK(nrmse_fit(df, ds) > 45.0);  // measured 52.5 %: the fast state answers instantly
}
