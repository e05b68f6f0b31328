#pragma once
// The industrial baselines, realised for a top drive that takes a speed setpoint.
//
// With an ideal speed source (thesis-1200m) a "soft" drive cannot be made by retuning the drive:
// the drive is whatever the plant is. So each baseline is a setpoint law evaluated at the
// controller period from the measured surface torque (docs/controllers.md):
//  - StiffPi:   u = r. The drive's own stiff speed loop alone, no mitigation.
//  - SoftSpeed: a virtual drive of inertia J_v = J - J_c with NOV's PI tuning,
//                 J_v w' = kp (r - w) + ki * integral(r - w) - T_surface,   u = w,
//               kp = a * Z (Z the pipe's characteristic impedance), ki = ws^2 * J_v, ws = 2 pi/P.
//               At ws the virtual drive's reactance vanishes and it absorbs torsional waves like a
//               damper kp. P from config or estimated online from the torque oscillation.
//  - Impedance: Z-Torque style,  u = r - alpha * T~ / Z,  T~ = band-passed surface torque
//               (first-order high-pass tau_hp removes the mean, low-pass tau_lp the noise).
// All outputs pass through Controller::limit (bounds, slew), which is part of each law; a law
// whose output is limited reports kRateLimited.
#include "stickslip/control/controller.hpp"

namespace stickslip::control {

class StiffPi final : public Controller {
 public:
  StiffPi(double period, const Limits& limits) : Controller(period, limits) {}
  std::string_view name() const override { return "stiff-pi"; }
  void reset(const Measurement& m, double setpoint_in_force, double target) override;
  Command step(const Measurement& m, double t) override;

 private:
  double u_ = 0;
};

// Online stick-slip period from upward crossings of the band-passed torque (with hysteresis).
class PeriodEstimator {
 public:
  PeriodEstimator(double period0, double min_period, double max_period, double hysteresis)
      : period_(period0), p0_(period0), min_(min_period), max_(max_period), hyst_(hysteresis) {}
  void reset() { period_ = p0_, armed_ = false, last_ = -1; }
  void update(double band_passed_torque, double t);
  double period() const { return period_; }

 private:
  double period_, p0_, min_, max_, hyst_;
  bool armed_ = false;
  double last_ = -1;
};

struct SoftSpeedConfig {
  double a = 1.0;               // kp = a * Z
  double period = 1.8;          // stick-slip period P [s] (initial value when estimated online)
  bool estimate_period = false; // retune ki from the measured torque oscillation
  double inertia = 2900.0;      // drive inertia J [kg m^2]
  double inertia_compensation = 0.0;  // J_c [kg m^2]
  double impedance = 339.0;     // Z [N m s/rad]
};

class SoftSpeed final : public Controller {
 public:
  SoftSpeed(double period, const Limits& limits, const SoftSpeedConfig& cfg);
  std::string_view name() const override { return "softspeed"; }
  void reset(const Measurement& m, double setpoint_in_force, double target) override;
  Command step(const Measurement& m, double t) override;
  double kp() const { return kp_; }
  double ki() const;
  double stick_slip_period() const { return period_est_.period(); }

 private:
  SoftSpeedConfig cfg_;
  double kp_, jv_;
  double w_ = 0, integral_ = 0;
  double hp_state_ = 0, t_prev_ = 0;
  PeriodEstimator period_est_;
};

struct ImpedanceConfig {
  double alpha = 1.0;       // gain on T~/Z
  double impedance = 339.0; // Z [N m s/rad]
  double tau_hp = 3.0;      // high-pass time constant [s] (removes the mean torque)
  double tau_lp = 0.0;      // low-pass time constant [s] (0: none)
};

class Impedance final : public Controller {
 public:
  Impedance(double period, const Limits& limits, const ImpedanceConfig& cfg);
  std::string_view name() const override { return "impedance"; }
  void reset(const Measurement& m, double setpoint_in_force, double target) override;
  Command step(const Measurement& m, double t) override;

 private:
  ImpedanceConfig cfg_;
  double mean_ = 0, lp_ = 0, u_ = 0;
};

}  // namespace stickslip::control
