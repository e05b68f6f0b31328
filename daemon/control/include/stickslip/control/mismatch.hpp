#pragma once
// Model mismatch in operation: does the string still behave like the controller's model?
//
// Two checks on what the rig measures at the surface, each against what the model predicts:
//  - period: the torque oscillation's period, from upward crossings of the band-passed surface
//    torque (as SoftSpeed's online period), against the model's first torsional period (the
//    first fixed-top mode of the string the model was commissioned for; the presets' stick-slip
//    runs within 6 % of it, docs/daemon.md "Model mismatch"). A measurement is two consecutive
//    periods that agree within `consistency`: a free oscillation repeats, while the first cycle
//    from rest and a controller's cure transient do not (they are up to 40 % longer and are
//    not the string's period). It stands until the next one: with no oscillation (a cured
//    string) the period cannot be measured, and the last measurement is kept.
//  - residual: the estimator's normalised innovation squared (innovation^2 / its predicted
//    variance), low-passed over residual_tau: about 1 for a model whose errors the filter's noise
//    covers, larger when the model mispredicts the torque.
// Either one beyond its bound for `hold` seconds raises the flag; it clears when both are within
// their bounds for `hold` seconds. Constant after construction; update() allocates nothing.
#include <cstdint>

namespace stickslip::control {

struct MismatchConfig {
  double period_bound = 0.15;   // |P_measured / P_model - 1| above it
  double residual_bound = 0;    // low-passed normalised innovation squared above it (0: off)
  double residual_tau = 2.0;    // [s]
  double hold = 1.0;            // [s]
  double consistency = 0.1;     // two consecutive periods within this of each other
};

enum MismatchReason : std::uint8_t { kMismatchNone = 0, kMismatchPeriod = 1, kMismatchResidual = 2 };

class MismatchMonitor {
 public:
  // dt: the update period [s]; hysteresis: of the torque crossings [N m].
  MismatchMonitor(const MismatchConfig& cfg, double dt, double hysteresis);
  // A (new) model: its predicted period [s]. A new model means a new string (the bit depth
  // changed): the measurement, the hold timers and the residual's average start again.
  void set_model(double model_period) noexcept;
  // One tick: surface torque [N m]; nis: the estimator's normalised innovation squared, or < 0
  // when the estimator did not update this tick.
  void update(double t, double torque, double nis) noexcept;

  bool mismatch() const noexcept { return raised_; }
  std::uint8_t reasons() const noexcept { return reasons_; }
  double model_period() const noexcept { return model_period_; }
  double measured_period() const noexcept { return measured_; }  // 0: none yet
  double residual() const noexcept { return nis_; }

 private:
  void crossing(double band, double t) noexcept;
  MismatchConfig cfg_;
  double dt_, hyst_;
  double model_period_ = 0;
  double mean_ = 0;            // low-pass of the torque (the band-pass's high-pass)
  bool started_ = false, armed_ = false;
  double last_cross_ = -1;
  double last_period_ = 0;     // the previous accepted period (0: none)
  double measured_ = 0;
  double nis_ = 0;
  double bad_for_ = 0, good_for_ = 0;
  bool raised_ = false;
  std::uint8_t reasons_ = kMismatchNone;
};

}  // namespace stickslip::control
