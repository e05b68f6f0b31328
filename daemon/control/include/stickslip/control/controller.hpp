#pragma once
// The controller interface shared by every stick-slip controller (baselines, linear MPC, NMPC).
//
// A controller is built once from constant configuration (allocations happen there) and then
// driven at its own fixed period:
//   reset(m, setpoint_in_force, target)  bumpless start from the current measurement;
//   track(m, setpoint_in_force, t)       while another law drives the top drive (estimators
//                                        keep converging, nothing is commanded);
//   step(m, t) -> Command                one control period: the new top-drive speed setpoint.
// step() and track() allocate nothing (tests/control/test_allocation.cpp counts operator new),
// with one documented exception: NLopt's SLSQP allocates its own workspace inside each solve.
//
// Measurements are what a rig has at the surface: top-drive speed and torque. No controller ever
// sees the bit speed. Every Command satisfies the Limits against the previous Command: bounds
// 0 <= u <= omega_max and |u - u_prev| <= slew * period.
#include <cstdint>
#include <limits>
#include <string_view>

namespace stickslip::control {

struct Measurement {
  double top_drive_speed = 0;  // [rad/s]
  double torque = 0;           // surface (top-of-string) torque [N m]
  // The part of the loop delay measured at this tick [s], added to the one the controller is
  // configured with: in real time the status frame's age at the tick (from its receive time)
  // plus the drive's latency; 0 in process and in lockstep. Delay-aware controllers (the MPCs)
  // predict over the sum.
  double measured_delay = 0;
};

// Numeric status of a step (bit flags; 0 = nominal). Never an exception on the real-time path.
enum StepFlags : std::uint32_t {
  kOk = 0,
  kRateLimited = 1u << 0,       // a baseline law asked for more than the slew/bounds allow
  kSolverNotConverged = 1u << 1,// the NMPC stopped on maxeval or time; a feasible iterate is used
  kSolverFailed = 1u << 2,      // NLopt returned an error; the shifted previous plan is used
  kInfeasibleResult = 1u << 3,  // NLopt's x violated a constraint (nlopt#368); not used
  kEstimatorReset = 1u << 4,    // estimator covariance was not finite; re-initialised
  kTimeBudget = 1u << 5,        // the solve hit its time budget
};

struct Command {
  double setpoint = 0;      // top-drive speed setpoint [rad/s]
  std::uint32_t flags = kOk;
};

// Hard limits every controller honours (the same for all controllers in a comparison).
struct Limits {
  double omega_max = 25.0;  // [rad/s]
  double slew = 1.0;        // setpoint rate limit [rad/s^2]
  double torque_max = std::numeric_limits<double>::infinity();  // soft (NMPC) [N m]
};

// What an estimating controller knows about the bit (NaN where a controller has no estimator).
struct BitEstimate {
  double speed = std::numeric_limits<double>::quiet_NaN();     // [rad/s]
  double variance = std::numeric_limits<double>::quiet_NaN();  // [(rad/s)^2]
  // The estimator's converged variance at the operating point: what `variance` is in steady
  // running; divergence is judged against it (stickslipd's max_bit_variance_growth).
  double converged_variance = std::numeric_limits<double>::quiet_NaN();  // [(rad/s)^2]
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string_view name() const = 0;
  double period() const { return period_; }
  const Limits& limits() const { return limits_; }
  double target() const { return target_; }
  void set_target(double r) { target_ = r; }

  virtual void reset(const Measurement& m, double setpoint_in_force, double target) = 0;
  virtual void track(const Measurement& m, double setpoint_in_force, double t) {
    (void)m, (void)setpoint_in_force, (void)t;
  }
  virtual Command step(const Measurement& m, double t) = 0;
  virtual BitEstimate bit_estimate() const { return {}; }

  // The command a law asks for, brought within bounds and slew of the previous command.
  // Returns the applied value; sets kRateLimited in flags when it had to change it.
  double limit(double wanted, double previous, std::uint32_t& flags) const;

 protected:
  Controller(double period, const Limits& limits) : period_(period), limits_(limits) {}
  double period_;
  Limits limits_;
  double target_ = 0;
};

}  // namespace stickslip::control
