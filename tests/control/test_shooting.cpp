// The fixed-size shooting kernels compute what the dynamic-size one computes (cost and exact
// gradient by the adjoint, also against central differences), for every instantiated shape,
// with the residualized terms, the hold segment and the torque penalty active; and neither
// allocates in evaluate().
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

#include "alloc_guard.hpp"
#include "small_model.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/control/predictor.hpp"
#include "stickslip/control/shooting.hpp"

using namespace stickslip;
using namespace stickslip::control;
using stickslip::test::AllocGuard;

namespace {

// A synthetic stable r-state model with every term of a residualized one (du, e_bit, g_torque)
// and the small string's bit friction law: the kernels only need consistent sizes.
model::ReducedModel synthetic(int r) {
  const auto ref = control::test::residualized_small_model();
  model::ReducedModel m;
  m.A = -3.0 * Eigen::MatrixXd::Identity(r, r);
  for (int i = 0; i + 1 < r; ++i) {
    m.A(i, i + 1) = 2.0;
    m.A(i + 1, i) = -2.0;
  }
  m.B = Eigen::VectorXd::LinSpaced(r, 1.0, 2.0);
  m.f0 = -7.0 * m.B;
  m.c_bit = Eigen::RowVectorXd::LinSpaced(r, 0.5, -0.2);
  m.e_bit = 0.05;
  m.d_bit = 7.0;
  m.c_torque = Eigen::RowVectorXd::LinSpaced(r, 300.0, 100.0);
  m.e_torque = 900.0;
  m.d_torque = 1600.0;
  model::FrictionChannel c = ref.channels[0];
  c.E = Eigen::VectorXd::LinSpaced(r, -2e-3, 1e-3);
  c.cy = m.c_bit;
  c.du = 0.05;
  c.dy = 7.0;
  c.g_torque = 0.04;
  m.channels = {c};
  m.x_op = Eigen::VectorXd::Zero(r);
  m.u_op = 7.0;
  return m;
}

ShootingProblem problem(int moves, double hold, const model::ReducedModel& m) {
  ShootingProblem pb;
  pb.blocks.assign(static_cast<std::size_t>(moves), 0.3);
  if (hold > 0) pb.blocks.back() = 0.3;
  const double hb = std::min(0.01, 1.0 / spectral_radius(m));
  auto seg = [&](double len) {
    const int k = std::max(1, static_cast<int>(std::ceil(len / hb)));
    pb.steps.push_back(k);
    pb.h.push_back(len / k);
    pb.horizon += len;
  };
  for (double b : pb.blocks) seg(b);
  if (hold > 0) seg(hold);
  pb.q = 1.0;
  pb.r_du = 0.05;
  pb.band = 0.05;  // narrow: the band hinge is active on part of the prediction
  pb.rho_band = 100;
  pb.rho_torque = 1e-4;
  pb.torque_max = 8500;  // T runs 7860-9830 N m in these tests: the hinge is on at ~half the steps
  pb.q_torque = 1e-5;    // the torque term (torque_ref below is off the prediction)
  pb.q_wave = 2e-5;      // the downward wave: depends on u directly as well
  pb.z_wave = 339.3;
  return pb;
}

// The start every kernel comparison uses: off the operating point, with a disturbance, a bias
// and a torque reference away from the prediction, towards 9 rad/s from the 7 in force; the
// tests of single cost terms start at the speed in force without disturbance or bias.
ShootingStart test_start(const Eigen::VectorXd& x0, double target = 9.0, double disturbance = 40,
                         double bias = 0.2) {
  ShootingStart st;
  st.x0 = &x0;
  st.disturbance = disturbance;
  st.bias = bias;
  st.target = target;
  st.u_prev = 7.0;
  st.torque_ref = 1800.0;
  return st;
}

// The operating point with state 1 moved by 0.4: where the cost terms the tests of single terms
// switch on and off all act.
Eigen::VectorXd off_operating_point(const model::ReducedModel& m) {
  Eigen::VectorXd x0 = m.x_op;
  x0(1) += 0.4;
  return x0;
}

// The fixed-size kernel for pb against the dynamic one (cost and gradient), the cost without a
// gradient against the cost with it, and the gradient against central differences (both
// kernels come from one template: a logic error would be shared). Returns the cost.
double check_kernel_pair(const model::ReducedModel& m, const ShootingProblem& pb,
                         const std::vector<double>& p, const ShootingStart& st) {
  auto fixed = make_shooting_cost(m, pb);
  auto dyn = make_shooting_cost(m, pb, KernelChoice::kDynamic);
  std::vector<double> gf(p.size()), gd(p.size());
  const double Jf = fixed->evaluate(p.data(), gf.data(), st);
  const double Jd = dyn->evaluate(p.data(), gd.data(), st);
  REQUIRE(std::isfinite(Jd));
  CHECK(Jf == Approx(Jd).epsilon(1e-12));
  for (std::size_t j = 0; j < p.size(); ++j) CHECK(gf[j] == Approx(gd[j]).epsilon(1e-10).margin(1e-14));
  CHECK(fixed->evaluate(p.data(), nullptr, st) == Approx(Jf).epsilon(1e-14));
  double gn = 0;
  for (std::size_t j = 0; j < p.size(); ++j) {
    auto q = p;
    q[j] += 1e-5;
    const double fp = fixed->evaluate(q.data(), nullptr, st);
    q[j] -= 2e-5;
    const double fm = fixed->evaluate(q.data(), nullptr, st);
    CHECK(gf[j] == Approx((fp - fm) / 2e-5).epsilon(1e-5).margin(1e-8));
    gn += gf[j] * gf[j];
  }
  CHECK(gn > 1e-6);  // not trivially zero (else equality proves little)
  return Jf;
}

// |J_rosenbrock - J_rk4| with every segment's steps multiplied by f: the same steps for both,
// so the cost's sum over the step ends is the same quadrature and the difference is the
// integrators' (RK4's own error is O(h^4)).
double integrator_gap(const model::ReducedModel& m, const ShootingProblem& base,
                      const std::vector<double>& p, const ShootingStart& st, int f) {
  ShootingProblem q = base;
  for (std::size_t k = 0; k < q.steps.size(); ++k) {
    q.steps[k] *= f;
    q.h[k] /= f;
  }
  q.integrator = Integrator::kRosenbrock;
  const double a = make_shooting_cost(m, q)->evaluate(p.data(), nullptr, st);
  q.integrator = Integrator::kRk4;
  return std::abs(a - make_shooting_cost(m, q)->evaluate(p.data(), nullptr, st));
}

void check_second_order(const model::ReducedModel& m, const ShootingProblem& base,
                        const std::vector<double>& p, const ShootingStart& st) {
  const double d1 = integrator_gap(m, base, p, st, 1), d2 = integrator_gap(m, base, p, st, 2),
               d4 = integrator_gap(m, base, p, st, 4);
  INFO("|J_ros - J_rk4| at h, h/2, h/4: " << d1 << " " << d2 << " " << d4);
  REQUIRE(d1 > 0);
  CHECK(d1 / d2 == Approx(4).epsilon(0.3));
  CHECK(d2 / d4 == Approx(4).epsilon(0.3));
}

}  // namespace

