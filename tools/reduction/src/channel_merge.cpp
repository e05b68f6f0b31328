// Wall channels merged where their speeds agree (channel_merge.hpp).
#include "stickslip/reduction/channel_merge.hpp"

#include <cmath>
#include <vector>

namespace stickslip::reduction {
namespace {

// One law shape f(v) with a scale: the same transition speed and static peak, no viscous part.
bool same_shape(const plant::FrictionLaw& a, const plant::FrictionLaw& b) {
  return a.D == 0 && b.D == 0 && a.omega0 == b.omega0 && a.p == b.p && a.scale() > 0 && b.scale() > 0;
}

Eigen::VectorXd speed_map(const model::FrictionChannel& c) {
  Eigen::VectorXd m(c.cy.size() + 2);
  m << c.cy.transpose(), c.du, c.dy;
  return m;
}

// The channel that stands for `run`: scale-weighted speed map, E and g_torque; scales summed.
model::FrictionChannel merged(const std::vector<const model::FrictionChannel*>& run) {
  double s = 0;
  for (const auto* c : run) s += c->law.scale();
  model::FrictionChannel m = *run.front();
  m.E.setZero();
  m.cy.setZero();
  m.du = m.dy = m.g_torque = 0;
  for (const auto* c : run) {
    const double w = c->law.scale() / s;
    m.E += c->law.scale() * c->E;  // the torques add: E_m s_m = sum E_i s_i
    m.cy += w * c->cy;
    m.du += w * c->du;
    m.dy += w * c->dy;
    m.g_torque += w * c->g_torque;
  }
  m.E /= s;
  m.law.normal = s / (m.law.mu * m.law.radius);  // scale() = sum of the members' scales
  m.element = run[run.size() / 2]->element;
  return m;
}

bool within(const std::vector<const model::FrictionChannel*>& run, double tol) {
  const Eigen::VectorXd mean = speed_map(merged(run));
  for (const auto* c : run)
    if ((speed_map(*c) - mean).norm() > tol * mean.norm()) return false;
  return true;
}

}  // namespace

int merge_wall_channels(model::ReducedModel& rm, double tol) {
  if (!(tol > 0) || rm.channels.size() < 3) return 0;
  std::vector<model::FrictionChannel> out{rm.channels[0]};
  std::vector<const model::FrictionChannel*> run;
  auto close = [&] {
    if (!run.empty()) out.push_back(run.size() == 1 ? *run[0] : merged(run));
    run.clear();
  };
  for (std::size_t i = 1; i < rm.channels.size(); ++i) {
    const auto& c = rm.channels[i];
    if (!run.empty() && same_shape(run.front()->law, c.law)) {
      run.push_back(&c);
      if (within(run, tol)) continue;
      run.pop_back();
    }
    close();
    run.push_back(&c);
  }
  close();
  const int removed = static_cast<int>(rm.channels.size() - out.size());
  rm.channels = std::move(out);
  return removed;
}

}  // namespace stickslip::reduction
