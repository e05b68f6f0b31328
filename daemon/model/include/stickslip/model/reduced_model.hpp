#pragma once
// The controller's internal models, as produced by `stickslip commission` (chapter 3).
//
// Nonlinear reduced model, in physical units (the scaling of section 3.2 is folded in):
//   xr' = A xr + B u + sum_c E_c * T_c(cy_c . xr + dy_c) + f0
//   bit speed      = c_bit . xr + d_bit
//   surface torque = c_torque . xr + d_torque + e_torque * u
// u is the top-drive speed command [rad/s]; channel 0 is the bit friction T_b(bit speed), further
// channels are wall friction of elements (where enabled). One evaluation is O(r^2 + r*channels).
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
  double dy = 0;             // offset of that speed
  plant::FrictionLaw law;    // the law (bit or wall element)
};

struct ReducedModel {
  Eigen::MatrixXd A;         // r x r
  Eigen::VectorXd B;         // r
  Eigen::VectorXd f0;        // r
  std::vector<FrictionChannel> channels;  // [0] is the bit
  Eigen::RowVectorXd c_bit;
  double d_bit = 0;
  Eigen::RowVectorXd c_torque;
  double d_torque = 0, e_torque = 0;
  Eigen::VectorXd x_op;      // reduced state at the operating point
  double u_op = 0;           // operating-point input [rad/s]
  int order() const { return static_cast<int>(A.rows()); }
};

struct LinearReducedModel {
  Eigen::MatrixXd A, B, C, D;  // y = [bit speed; surface torque]
  double u_op = 0;             // operating point input [rad/s]
  Eigen::Vector2d y_op{0, 0};  // outputs at the operating point
  int order() const { return static_cast<int>(A.rows()); }
};

}  // namespace stickslip::model