TEST_CASE("fixed-size shooting kernels equal the dynamic one", "[nmpc][shooting]") {
  for (int r : {2, 3, 4, 5, 6, 7, 8}) {  // every order commissioning picks by default
    const auto m = synthetic(r);
    for (int moves : {1, 3, 5, 8}) {
      for (double hold : {0.0, 0.4}) {
        const ShootingProblem pb = problem(moves, hold, m);
        auto fixed = make_shooting_cost(m, pb);
        auto dyn = make_shooting_cost(m, pb, KernelChoice::kDynamic);
        // 1, 3, 5 moves: fixed sizes throughout; any other number: a fixed order only
        const std::string want =
            std::to_string(r) + "x" + (moves == 8 ? std::string("n") : std::to_string(moves));
        CHECK(std::strcmp(fixed->shape(), want.c_str()) == 0);
        CHECK(std::strcmp(dyn->shape(), "dynamic") == 0);
        Eigen::VectorXd x0 = m.x_op;
        x0(0) += 0.3;
        x0(r - 1) -= 0.5;
        std::vector<double> p(static_cast<std::size_t>(moves));
        for (int j = 0; j < moves; ++j) p[static_cast<std::size_t>(j)] = 7.0 + 0.5 * (j + 1);
        INFO("order " << r << " moves " << moves << " hold " << hold);
        check_kernel_pair(m, pb, p, test_start(x0));
      }
    }
  }
}

