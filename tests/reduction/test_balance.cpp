// Thesis Example 3.1 (section 3.1): Lyapunov Gramians, Hankel singular values, the balancing
// transformation and the DC gains of truncated models, to the printed digits.
#include <catch2/catch.hpp>

#include "stickslip/common/error.hpp"
#include "stickslip/reduction/balance.hpp"
#include "stickslip/reduction/empirical.hpp"

using namespace stickslip::reduction;
using Eigen::MatrixXd;

namespace {
StateSpace example31() {
  const double k1 = 1, k2 = 1, k3 = 10, j1 = 5, j2 = 5, j3 = 10, d1 = 0.5, d2 = 0.5, d3 = 1, mu = 0.5,
               mub = 10;
  StateSpace s;
  s.A = MatrixXd::Zero(6, 6);
  s.A.row(0) << -(d1 + d2 + mu) / j1, d2 / j1, 0, k1 / j1, -k2 / j1, 0;
  s.A.row(1) << d2 / j2, -(d2 + d3 + mu) / j2, d3 / j2, 0, k2 / j2, -k3 / j2;
  s.A.row(2) << 0, d3 / j3, -(d3 + mu + mub) / j3, 0, 0, k3 / j3;
  s.A.row(3) << -1, 0, 0, 0, 0, 0;
  s.A.row(4) << 1, -1, 0, 0, 0, 0;
  s.A.row(5) << 0, 1, -1, 0, 0, 0;
  s.B = MatrixXd::Zero(6, 1);
  s.B(0, 0) = d1 / j1;
  s.B(3, 0) = 1;
  s.C = MatrixXd::Zero(1, 6);
  s.C(0, 2) = 1;
  s.D = MatrixXd::Zero(1, 1);
  return s;
}
void require_close(const MatrixXd& a, const MatrixXd& b, double tol) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  INFO("got\n" << a << "\nexpected\n" << b);
  REQUIRE((a - b).cwiseAbs().maxCoeff() <= tol);
}
}  // namespace

TEST_CASE("Example 3.1: the system matrix as printed") {
  const StateSpace s = example31();
  MatrixXd A(6, 6);
  A << -0.3, 0.1, 0, 0.2, -0.2, 0, 0.1, -0.4, 0.2, 0, 0.2, -2, 0, 0.1, -1.15, 0, 0, 1, -1, 0, 0, 0, 0,
      0, 1, -1, 0, 0, 0, 0, 0, 1, -1, 0, 0, 0;
  require_close(s.A, A, 1e-12);
}

