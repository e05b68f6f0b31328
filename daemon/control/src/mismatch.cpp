#include "stickslip/control/mismatch.hpp"

#include <cmath>

namespace stickslip::control {

MismatchMonitor::MismatchMonitor(const MismatchConfig& cfg, double dt, double hysteresis)
    : cfg_(cfg), dt_(dt), hyst_(hysteresis) {}

void MismatchMonitor::set_model(double model_period) noexcept {
  model_period_ = model_period;
  last_period_ = measured_ = 0;
  nis_ = 0;
  bad_for_ = good_for_ = 0;
  raised_ = false;
  reasons_ = kMismatchNone;
}

// Upward crossing of +hyst after having been below -hyst: one period since the last one.
// Periods outside [0.3, 3] model periods are not the torsional mode (noise, the string stopped,
// the mean moving): they break the chain of consecutive periods.
void MismatchMonitor::crossing(double band, double t) noexcept {
  if (band < -hyst_) armed_ = true;
  if (!(armed_ && band > hyst_)) return;
  armed_ = false;
  if (last_cross_ >= 0) {
    const double p = t - last_cross_;
    if (p >= 0.3 * model_period_ && p <= 3.0 * model_period_) {
      if (last_period_ > 0 && std::abs(p - last_period_) <= cfg_.consistency * last_period_)
        measured_ = 0.5 * (p + last_period_);
      last_period_ = p;
    } else {
      last_period_ = 0;
    }
  }
  last_cross_ = t;
}

void MismatchMonitor::update(double t, double torque, double nis) noexcept {
  if (!(model_period_ > 0) || !std::isfinite(torque)) return;
  if (!started_) mean_ = torque, started_ = true;
  // The mean over about two model periods: the oscillation stays in the band-passed torque.
  mean_ += dt_ / (2.0 * model_period_ + dt_) * (torque - mean_);
  crossing(torque - mean_, t);
  if (nis >= 0 && std::isfinite(nis)) nis_ += dt_ / (cfg_.residual_tau + dt_) * (nis - nis_);
  std::uint8_t r = kMismatchNone;
  const double p = measured_period();
  if (p > 0 && std::abs(p / model_period_ - 1.0) > cfg_.period_bound) r |= kMismatchPeriod;
  if (cfg_.residual_bound > 0 && nis_ > cfg_.residual_bound) r |= kMismatchResidual;
  if (r != kMismatchNone) {
    bad_for_ += dt_, good_for_ = 0;
    reasons_ = r;
  } else {
    good_for_ += dt_, bad_for_ = 0;
  }
  if (!raised_ && bad_for_ >= cfg_.hold - 1e-9) raised_ = true;
  if (raised_ && good_for_ >= cfg_.hold - 1e-9) raised_ = false, reasons_ = kMismatchNone;
}

}  // namespace stickslip::control