namespace {

// The cost computed independently: stage-by-stage RK4 of the model (Predictor, model::rhs),
// the outputs and every term of nmpc.hpp's cost written out again. With `grad`, also its exact
// gradient by the Predictor's forward sensitivities (dx/dp through the RK4 stages): an oracle
// for the kernel's adjoint that shares none of its code.
double reference_cost(const model::ReducedModel& m, const ShootingProblem& pb,
                      const std::vector<double>& p, const ShootingStart& st,
                      std::vector<double>* grad = nullptr) {
  const int moves = static_cast<int>(pb.blocks.size());
  Predictor pr(m, grad ? moves : 0);
  Eigen::VectorXd x = *st.x0;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m.order(), moves);
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(moves);
  double J = 0;
  for (std::size_t s = 0; s < pb.steps.size(); ++s) {
    const bool hold = static_cast<int>(s) >= moves;
    const double v0 = hold ? p.back() : (s == 0 ? st.u_prev : p[s - 1]);
    const double v1 = hold ? p.back() : p[s];
    const int k = pb.steps[s];
    const double h = pb.h[s];
    for (int i = 0; i < k; ++i) {
      InputPoint u[3];
      for (int q = 0; q < 3; ++q) {
        const double th = (i + 0.5 * q) / k;
        u[q].u = v0 + (v1 - v0) * th;
        u[q].i0 = hold ? moves - 1 : static_cast<int>(s) - 1;
        u[q].w0 = hold ? 1.0 : 1.0 - th;
        u[q].i1 = hold ? -1 : static_cast<int>(s);
        u[q].w1 = hold ? 0.0 : th;
      }
      pr.step(x, grad ? &S : nullptr, h, st.disturbance, u);
      const double ue = u[2].u;
      Eigen::RowVectorXd due = Eigen::RowVectorXd::Zero(moves);  // d(ue)/dp
      if (u[2].i0 >= 0) due(u[2].i0) += u[2].w0;
      if (u[2].i1 >= 0) due(u[2].i1) += u[2].w1;
      const double e = m.c_bit.dot(x) + m.e_bit * ue + m.d_bit + st.bias - st.target;
      const double over = std::abs(e) - pb.band * std::abs(st.target);
      J += h * (pb.q * e * e + (over > 0 ? pb.rho_band * over * over : 0.0));
      const Eigen::RowVectorXd de = m.c_bit * S + m.e_bit * due;
      g += 2 * h * (pb.q * e + (over > 0 ? pb.rho_band * over * (e > 0 ? 1 : -1) : 0.0)) * de;
      double T = m.c_torque.dot(x) + m.d_torque + m.e_torque * ue;
      Eigen::RowVectorXd dT = m.c_torque * S + m.e_torque * due;
      for (const auto& c : m.channels) {
        const double v = c.cy.dot(x) + c.du * ue + c.dy;
        T += c.g_torque * c.law.torque(v);
        dT += c.g_torque * c.law.slope(v) * (c.cy * S + c.du * due);
      }
      const double ot = T - pb.torque_max;
      if (ot > 0) {
        J += h * pb.rho_torque * ot * ot;
        g += 2 * h * pb.rho_torque * ot * dT;
      }
      J += h * pb.q_torque * st.torque_scale * (T - st.torque_ref) * (T - st.torque_ref);
      g += 2 * h * pb.q_torque * st.torque_scale * (T - st.torque_ref) * dT;
      const double W = T - st.torque_ref + pb.z_wave * (ue - st.target);
      J += h * pb.q_wave * st.wave_scale * W * W;
      g += 2 * h * pb.q_wave * st.wave_scale * W * (dT + pb.z_wave * due);
    }
  }
  J /= pb.horizon;
  g /= pb.horizon;
  double prev = st.u_prev;
  for (int j = 0; j < moves; ++j) {
    const double v = p[static_cast<std::size_t>(j)];
    J += pb.r_du * (v - prev) * (v - prev);
    g(j) += 2 * pb.r_du * (v - prev);
    if (j > 0) g(j - 1) -= 2 * pb.r_du * (v - prev);
    prev = v;
  }
  if (grad) grad->assign(g.data(), g.data() + moves);
  return J;
}

}  // namespace