TEST_CASE("Example 3.1: Gramians, Hankel singular values, T and DC gains") {
  const StateSpace s = example31();
  const MatrixXd Wc = controllability_gramian(s.A, s.B);
  const MatrixXd Wo = observability_gramian(s.A, s.C);
  MatrixXd Wc_printed(6, 6), Wo_printed(6, 6);
  Wc_printed << 0.1832, 0.0294, 0.0134, 0.5000, 0.2648, 0.0249,  //
      0.0294, 0.0239, 0.0232, 0.2352, 0.2648, 0.0255,            //
      0.0134, 0.0232, 0.0242, 0.2102, 0.2643, 0.0255,            //
      0.5000, 0.2352, 0.2102, 3.5220, 2.4734, 0.2316,            //
      0.2648, 0.2648, 0.2643, 2.4734, 2.9777, 0.2872,            //
      0.0249, 0.0255, 0.0255, 0.2316, 0.2872, 0.0278;
  Wo_printed << 0.0258, 0.0118, 0.0242, 0.0000, 0.0066, -0.0137,  //
      0.0118, 0.1045, 0.0641, -0.0066, 0.0066, 0.0408,            //
      0.0242, 0.0641, 0.3750, -0.0104, 0.0022, 0.0815,            //
      0.0000, -0.0066, -0.0104, 0.0239, 0.0194, 0.0155,           //
      0.0066, 0.0066, 0.0022, 0.0194, 0.0235, 0.0067,             //
      -0.0137, 0.0408, 0.0815, 0.0155, 0.0067, 0.1612;
  require_close(Wc, Wc_printed, 0.5e-4 + 1e-9);
  require_close(Wo, Wo_printed, 0.5e-4 + 1e-9);

  // residuals of the Lyapunov equations, and the Kronecker reference
  REQUIRE((s.A * Wc + Wc * s.A.transpose() + s.B * s.B.transpose()).norm() < 1e-12);
  require_close(Wc, lyapunov_kronecker(s.A, s.B * s.B.transpose()), 1e-12);
  require_close(Wo, lyapunov_kronecker(s.A.transpose(), s.C.transpose() * s.C), 1e-12);

  const Balancing b = balance(Wc, Wo);
  const double hsv[] = {0.5326, 0.0812, 0.0494, 0.0023, 0.0022, 0.0009};
  REQUIRE(b.rank == 6);
  for (int i = 0; i < 6; ++i) CHECK(b.sigma(i) == Approx(hsv[i]).margin(0.5e-4));
  // sqrt(eig(Wc Wo)) gives the same values
  Eigen::EigenSolver<MatrixXd> es(Wc * Wo);
  std::vector<double> ev;
  for (int i = 0; i < 6; ++i) ev.push_back(std::sqrt(es.eigenvalues()(i).real()));
  std::sort(ev.rbegin(), ev.rend());
  for (int i = 0; i < 6; ++i) CHECK(ev[static_cast<size_t>(i)] == Approx(b.sigma(i)).epsilon(1e-6));

  // the printed T (x = T xbar), column signs are not unique (SVD)
  MatrixXd T_printed(6, 6);
  T_printed << -0.3106, 0.7341, -1.3344, -0.1199, 0.1155, 0.0252,  //
      -0.2045, -0.1316, -0.0522, 0.1518, 0.0939, -0.0366,          //
      -0.1941, -0.2131, 0.0918, -0.0361, -0.0027, -0.0448,         //
      -2.3994, 2.3287, 0.5446, 0.0812, 0.3998, -0.2276,            //
      -2.2333, -1.9802, -0.2062, -0.0096, -0.4961, 0.1861,         //
      -0.2129, -0.2093, -0.0325, -0.0707, 0.0416, 0.0803;
  MatrixXd T = b.T;
  for (int c = 0; c < 6; ++c)
    if (T.col(c).dot(T_printed.col(c)) < 0) T.col(c) *= -1;
  require_close(T, T_printed, 0.5e-4 + 1e-6);
  require_close(b.Tinv * b.T, MatrixXd::Identity(6, 6), 1e-10);

  // balanced: both Gramians equal diag(sigma)
  const MatrixXd Wcb = b.Tinv * Wc * b.Tinv.transpose(), Wob = b.T.transpose() * Wo * b.T;
  require_close(Wcb, MatrixXd(b.sigma.asDiagonal()), 1e-10);
  require_close(Wob, MatrixXd(b.sigma.asDiagonal()), 1e-10);

  // the balanced A11 (scalar) as printed: -0.0354, B1 = C1 = -0.1941 (up to the sign of x1)
  const StateSpace bs = transform(s, b);
  CHECK(bs.A(0, 0) == Approx(-0.0354).margin(0.5e-4));
  CHECK(std::abs(bs.B(0, 0)) == Approx(0.1941).margin(0.5e-4));
  CHECK(std::abs(bs.C(0, 0)) == Approx(0.1941).margin(0.5e-4));

  // DC gains relative to the full model: 1.065 (1 state), 0.903 (2), 1.006 (4)
  const double g = dc_gain(s)(0, 0);
  CHECK(dc_gain(truncate(bs, 1))(0, 0) / g == Approx(1.065).margin(0.5e-3));
  CHECK(dc_gain(truncate(bs, 2))(0, 0) / g == Approx(0.903).margin(0.5e-3));
  CHECK(dc_gain(truncate(bs, 4))(0, 0) / g == Approx(1.006).margin(0.5e-3));
  // residualization keeps the DC gain
  for (int r = 1; r <= 5; ++r) CHECK(dc_gain(residualize(bs, r))(0, 0) / g == Approx(1.0).epsilon(1e-9));
}

