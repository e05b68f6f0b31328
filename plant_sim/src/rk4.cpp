#include "stickslip/plant/rk4.hpp"

#include <algorithm>
#include <cmath>

namespace stickslip::plant {

Rk4Simulator::Rk4Simulator(const Model& m, double h) : m_(m), h_(h) {
  const int n = Layout::of(m).size();
  x_.assign(n, 0.0);
  k1_ = k2_ = k3_ = k4_ = tmp_ = x_;
}

void Rk4Simulator::reset(const std::vector<double>& x0, double command) {
  x_ = x0;
  cmd_ = command;
  slope_ = 0;
  t_ = 0;
}

void Rk4Simulator::step(double dt, double setpoint) {
  const double lim = m_.drive.slew_limit * dt;
  const double target = cmd_ + std::clamp(setpoint - cmd_, -lim, lim);
  slope_ = (target - cmd_) / dt;
  const long steps = std::lround(dt / h_);
  const int n = static_cast<int>(x_.size());
  const Params& p = m_.nominal;
  for (long s = 0; s < steps; ++s) {
    const double u = cmd_ + slope_ * h_ * static_cast<double>(s);
    const Input a{u, slope_}, b{u + 0.5 * h_ * slope_, slope_}, c{u + h_ * slope_, slope_};
    rhs(m_, p, x_.data(), a, k1_.data());
    for (int i = 0; i < n; ++i) tmp_[i] = x_[i] + 0.5 * h_ * k1_[i];
    rhs(m_, p, tmp_.data(), b, k2_.data());
    for (int i = 0; i < n; ++i) tmp_[i] = x_[i] + 0.5 * h_ * k2_[i];
    rhs(m_, p, tmp_.data(), b, k3_.data());
    for (int i = 0; i < n; ++i) tmp_[i] = x_[i] + h_ * k3_[i];
    rhs(m_, p, tmp_.data(), c, k4_.data());
    for (int i = 0; i < n; ++i) x_[i] += h_ / 6.0 * (k1_[i] + 2 * k2_[i] + 2 * k3_[i] + k4_[i]);
  }
  cmd_ = target;
  t_ += dt;
}

Outputs Rk4Simulator::outputs() const {
  return plant::outputs(m_, m_.nominal, x_.data(), Input{cmd_, slope_});
}

}  // namespace stickslip::plant