TEST_CASE("the shooting kernels' affine RK4 is the stage-by-stage RK4", "[nmpc][shooting]") {
  // One bit channel (the fixed kernels), two channels and none (the dynamic kernel, and the
  // linear MPC's fixed kernels).
  auto two = synthetic(4);
  auto wall = two.channels[0];
  wall.E = Eigen::VectorXd::LinSpaced(4, 1e-3, -5e-4);
  wall.cy = Eigen::RowVectorXd::LinSpaced(4, -0.1, 0.3);
  wall.dy = 6.0;
  wall.g_torque = 0.02;
  wall.law.normal *= 0.3;
  two.channels.push_back(wall);
  auto none = synthetic(4);
  none.channels.clear();
  for (const auto& m : {synthetic(2), synthetic(4), synthetic(6), two, none}) {
    for (int moves : {1, 3, 5, 7}) {
      const ShootingProblem pb = problem(moves, 0.4, m);
      for (auto choice : {KernelChoice::kAuto, KernelChoice::kDynamic}) {
        auto cost = make_shooting_cost(m, pb, choice);
        Eigen::VectorXd x0 = m.x_op;
        x0(0) += 0.3;
        const ShootingStart st = test_start(x0);
        std::vector<double> p(static_cast<std::size_t>(moves)), g(p.size());
        for (int j = 0; j < moves; ++j) p[static_cast<std::size_t>(j)] = 7.0 + 0.7 * ((j * 5) % 3);
        INFO("order " << m.order() << " channels " << m.channels.size() << " moves " << moves
                      << " kernel " << cost->shape());
        const double ref = reference_cost(m, pb, p, st);
        CHECK(ref > 1e-3);
        CHECK(cost->evaluate(p.data(), g.data(), st) == Approx(ref).epsilon(1e-11));
        CHECK(cost->evaluate(p.data(), nullptr, st) == Approx(ref).epsilon(1e-11));
        // The gradient against central differences of the reference: covers the cross-channel
        // recurrence of the stage torques (2 channels) and the path without any (0).
        double gn = 0;
        for (std::size_t j = 0; j < p.size(); ++j) {
          auto q = p;
          q[j] += 1e-5;
          const double fp = reference_cost(m, pb, q, st);
          q[j] -= 2e-5;
          const double fm = reference_cost(m, pb, q, st);
          CHECK(g[j] == Approx((fp - fm) / 2e-5).epsilon(1e-5).margin(1e-8));
          gn += g[j] * g[j];
        }
        CHECK(gn > 1e-6);
        // and against the reference's exact gradient (forward sensitivities), much tighter
        std::vector<double> gref;
        reference_cost(m, pb, p, st, &gref);
        for (std::size_t j = 0; j < p.size(); ++j) {
          INFO("move " << j);
          CHECK(g[j] == Approx(gref[j]).epsilon(1e-9).margin(1e-12));
        }
        // and nothing allocates, whatever the shape
        AllocGuard guard;
        cost->evaluate(p.data(), g.data(), st);
        CHECK(guard.count() == 0);
      }
    }
  }
}

namespace {
// One of the two torque terms alone (`other` and rho_torque off) against the same problem
// without it, by both kernel choices: body(cost, cost_off, st, p) at the start of the single-term
// tests (off the operating point, at the speed in force) and knots p.
template <class Body>
void check_term_alone(double ShootingProblem::*term, double ShootingProblem::*other, Body body) {
  const auto m = synthetic(4);
  ShootingProblem pb = problem(3, 0.4, m);
  pb.*other = 0;
  pb.rho_torque = 0;
  REQUIRE(pb.*term > 0);
  ShootingProblem off = pb;
  off.*term = 0;
  for (auto choice : {KernelChoice::kAuto, KernelChoice::kDynamic}) {
    auto cost = make_shooting_cost(m, pb, choice);
    auto cost_off = make_shooting_cost(m, off, choice);
    const Eigen::VectorXd x0 = off_operating_point(m);
    ShootingStart st = test_start(x0, 7.0, 0, 0);
    std::vector<double> p{7.6, 6.8, 7.2};
    body(*cost, *cost_off, st, p);
  }
}
}  // namespace

TEST_CASE("the downward-wave term: its gradient, and wave_scale switching it off",
          "[nmpc][shooting]") {
  // q_torque off, so the wave term's u dependence is what the check sees
  check_term_alone(&ShootingProblem::q_wave, &ShootingProblem::q_torque,
                   [](ShootingCost& cost, ShootingCost& cost_off, ShootingStart& st,
                      const std::vector<double>& p) {
    std::vector<double> g(3), g_off(3);
    const double J = cost.evaluate(p.data(), g.data(), st);
    const double J_off = cost_off.evaluate(p.data(), g_off.data(), st);
    CHECK(J > J_off + 1e-3);  // the term is there
    for (std::size_t j = 0; j < p.size(); ++j) {
      auto q = p;
      q[j] += 1e-5;
      const double fp = cost.evaluate(q.data(), nullptr, st);
      q[j] -= 2e-5;
      const double fm = cost.evaluate(q.data(), nullptr, st);
      CHECK(g[j] == Approx((fp - fm) / 2e-5).epsilon(1e-5).margin(1e-8));
      CHECK(std::abs(g[j] - g_off[j]) > 1e-6);  // and it moves the gradient
    }
    st.wave_scale = 0;  // the pause after a target change
    std::vector<double> g0(3);
    CHECK(cost.evaluate(p.data(), g0.data(), st) == Approx(J_off).epsilon(1e-14));
    for (std::size_t j = 0; j < p.size(); ++j) CHECK(g0[j] == Approx(g_off[j]).epsilon(1e-12));
  });
}

