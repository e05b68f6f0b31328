// Wall channels merged where their speed maps agree (reduction/channel_merge.hpp): an exact
// merge of channels with one speed map reproduces the model's right-hand side and surface torque
// at any state; channels apart by more than the tolerance, of another law shape, or the bit
// channel stay as they are.
#include <catch2/catch.hpp>

#include <random>

#include "stickslip/model/reduced_dynamics.hpp"
#include "stickslip/reduction/channel_merge.hpp"

using namespace stickslip;

namespace {

plant::FrictionLaw wall_law(double normal) {
  plant::FrictionLaw l;
  l.mu = 0.25;
  l.normal = normal;
  l.radius = 0.084;
  l.omega0 = 0.55;
  return l;
}

model::FrictionChannel channel(const Eigen::RowVector4d& cy, double normal, int element, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  model::FrictionChannel c;
  c.E = Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng)) * 1e-4;
  c.cy = cy;
  c.du = 0.1;
  c.dy = 10.0;
  c.g_torque = 1e-3 * n(rng);
  c.law = wall_law(normal);
  c.element = element;
  return c;
}

// A 4-state model: the bit, then wall channels with the given speed maps.
model::ReducedModel model_with(const std::vector<Eigen::RowVector4d>& maps) {
  std::mt19937 rng(7);
  model::ReducedModel m;
  m.A = -Eigen::Matrix4d::Identity();
  m.B = Eigen::Vector4d::Ones();
  m.f0 = Eigen::Vector4d::Zero();
  model::FrictionChannel bit = channel(Eigen::RowVector4d(1, 0, 0, 0), 1e5, 29, rng);
  bit.law.p = 1.5;
  bit.law.radius = 0.1;
  m.channels.push_back(bit);
  for (std::size_t i = 0; i < maps.size(); ++i)
    m.channels.push_back(channel(maps[i], 1e4 * static_cast<double>(i + 1), static_cast<int>(i + 5), rng));
  m.c_bit = bit.cy;
  m.c_torque = Eigen::RowVector4d(0.5, 0.1, 0, 0);
  m.x_op = Eigen::Vector4d::Zero();
  m.u_op = 10;
  return m;
}

}  // namespace

TEST_CASE("merge_wall_channels: one speed map, one law shape -> one channel, the same dynamics", "[reduction][merge]") {
  const Eigen::RowVector4d a(6.6, 6.0, 24.5, -18.8);
  model::ReducedModel m = model_with({a, a, a});
  const model::ReducedModel before = m;
  CHECK(reduction::merge_wall_channels(m, 0.01) == 2);
  REQUIRE(m.channels.size() == 2);
  CHECK(m.channels[1].law.scale() == Approx(before.channels[1].law.scale() * 6));  // 1 + 2 + 3
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.05);
  Eigen::VectorXd f0(4), f1(4);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector4d x(n(rng), n(rng), n(rng), n(rng));
    const double u = 10 + 40 * n(rng);  // speeds through zero too
    model::rhs(before, x, u, f0);
    model::rhs(m, x, u, f1);
    CHECK((f1 - f0).norm() <= 1e-12 * (1 + f0.norm()));
    CHECK(model::surface_torque(m, x, u) == Approx(model::surface_torque(before, x, u)).epsilon(1e-12));
  }
}

TEST_CASE("merge_wall_channels: apart by more than tol, another law shape, the bit: kept", "[reduction][merge]") {
  const Eigen::RowVector4d a(6.6, 6.0, 24.5, -18.8), b = 1.3 * a;  // 30 % apart
  model::ReducedModel m = model_with({a, b});
  CHECK(reduction::merge_wall_channels(m, 0.1) == 0);
  CHECK(m.channels.size() == 3);
  CHECK(reduction::merge_wall_channels(m, 0.2) == 1);  // each within 15 % of the weighted mean
  model::ReducedModel p = model_with({a, a});
  p.channels[2].law.p = 0.5;  // a static peak: another shape
  CHECK(reduction::merge_wall_channels(p, 0.5) == 0);
  model::ReducedModel bit = model_with({Eigen::RowVector4d(1, 0, 0, 0)});  // the bit's own map
  CHECK(reduction::merge_wall_channels(bit, 0.5) == 0);
  CHECK(reduction::merge_wall_channels(bit, 0.0) == 0);
  model::ReducedModel off = model_with({a, a});
  CHECK(reduction::merge_wall_channels(off, 0.0) == 0);  // 0: off
}
