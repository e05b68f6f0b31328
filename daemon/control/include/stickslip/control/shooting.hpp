#pragma once
// The NMPC's single-shooting cost and its exact gradient (nmpc.hpp gives the formulation).
//
// One evaluation integrates the reduced model over the horizon with classic RK4, then sweeps the
// adjoint of the same steps back from the horizon's end, so the gradient is exact for the
// discretised prediction and costs about one more pass whatever the number of moves. Each RK4
// step is applied as a precomputed affine map of the state, the stage inputs and the stage
// friction torques (shooting.cpp explains it), so what is left per stage is the scalar chain of
// friction laws. It is the solver's inner loop (tens of evaluations per solve, ~100 steps each),
// and with 2..6 states Eigen's dynamic-size arithmetic spends most of its time on loop and size
// bookkeeping. So the kernel is a template on (order, moves, friction channels), instantiated
// with fixed sizes for the common shapes ("4x3"), with a fixed order for any other number of
// moves ("4xn"), and with Eigen::Dynamic for everything else; make_shooting_cost() picks one.
// All compute the same numbers (tests/control/test_shooting.cpp checks them against each other
// and against a stage-by-stage RK4).
// All workspaces are members sized by the constructor: evaluate() allocates nothing.
#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "stickslip/model/reduced_model.hpp"

namespace stickslip::control {

// How the prediction steps the reduced model (shooting.cpp).
//  kRk4: classic RK4, four friction laws per step in a serial chain.
//  kRosenbrock: the linearly implicit midpoint rule, x+ = x + h (I - h/2 J)^-1 f(x, t + h/2),
//    J the Jacobian with the friction slope at the step's start (a rank-one update of A, applied
//    by Sherman-Morrison): one friction law per step, second order, A-stable in A.
//  kExpRk4: Cox & Matthews' exponential RK4 (ETDRK4): the linear part e^{hA} exact, the
//    friction, input and disturbance through phi-functions of hA at RK4's four stages; fourth
//    order, and a fast stable mode of A (a pole at -140 1/s that a 7-state cut keeps) does not
//    bound the step as it bounds explicit RK4's (h <= 1/rho(J)).
//  kAuto (NmpcConfig only): kRk4 where RK4's step bound 1/rho(J) is no shorter than h_max,
//    else kExpRk4 at h_max (nmpc_problem.cpp); resolved before a kernel is built.
enum class Integrator { kRk4, kRosenbrock, kExpRk4, kAuto };

// The constant part of the cost, fixed when the controller is built.
struct ShootingProblem {
  Integrator integrator = Integrator::kRk4;
  std::vector<double> blocks;  // move-block lengths [s]
  std::vector<int> steps;      // RK4 steps per block, then the hold segment if any
  std::vector<double> h;       // step size per segment [s]
  double horizon = 0;          // total prediction length [s]
  double q = 1, r_du = 0, band = 0.2, rho_band = 0, rho_torque = 0;
  double q_torque = 0;  // weight on (T_surface - torque_ref)^2: the torsional wave at the top
  double q_wave = 0;    // weight on (T_surface - torque_ref + z_wave (u - r))^2: the wave sent down
  double z_wave = 0;    // the pipe's characteristic impedance [N m s/rad]
  double torque_max = INFINITY;
  // Prediction steps of one evaluation (all segments).
  int total_steps() const {
    int n = 0;
    for (int k : steps) n += k;
    return n;
  }
};

// What changes from solve to solve: the estimate and the setpoint in force.
struct ShootingStart {
  const Eigen::VectorXd* x0 = nullptr;  // estimated reduced state
  double disturbance = 0;               // integrating bit-torque disturbance (along E0)
  double bias = 0;                      // bit-speed output bias
  double target = 0;                    // bit-speed target r
  double u_prev = 0;                    // setpoint in force (p_{-1})
  double torque_ref = 0;                // slow mean of the measured surface torque [N m]
  double wave_scale = 1;                // multiplies q_wave (0 while a target change settles)
  double torque_scale = 1;              // multiplies q_torque (0 in the pause with torque_pause)
  double band_scale = 1;                // multiplies band (settle_band / band in the pause)
};

class ShootingCost {
 public:
  virtual ~ShootingCost() = default;
  // Cost at the knots p[0..moves-1]; the gradient into grad (moves values) unless null.
  virtual double evaluate(const double* p, double* grad, const ShootingStart& s) noexcept = 0;
  // "4x3" for a fixed-size kernel, "4xn" for a fixed order with any number of moves, "dynamic"
  // otherwise (for the bench and tests).
  virtual const char* shape() const noexcept = 0;
};

enum class KernelChoice { kAuto, kDynamic };

// Throws InputError if the problem does not match the model (sizes, steps).
std::unique_ptr<ShootingCost> make_shooting_cost(const model::ReducedModel& m,
                                                 const ShootingProblem& pb,
                                                 KernelChoice choice = KernelChoice::kAuto);

}  // namespace stickslip::control