// torque_pause: the NMPC passes torque_scale 0 in the pause after a target change; the cost and
// its gradient are then exactly those of a problem without q_torque.
TEST_CASE("torque_scale switches the q_torque term off", "[nmpc][shooting]") {
  check_term_alone(&ShootingProblem::q_torque, &ShootingProblem::q_wave,
                   [](ShootingCost& cost, ShootingCost& cost_off, ShootingStart& st,
                      const std::vector<double>& p) {
    std::vector<double> g(3), g_off(3), g0(3);
    const double J_off = cost_off.evaluate(p.data(), g_off.data(), st);
    CHECK(cost.evaluate(p.data(), g.data(), st) > J_off + 1e-6);  // the term is there
    st.torque_scale = 0;
    CHECK(cost.evaluate(p.data(), g0.data(), st) == Approx(J_off).epsilon(1e-14));
    for (std::size_t j = 0; j < p.size(); ++j) {
      CHECK(std::abs(g[j] - g_off[j]) > 1e-9);  // it moved the gradient, and is gone
      CHECK(g0[j] == Approx(g_off[j]).epsilon(1e-12));
    }
  });
}

// settle_band: in the pause after a target change the NMPC passes band_scale = settle_band /
// band; the cost and its gradient are then exactly those of a problem with the narrower band.
TEST_CASE("band_scale narrows the band hinge", "[nmpc][shooting]") {
  const auto m = synthetic(4);
  ShootingProblem wide = problem(3, 0.0, m), narrow = wide;
  wide.band = 0.2;
  narrow.band = 0.05;
  auto cw = make_shooting_cost(m, wide);
  auto cn = make_shooting_cost(m, narrow);
  const Eigen::VectorXd x0 = off_operating_point(m);
  ShootingStart st = test_start(x0);
  const std::vector<double> p{7.6, 8.4, 9.0};
  std::vector<double> gw(3), gn(3), gs(3);
  const double Jw = cw->evaluate(p.data(), gw.data(), st);
  const double Jn = cn->evaluate(p.data(), gn.data(), st);
  REQUIRE(Jn > Jw + 1e-3);  // the narrow hinge is on where the wide one is not
  st.band_scale = 0.25;
  CHECK(cw->evaluate(p.data(), gs.data(), st) == Approx(Jn).epsilon(1e-14));
  for (std::size_t j = 0; j < p.size(); ++j) CHECK(gs[j] == Approx(gn[j]).epsilon(1e-12));
}

// SLSQP asks for the gradient at the point it just evaluated without it; the kernel then only
// sweeps back over what the forward pass kept. The result must be exactly that of a fresh
// evaluation, and nothing may be reused once the knots or any part of the start changed (the
// NMPC passes the same x0 vector every time, with new contents).
TEST_CASE("a gradient at the point just evaluated equals a fresh evaluation's, bit for bit",
          "[nmpc][shooting]") {
  const auto m = synthetic(4);
  const ShootingProblem pb = problem(3, 0.4, m);
  for (auto choice : {KernelChoice::kAuto, KernelChoice::kDynamic}) {
    auto k = make_shooting_cost(m, pb, choice);
    Eigen::VectorXd x0 = off_operating_point(m);
    ShootingStart st = test_start(x0, 7.0, 0, 0);
    std::vector<double> p{7.6, 6.8, 7.2};
    auto fresh = [&](const std::vector<double>& q, const ShootingStart& s, std::vector<double>& g) {
      auto f = make_shooting_cost(m, pb, choice);
      return f->evaluate(q.data(), g.data(), s);
    };
    auto check_same = [&](const char* what, const std::vector<double>& q, const ShootingStart& s) {
      INFO(k->shape() << ": " << what);
      std::vector<double> g(3), gf(3);
      const double J = k->evaluate(q.data(), g.data(), s);
      CHECK(J == fresh(q, s, gf));
      for (std::size_t j = 0; j < 3; ++j) CHECK(g[j] == gf[j]);
    };
    k->evaluate(p.data(), nullptr, st);
    check_same("the same point", p, st);
    k->evaluate(p.data(), nullptr, st);
    auto q = p;
    q[2] += 1e-9;
    check_same("another knot", q, st);
    k->evaluate(p.data(), nullptr, st);
    x0(0) += 1e-6;  // same pointer, new estimate
    check_same("another x0 in the same vector", p, st);
    double ShootingStart::*fields[] = {&ShootingStart::disturbance, &ShootingStart::bias,
                                             &ShootingStart::target, &ShootingStart::u_prev,
                                             &ShootingStart::torque_ref, &ShootingStart::wave_scale,
                                             &ShootingStart::torque_scale};
    for (auto f : fields) {
      k->evaluate(p.data(), nullptr, st);
      ShootingStart s2 = st;
      s2.*f += 0.01;
      check_same("another start field", p, s2);
    }
  }
}

