#pragma once
// The controller's internal models, as produced by `stickslip commission` (chapter 3).
//
// Nonlinear reduced model, in physical units (the scaling of section 3.2 is folded in):
//   xr' = A xr + B u + sum_c E_c * T_c(v_c) + f0,   v_c = cy_c . xr + du_c * u + dy_c
//   bit speed      = c_bit . xr + e_bit * u + d_bit
//   surface torque = c_torque . xr + d_torque + e_torque * u + sum_c g_c * T_c(v_c)
// u is the top-drive speed command [rad/s] (the PI drive's setpoint with a PI drive); channel 0
// is the bit friction T_b(bit speed), further channels are wall friction of elements (where
// enabled). One evaluation is O(r^2 + r*channels). With balanced truncation (the thesis's eq.
// 3.23-3.24) du_c, e_bit and g_c are zero; balanced residualization makes them non-zero (the
// discarded states answer statically to u and to the friction torques).
//
// xr are deviations of the balanced coordinates from the operating point: xr = x_op (= 0) in
// steady rotation at u_op. `to_reduced` in artifact.hpp maps a full plant state to xr.
//
// Linear reduced model (for the linear MPC), in deviations from its operating point:
//   dx' = A dx + B du,  dy = C dx + D du,  y = [bit speed; surface torque]
// Both are constant after loading; evaluation workspaces live with their users.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "stickslip/plant/friction.hpp"

namespace stickslip::model {

struct FrictionChannel {
  Eigen::VectorXd E;         // r: how the channel's torque enters the reduced state
  Eigen::RowVectorXd cy;     // r: the channel's speed from the reduced state
  double du = 0;             // the channel's speed: direct dependence on u (residualization)
  double dy = 0;             // offset of that speed
  double g_torque = 0;       // surface torque: direct dependence on T_c (residualization)
  plant::FrictionLaw law;    // the law (bit or wall element)
  int element = -1;          // plant element it acts on (0-based, 0 at the top)
};

struct ReducedModel {
  Eigen::MatrixXd A;         // r x r
  Eigen::VectorXd B;         // r
  Eigen::VectorXd f0;        // r
  std::vector<FrictionChannel> channels;  // [0] is the bit
  Eigen::RowVectorXd c_bit;
  double d_bit = 0, e_bit = 0;
  Eigen::RowVectorXd c_torque;
  double d_torque = 0, e_torque = 0;
  Eigen::VectorXd x_op;      // reduced state at the operating point (zero)
  double u_op = 0;           // operating-point input [rad/s]
  // Where a bit-torque disturbance enters, for a model whose bit channel was linearised away
  // (the linear MPC's tangent, control/linear_mpc.hpp): the nonlinear model's E_0. Empty for
  // commissioned models (then E_0 itself). Derived, never saved.
  Eigen::VectorXd e_disturbance;
  int order() const { return static_cast<int>(A.rows()); }
};

struct LinearReducedModel {
  Eigen::MatrixXd A, B, C, D;  // y = [bit speed; surface torque]
  double u_op = 0;             // operating point input [rad/s]
  Eigen::Vector2d y_op{0, 0};  // outputs at the operating point
  int order() const { return static_cast<int>(A.rows()); }
};

}  // namespace stickslip::model
