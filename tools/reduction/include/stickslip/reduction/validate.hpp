#pragma once
// Validation of a reduced model against the full string: the same input record (the plant's
// rate-limited command) drives both; bit speed and surface torque are compared.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "stickslip/model/reduced_model.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::reduction {

struct Case {
  std::string name;
  bool from_rest = false;  // true: string at rest, top drive at u0 from t = 0 (thesis Fig. 3.8)
  double u0 = 10, u1 = 10; // command before / after t_step [rad/s]
  double t_step = 1.0;     // [s]
  double duration = 10.0;  // [s]
};

struct Trace {
  std::vector<double> t, u, bit, torque;
  bool ok = true;          // false: solver failure or divergence (|bit speed| > 1e3 rad/s)
  std::vector<double> x0;  // full: initial state (Layout order)
};

Trace simulate_full(const plant::Model& m, const plant::SimOptions& o, const Case& c);
// The reduced model driven by `input`'s (t, u), linear between samples, from xr(0) = z0.
// CVODE BDF with the model's analytic Jacobian.
Trace simulate_reduced(const model::ReducedModel& rm, const Eigen::VectorXd& z0, const Trace& input);

struct CaseResult {
  std::string name;
  double fit_bit = 0, fit_torque = 0;  // NRMSE fit [%]: 100 (1 - |y - yr| / |y - mean y|)
  double bias_bit = 0;                 // mean (reduced - full) bit speed over the last 1 s
  double ssi_full = 0, ssi_red = 0;    // stick-slip index over the second half
  double period_full = 0, period_red = 0;
  bool stick_full = false, stick_red = false;  // SSI >= 0.5
  bool ok = true;
};
CaseResult compare(const Case& c, const Trace& full, const Trace& red);

double nrmse_fit(const std::vector<double>& y, const std::vector<double>& yr);

}  // namespace stickslip::reduction