TEST_CASE("an order without a fixed kernel falls back to the dynamic one", "[nmpc][shooting]") {
  const auto m = synthetic(9);  // any number of moves: the order decides
  for (int moves : {3, 8}) {
    auto k = make_shooting_cost(m, problem(moves, 0, m));
    CHECK(std::strcmp(k->shape(), "dynamic") == 0);
  }
}

TEST_CASE("a shooting problem that does not fit is refused", "[nmpc][shooting]") {
  const auto m = control::test::small_model();
  ShootingProblem pb = problem(3, 0, m);
  pb.steps.pop_back();
  CHECK_THROWS_AS(make_shooting_cost(m, pb), InputError);
  ShootingProblem none;
  CHECK_THROWS_AS(make_shooting_cost(m, none), InputError);
}

TEST_CASE("shooting kernels allocate nothing in evaluate", "[nmpc][shooting][alloc]") {
  const auto m = synthetic(4);  // fixed kernels (4x3, 4xn) and the dynamic one
  for (const auto& [moves, integ] : {std::pair{3, Integrator::kRk4}, {8, Integrator::kRk4},
                                      {3, Integrator::kRosenbrock}, {8, Integrator::kRosenbrock}}) {
    ShootingProblem pb = problem(moves, 0.4, m);
    pb.integrator = integ;
    for (KernelChoice kc : {KernelChoice::kAuto, KernelChoice::kDynamic}) {
      auto k = make_shooting_cost(m, pb, kc);
      Eigen::VectorXd x0 = m.x_op;
      ShootingStart st;
      st.x0 = &x0;
      st.target = 9.0;
      st.u_prev = 7.0;
      double p[8] = {7.5, 8.0, 8.5, 8.5, 8.0, 7.5, 7.0, 7.0}, g[8];
      INFO("moves " << moves << " kernel " << k->shape() << " rosenbrock "
                    << (integ == Integrator::kRosenbrock));
      std::size_t allocs = 0;
      {
        AllocGuard guard;
        for (int i = 0; i < 20; ++i) {  // cost only, then the gradient there, then a new point
          k->evaluate(p, nullptr, st);
          k->evaluate(p, g, st);
          p[0] += 1e-3;
          k->evaluate(p, g, st);
        }
        allocs = guard.count();
      }
      CHECK(allocs == 0);
    }
  }
}

// The linearly implicit (Rosenbrock) prediction, Integrator::kRosenbrock.

TEST_CASE("the friction law's curvature is the derivative of its slope", "[nmpc][shooting]") {
  auto law = control::test::residualized_small_model().channels[0].law;
  for (double w1 : {static_cast<double>(INFINITY), 30.0}) {
    law.omega1 = w1;
    for (double w : {-3.0, -0.2, 0.0, 0.05, 0.4, 1.0, 7.0, 25.0}) {
      const double e = 1e-5 * std::max(1.0, std::abs(w));
      const double fd = (law.slope(w + e) - law.slope(w - e)) / (2 * e);
      INFO("w " << w << " omega1 " << w1);
      CHECK(law.curvature(w) == Approx(fd).epsilon(1e-6).margin(1e-6 * law.scale()));
    }
  }
}

TEST_CASE("Rosenbrock kernels: fixed equal dynamic, gradient exact", "[nmpc][shooting]") {
  // dy 0.3 and a 20x stronger friction forcing: the channel's speed runs through the law's
  // Stribeck peak, where its slope and curvature are large, and the friction drives the state
  // (the gradient's curvature term matters there).
  for (const auto& [r, dy] : {std::pair{2, 7.0}, {4, 7.0}, {6, 7.0}, {2, 0.3}, {4, 0.3}}) {
    auto m = synthetic(r);
    m.channels[0].dy = dy;
    if (dy < 1) m.channels[0].E *= 20.0;
    for (int moves : {1, 3, 8}) {
      for (double hold : {0.0, 0.4}) {
        ShootingProblem pb = problem(moves, hold, m);
        pb.integrator = Integrator::kRosenbrock;
        Eigen::VectorXd x0 = m.x_op;
        x0(0) += 0.3;
        x0(r - 1) -= 0.5;
        const ShootingStart st = test_start(x0);
        std::vector<double> p(static_cast<std::size_t>(moves));
        for (int j = 0; j < moves; ++j) p[static_cast<std::size_t>(j)] = 7.0 + 0.5 * (j + 1);
        INFO("order " << r << " dy " << dy << " moves " << moves << " hold " << hold);
        const double J = check_kernel_pair(m, pb, p, st);
        // A different prediction from RK4's (else this tests nothing new).
        ShootingProblem pr = pb;
        pr.integrator = Integrator::kRk4;
        CHECK(J != make_shooting_cost(m, pr)->evaluate(p.data(), nullptr, st));
      }
    }
  }
}

