#pragma once
// Fixed-step RK4 of the reduced model with exact discrete forward sensitivities, stage by stage:
// the estimator's (sensitivity to the initial state: the transition matrix), and the reference
// the NMPC's shooting kernel is tested against, cost and gradient (the kernel applies the same
// RK4 step as an affine map and takes its gradient by the adjoint, shooting.cpp).
//
//   x' = A x + B u + f0 + E0 * d + sum_c E_c T_c(cy_c x + du_c u + dy_c)   (model::rhs + E0 d)
// d is a constant bit-torque disturbance (the estimator's integrating disturbance). Sensitivity
// columns S_j = dx/dp_j follow  S_j' = Jx S_j + Ju du/dp_j (+ E0 for the column of d), with
// Ju = B + sum_c slope_c du_c E_c (the residualized model's direct channel-speed term).
// Differentiating the RK4 stages themselves makes the gradient exact for the discretised
// prediction (what the optimiser minimises), not an approximation of the continuous one.
// All workspaces are allocated by the constructor; step() allocates nothing.
#include <Eigen/Dense>

#include "stickslip/model/reduced_model.hpp"

namespace stickslip::control {

// The input at one RK4 stage time and its derivative with respect to the parameters:
// du/dp_{i0} = w0, du/dp_{i1} = w1 (an index < 0 means none).
struct InputPoint {
  double u = 0;
  int i0 = -1, i1 = -1;
  double w0 = 0, w1 = 0;
};

class Predictor {
 public:
  // `columns`: number of sensitivity columns (0: none). `dist_column`: the column that is the
  // sensitivity to d (forcing E0), or -1.
  Predictor(const model::ReducedModel& m, int columns, int dist_column = -1);

  // One step of size h. `u` holds the input at t, t + h/2, t + h. S may be null (no sensitivity).
  void step(Eigen::VectorXd& x, Eigen::MatrixXd* S, double h, double d, const InputPoint u[3]);

  // xdot = f(x, u) + E0 d
  void f(const Eigen::VectorXd& x, double u, double d, Eigen::VectorXd& xdot) const;
  // K = Jx S + (input and disturbance forcing)
  void fs(const Eigen::VectorXd& x, const Eigen::MatrixXd& S, const InputPoint& u,
          Eigen::MatrixXd& K);

  const model::ReducedModel& model() const { return m_; }
  int order() const { return m_.order(); }

 private:
  const model::ReducedModel& m_;
  int cols_, dist_col_;
  Eigen::VectorXd e_dist_, k1_, k2_, k3_, k4_, xs_;
  Eigen::MatrixXd K1_, K2_, K3_, K4_, Ss_;
  Eigen::RowVectorXd row_;
};

// Where the integrating disturbance d enters: the model's e_disturbance where set (the linear
// MPC's tangent model: its nonlinear model's E0); else the bit channel's E0; for a model without
// friction channels (the commissioned linear model), the input direction B scaled by 1e-3 (d then reads roughly in N m:
// 1 kN m of bit torque ~ 1 rad/s of top-drive speed on a 339 N m s/rad string).
Eigen::VectorXd disturbance_direction(const model::ReducedModel& m);

// Largest |eigenvalue| of the model's Jacobian at its operating point: sets the RK4 step.
double spectral_radius(const model::ReducedModel& m);

// The longest RK4 step of the estimator and the prediction over the loop delay (h_max, 10 ms
// by default) that keeps the model's fastest pole stable: 2 / rho, inside RK4's limit of 2.79 on
// the negative real axis. It binds only for a pole faster than 200 1/s (an 8-state cut keeps
// one at -445 to -513 1/s, where 10 ms steps diverge).
double rk4_stable_step(const model::ReducedModel& m, double h_max);

// Steady state of the reduced model for input u and disturbance d by Newton's method
// (allocates; not for the real-time path). Returns false if it did not converge.
bool steady_state(const model::ReducedModel& m, double u, double d, Eigen::VectorXd& x);

// The surface torque of the model at rest at input u with disturbance d (its steady state, by
// Newton from the last one found): what the torque settles to once the string turns steadily at
// u. Preallocated, for the real-time path: `torque` allocates nothing. Where Newton does not
// converge within its few iterations it keeps the last converged state and says so.
class SteadyTorque {
 public:
  explicit SteadyTorque(const model::ReducedModel& m);
  // Returns false (and the torque at the last converged state) if Newton did not converge.
  bool torque(double u, double d, double& out);
  const Eigen::VectorXd& state() const { return x_; }

 private:
  const model::ReducedModel& m_;
  Predictor p_;
  Eigen::VectorXd x_, xn_, F_, dx_;
  Eigen::MatrixXd J_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

}  // namespace stickslip::control
