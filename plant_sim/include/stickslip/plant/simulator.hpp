#pragma once
// Time integration of the string with CVODE (BDF, band matrix, analytic banded Jacobian).
// All memory is allocated by the constructor; step() allocates nothing.
//
// The speed command is rate-limited by the drive's slew limit and applied as a linear ramp over
// each step, with a CVODE stop time at the step's end, so the input is exact within the step.
#include <memory>
#include <string>
#include <vector>

#include "stickslip/plant/config.hpp"
#include "stickslip/plant/dynamics.hpp"

namespace stickslip::plant {

enum class SimStatus : int { Ok = 0, SolverFailure = -1, BadInput = -2 };

// CVODE's own messages, caught (it would print them to stderr) and counted for the whole
// process: warnings (it went on: a step it shortened, a tolerance it could not meet at once)
// and errors (the step failed: that Simulator::step returned SolverFailure and its caller says
// so). The tools report them once, in their words (integrator_note()).
struct IntegratorMessages {
  long warnings = 0, errors = 0;
  std::string first;  // the first message, as CVODE wrote it ("" without one)
};
IntegratorMessages integrator_messages();
// One line for a tool to print at its end ("" when CVODE said nothing).
std::string integrator_note();

class Simulator {
 public:
  Simulator(const Model& model, const SimOptions& opts);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Start from state x0 (Layout order) with the drive's command at `command`.
  void reset(const std::vector<double>& x0, double command, double t0 = 0.0);
  // Start in steady rotation at omega.
  void reset_steady(double omega, double t0 = 0.0);
  // Start at rest (no twist): the thesis's start-up from standstill.
  void reset_rest(double t0 = 0.0);

  // Advance by dt towards the speed setpoint (rad/s). Returns Ok or a failure code.
  SimStatus step(double dt, double setpoint);

  // Change friction / weight on bit during a run (scenario events); restarts the integrator.
  void set_params(const Params& p);
  const Params& params() const { return params_; }

  double time() const { return t_; }
  const double* state() const;
  int size() const { return layout_.size(); }
  const Layout& layout() const { return layout_; }
  const Model& model() const { return model_; }
  const Outputs& outputs() const { return out_; }
  double command() const { return cmd_; }   // the rate-limited command at time()
  long internal_steps() const;

  // Used by the CVODE callbacks.
  struct Context;

 private:
  void reinit();
  void update_outputs();
  const Model& model_;
  SimOptions opts_;
  Layout layout_;
  Params params_;
  double t_ = 0, cmd_ = 0;
  Outputs out_;
  std::unique_ptr<Context> ctx_;
};

}  // namespace stickslip::plant