TEST_CASE("the Rosenbrock prediction converges to RK4's at second order", "[nmpc][shooting]") {
  // Smooth terms only (no hinge).
  const auto m = synthetic(4);
  ShootingProblem base = problem(3, 0.4, m);
  base.rho_band = 0;
  base.rho_torque = 0;
  Eigen::VectorXd x0 = m.x_op;
  x0(0) += 0.3;
  check_second_order(m, base, {9.0, 5.0, 8.0}, test_start(x0));
}

TEST_CASE("Rosenbrock with more than one friction channel is refused", "[nmpc][shooting]") {
  auto m = synthetic(4);
  m.channels.push_back(m.channels[0]);
  ShootingProblem pb = problem(3, 0, m);
  pb.integrator = Integrator::kRosenbrock;
  CHECK_THROWS_WITH(make_shooting_cost(m, pb), Catch::Contains("nmpc.integrator") &&
                                                   Catch::Contains("one friction channel"));
}

TEST_CASE("Rosenbrock without a friction channel (the linear MPC's model) is the trapezoidal rule",
          "[nmpc][shooting]") {
  auto m = synthetic(4);
  m.channels.clear();
  ShootingProblem base = problem(3, 0.4, m);
  base.rho_band = 0;
  base.rho_torque = 0;
  Eigen::VectorXd x0 = m.x_op;
  x0(0) += 0.3;
  const ShootingStart st = test_start(x0);
  const std::vector<double> p{9.0, 5.0, 8.0};
  ShootingProblem pb = base;
  pb.integrator = Integrator::kRosenbrock;
  check_kernel_pair(m, pb, p, st);
  check_second_order(m, base, p, st);
}

// The exponential RK4 (Integrator::kExpRk4, Cox & Matthews' ETDRK4).

namespace {

// synthetic(r) with a fast stable pole: its last state decays at `fast` 1/s (as the -142 1/s
// pole a 7-state cut of the stronger-static-friction well keeps), still coupled to the rest.
model::ReducedModel stiff(int r, double fast) {
  auto m = synthetic(r);
  m.A(r - 1, r - 1) = -fast;
  return m;
}

// pb with every segment's steps multiplied by f (and the integrator set).
ShootingProblem refined(ShootingProblem pb, int f, Integrator integ) {
  for (std::size_t k = 0; k < pb.steps.size(); ++k) {
    pb.steps[k] *= f;
    pb.h[k] /= f;
  }
  pb.integrator = integ;
  return pb;
}

// pb's blocks cut into steps of at most h (the NMPC's h_max).
ShootingProblem with_step(ShootingProblem pb, double h) {
  for (std::size_t k = 0; k < pb.steps.size(); ++k) {
    const double len = pb.h[k] * pb.steps[k];
    pb.steps[k] = std::max(1, static_cast<int>(std::ceil(len / h - 1e-9)));
    pb.h[k] = len / pb.steps[k];
  }
  return pb;
}

double cost_of(const model::ReducedModel& m, const ShootingProblem& pb,
               const std::vector<double>& p, const ShootingStart& st) {
  return make_shooting_cost(m, pb)->evaluate(p.data(), nullptr, st);
}

}  // namespace

TEST_CASE("exponential RK4 kernels: fixed equal dynamic, gradient exact", "[nmpc][shooting]") {
  for (int r : {2, 4, 7}) {
    for (const auto& m : {synthetic(r), stiff(r, 400.0)}) {
      for (int moves : {1, 3, 8}) {
        const ShootingProblem pb =
            refined(with_step(problem(moves, 0.4, m), 0.05), 1, Integrator::kExpRk4);
        Eigen::VectorXd x0 = m.x_op;
        x0(0) += 0.3;
        x0(r - 1) -= 0.5;
        std::vector<double> p(static_cast<std::size_t>(moves));
        for (int j = 0; j < moves; ++j) p[static_cast<std::size_t>(j)] = 7.0 + 0.5 * (j + 1);
        INFO("order " << r << " fast pole " << -m.A(r - 1, r - 1) << " moves " << moves);
        const double J = check_kernel_pair(m, pb, p, test_start(x0));
        // a prediction of its own (else this tests nothing new)
        CHECK(J != cost_of(m, refined(pb, 1, Integrator::kRk4), p, test_start(x0)));
      }
    }
  }
}

