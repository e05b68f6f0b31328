#pragma once
// The linear MPC of the thesis's comparison (chapter 6.2): the NMPC's optimiser and cost
// (nmpc.hpp) with a linear prediction, so each solve is a QP in the moves. Two internal models:
//
//  tangent (the default): the EKF runs on the nonlinear reduced model (estimator.hpp), which
//    tracks the bit through stick and slip; the cost predicts with that model's tangent at its
//    steady state for the linearization speed u_lin (the thesis linearised at 7 rad/s), in the
//    same coordinates: x' = J (x - x_lin) + J_u (u - u_lin) + E0 d, J and J_u with the friction
//    slopes at x_lin, the surface torque linearised there too. A linear MPC with a state
//    estimate that is right, and only its prediction linear.
//  commissioned: the commissioning's linear 4-state model (the full string linearised at
//    linear_omega and balanced; LinearReducedModel), with the same EKF on that linear model.
//    Its estimate does not track stick-slip (its torque is linear in a bit speed that goes
//    negative where the real bit sticks): kept to show it (docs/controllers.md, "Linear MPC").
#include "stickslip/model/reduced_model.hpp"

namespace stickslip::control {

enum class LinearPrediction { kTangent, kCommissioned };

struct LinearMpcConfig {
  LinearPrediction prediction = LinearPrediction::kTangent;
  double linearize_at = 0;  // u_lin [rad/s] of the tangent; 0: the commissioned linear model's
};

// The tangent of `m` at its steady state for input u_lin (allocates; at construction). Throws
// InputError if that steady state is not found.
model::ReducedModel tangent_model(const model::ReducedModel& m, double u_lin);

// The commissioned linear model as a ReducedModel without friction channels.
model::ReducedModel as_reduced(const model::LinearReducedModel& lin);

}  // namespace stickslip::control