TEST_CASE("Example 3.1: empirical Gramians equal the Lyapunov ones for a linear system") {
  const StateSpace s = example31();
  const MatrixXd Wc = controllability_gramian(s.A, s.B), Wo = observability_gramian(s.A, s.C);
  EmpiricalOptions o;
  o.sizes = {0.1, 1.0, 3.0};
  o.horizon = 60;
  o.dt_min = 1e-3;
  o.dt_max = 0.02;
  o.threads = 2;
  SECTION("with tail closure") {
    o.tail_A = &s.A;
    o.tail_C = &s.C;
    const EmpiricalGramians g = empirical_gramians(linear_source(s.A, s.C), s.B.col(0), o);
    REQUIRE(g.simulations == 3 * 2 * 7);
    const MatrixXd Ec = g.Wc({0, 1, 2}), Eo = g.Wo({0, 1, 2});
    // trapezoid quadrature on the sampled trajectories: 1e-3 at dt_max = 0.02 s
    CHECK((Ec - Wc).norm() / Wc.norm() < 1e-3);
    CHECK((Eo - Wo).norm() / Wo.norm() < 1e-3);
    const Balancing b = balance(Ec, Eo);
    CHECK(b.sigma(0) == Approx(0.5326).margin(0.5e-4));
    CHECK(b.sigma(5) == Approx(0.0009).margin(0.5e-4));
  }
  SECTION("without, over a long horizon") {
    o.horizon = 400;
    o.dt_max = 0.05;
    const EmpiricalGramians g = empirical_gramians(linear_source(s.A, s.C), s.B.col(0), o);
    CHECK((g.Wc({1}) - Wc).norm() / Wc.norm() < 1e-3);
    CHECK((g.Wo({1}) - Wo).norm() / Wo.norm() < 1e-3);
  }
}

TEST_CASE("Bartels-Stewart agrees with the Kronecker solve on random stable systems") {
  std::srand(7);
  for (int n : {1, 3, 8, 20}) {
    MatrixXd A = MatrixXd::Random(n, n);
    A -= (std::abs(Eigen::EigenSolver<MatrixXd>(A).eigenvalues().real().maxCoeff()) + 0.5) *
         MatrixXd::Identity(n, n);
    const MatrixXd Bq = MatrixXd::Random(n, 2), Q = Bq * Bq.transpose();
    const MatrixXd X = lyapunov(A, Q);
    CHECK((A * X + X * A.transpose() + Q).norm() < 1e-10 * (1 + Q.norm()));
    CHECK((X - lyapunov_kronecker(A, Q)).norm() < 1e-9 * (1 + X.norm()));
  }
}

TEST_CASE("A Gramian that is not positive semidefinite is refused with a clear message") {
  MatrixXd W = MatrixXd::Identity(3, 3);
  MatrixXd bad = W;
  bad(2, 2) = -1;
  REQUIRE_THROWS_AS(balance(bad, W, "test Gramian"), stickslip::InputError);
  try {
    balance(W, bad, "test Gramian");
  } catch (const stickslip::InputError& e) {
    CHECK(std::string(e.what()).find("not positive semidefinite") != std::string::npos);
    CHECK(std::string(e.what()).find("observability") != std::string::npos);
  }
  MatrixXd nan = W;
  nan(0, 1) = NAN;
  REQUIRE_THROWS_AS(balance(nan, W), stickslip::InputError);
  REQUIRE_THROWS_AS(balance(MatrixXd::Zero(3, 3), W), stickslip::InputError);
}

TEST_CASE("reduce_linear keeps unstable modes and balances the stable part") {
  StateSpace s = example31();
  s.A(2, 2) = 0.05;  // make it unstable
  REQUIRE(max_real_eig(s.A) > 0);
  Eigen::VectorXd h;
  int unstable = 0;
  const StateSpace r = reduce_linear(s, 4, &h, &unstable);
  CHECK(unstable >= 1);
  CHECK(r.order() == 4);
  CHECK(max_real_eig(r.A) == Approx(max_real_eig(s.A)).epsilon(1e-6));
  REQUIRE_THROWS_AS(reduce_linear(s, unstable - 1 > 0 ? unstable - 1 : 0, &h, &unstable), stickslip::InputError);
}