TEST_CASE("the exponential RK4 converges to RK4's prediction at fourth order", "[nmpc][shooting]") {
  // Smooth terms only (no hinge). At the same steps both sum the cost at the same step ends
  // (the same quadrature), so their difference is the integrators': O(h^4), /16 per halving.
  const auto m = synthetic(4);
  ShootingProblem base = problem(3, 0.4, m);
  base.rho_band = 0;
  base.rho_torque = 0;
  base = with_step(base, 0.05);
  Eigen::VectorXd x0 = m.x_op;
  x0(0) += 0.3;
  const ShootingStart st = test_start(x0);
  const std::vector<double> p{9.0, 5.0, 8.0};
  double e[3];
  for (int i = 0; i < 3; ++i)
    e[i] = std::abs(cost_of(m, refined(base, 1 << i, Integrator::kExpRk4), p, st) -
                    cost_of(m, refined(base, 1 << i, Integrator::kRk4), p, st));
  INFO("|J_etdrk4 - J_rk4| at h, h/2, h/4: " << e[0] << " " << e[1] << " " << e[2]);
  REQUIRE(e[0] > 0);
  CHECK(e[0] / e[1] > 10);  // 16 at fourth order
  CHECK(e[1] / e[2] > 10);
}

TEST_CASE("a fast pole does not bound the exponential RK4's step", "[nmpc][shooting]") {
  // Pole at -400 1/s: RK4 needs h < 2.79/400 = 7 ms to stay stable. At 50 ms, the NMPC's h_max,
  // RK4 blows up; the exponential RK4 stays within 2 % of a fine RK4 (h = 0.8 ms; the cost's
  // quadrature at the step ends alone differs by 0.9 % between the two step sizes on the
  // non-stiff model), and at a step RK4 takes it equals RK4.
  const auto m = stiff(4, 400.0);
  ShootingProblem base = problem(3, 0.4, m);
  base.rho_band = 0;
  base.rho_torque = 0;
  const ShootingProblem coarse = with_step(base, 0.05);
  Eigen::VectorXd x0 = m.x_op;
  x0(0) += 0.3;
  const ShootingStart st = test_start(x0);
  const std::vector<double> p{9.0, 5.0, 8.0};
  const double ref = cost_of(m, refined(coarse, 64, Integrator::kRk4), p, st);
  const double rk4 = cost_of(m, refined(coarse, 1, Integrator::kRk4), p, st);
  const double exp4 = cost_of(m, refined(coarse, 1, Integrator::kExpRk4), p, st);
  INFO("fine RK4 " << ref << ", RK4 at 50 ms " << rk4 << ", exponential RK4 at 50 ms " << exp4);
  CHECK(!(std::abs(rk4 - ref) < 1.0 * ref));  // unstable: far off or not finite
  CHECK(exp4 == Approx(ref).epsilon(0.02));
  CHECK(cost_of(m, refined(coarse, 16, Integrator::kExpRk4), p, st) ==
        Approx(cost_of(m, refined(coarse, 16, Integrator::kRk4), p, st)).epsilon(1e-5));
}

TEST_CASE("exponential RK4 kernels allocate nothing in evaluate", "[nmpc][shooting][alloc]") {
  const auto m = stiff(7, 142.0);
  for (int moves : {3, 8}) {
    const ShootingProblem pb =
        refined(with_step(problem(moves, 0.4, m), 0.05), 1, Integrator::kExpRk4);
    for (KernelChoice kc : {KernelChoice::kAuto, KernelChoice::kDynamic}) {
      auto k = make_shooting_cost(m, pb, kc);
      Eigen::VectorXd x0 = m.x_op;
      ShootingStart st;
      st.x0 = &x0;
      st.target = 9.0;
      st.u_prev = 7.0;
      double q[8] = {7.5, 8.0, 8.5, 8.5, 8.0, 7.5, 7.0, 7.0}, g[8];
      INFO("moves " << moves << " kernel " << k->shape());
      AllocGuard guard;
      for (int i = 0; i < 10; ++i) {
        k->evaluate(q, nullptr, st);
        k->evaluate(q, g, st);
        q[0] += 1e-3;
      }
      CHECK(guard.count() == 0);
    }
  }
}

TEST_CASE("\"auto\" must be resolved before a kernel is built", "[nmpc][shooting]") {
  const auto m = synthetic(4);
  ShootingProblem pb = problem(3, 0, m);
  pb.integrator = Integrator::kAuto;
  CHECK_THROWS_WITH(make_shooting_cost(m, pb), Catch::Contains("nmpc.integrator"));
}
