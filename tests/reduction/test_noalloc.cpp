// The reduced model's evaluation (rhs, Jacobian, outputs) allocates nothing: the shared
// allocation guard (counting operator new and malloc) must stay at zero across the calls.
#include <catch2/catch.hpp>

#include <cmath>

#include "alloc_guard.hpp"
#include "stickslip/model/reduced_dynamics.hpp"

using namespace stickslip::model;

TEST_CASE("reduced dynamics: rhs, Jacobian and outputs allocate nothing") {
  const int r = 10;
  ReducedModel m;
  m.A = Eigen::MatrixXd::Random(r, r);
  m.B = Eigen::VectorXd::Random(r);
  m.f0 = Eigen::VectorXd::Random(r);
  m.c_bit = Eigen::RowVectorXd::Random(r);
  m.c_torque = Eigen::RowVectorXd::Random(r);
  m.e_torque = 974;
  for (int c = 0; c < 3; ++c) {
    FrictionChannel ch;
    ch.E = Eigen::VectorXd::Random(r);
    ch.cy = Eigen::RowVectorXd::Random(r);
    ch.du = 0.1 * c;
    ch.dy = 10;
    ch.g_torque = 0.5 * c;
    ch.law.mu = 0.1;
    ch.law.normal = 1e5;
    ch.law.radius = 0.1;
    ch.law.p = 1.5;
    ch.law.omega0 = 0.55;
    ch.law.D = -0.28;
    ch.law.omega1 = 31.4;
    m.channels.push_back(ch);
  }
  Eigen::VectorXd x = Eigen::VectorXd::Random(r), xd(r), Ju(r);
  Eigen::MatrixXd Jx(r, r);
  double acc = 0;
  std::size_t allocs = 0;
  {
  stickslip::test::AllocGuard guard;
  for (int k = 0; k < 1000; ++k) {
    const double u = 10 + 0.001 * k;
    rhs(m, x, u, xd);
    jacobian(m, x, u, Jx, Ju);
    jacobian(m, x, Jx, Ju);
    acc += bit_speed(m, x, u) + bit_speed(m, x) + surface_torque(m, x, u) + xd(0) + Jx(0, 0) + Ju(0);
  }
  allocs = guard.count();
  }
  CHECK(allocs == 0);
  CHECK(std::isfinite(acc));
  // the counter works
  {
    stickslip::test::AllocGuard guard;
    void* p = ::operator new(32);  // a direct call: never elided
    ::operator delete(p);
    CHECK(guard.count() == 1);
  }
}

TEST_CASE("reduced dynamics: the Jacobian matches finite differences") {
  const int r = 4;
  ReducedModel m;
  m.A = Eigen::MatrixXd::Random(r, r);
  m.B = Eigen::VectorXd::Random(r);
  m.f0 = Eigen::VectorXd::Random(r);
  m.c_bit = Eigen::RowVectorXd::Random(r);
  m.c_torque = Eigen::RowVectorXd::Random(r);
  FrictionChannel ch;
  ch.E = Eigen::VectorXd::Random(r);
  ch.cy = Eigen::RowVectorXd::Random(r);
  ch.du = 0.3;
  ch.dy = 5;
  ch.law.mu = 0.1;
  ch.law.normal = 1e4;
  ch.law.radius = 0.1;
  ch.law.p = 1.5;
  ch.law.omega0 = 0.55;
  m.channels.push_back(ch);
  Eigen::VectorXd x = Eigen::VectorXd::Random(r), f0(r), f1(r), Ju(r);
  Eigen::MatrixXd J(r, r);
  const double u = 3;
  jacobian(m, x, u, J, Ju);
  rhs(m, x, u, f0);
  for (int i = 0; i < r; ++i) {
    Eigen::VectorXd xp = x;
    xp(i) += 1e-7;
    rhs(m, xp, u, f1);
    CHECK(((f1 - f0) / 1e-7 - J.col(i)).norm() < 1e-4 * (1 + J.norm()));
  }
  rhs(m, x, u + 1e-7, f1);
  CHECK(((f1 - f0) / 1e-7 - Ju).norm() < 1e-4 * (1 + Ju.norm()));
}
