#pragma once
// The NMPC's constant problem (nmpc.hpp gives the formulation): the reduced model, the
// configuration and everything derived from them when the controller is built (the shooting
// discretisation, the horizon, the wave-pause tick counts). Nothing in it changes afterwards;
// the workspace (nmpc_solve.hpp) is sized from it and the state refers to its model.
#include <vector>

#include "stickslip/control/controller.hpp"
#include "stickslip/control/shooting.hpp"
#include "stickslip/model/reduced_model.hpp"

namespace stickslip::control {

// What the q_torque and q_wave terms take as the torque the top should settle to (nmpc.hpp).
enum class TorqueReference {
  kMean,    // the measured surface torque low-passed over tau_torque
  kSteady,  // towards the prediction model's steady torque at the target (estimated
            // disturbance): (1 - torque_ref_weight) * mean + torque_ref_weight * steady
};

struct NmpcConfig {
  std::vector<double> blocks{1.5, 1.5, 1.5};  // move-block lengths [s]
  double hold = 0.0;          // prediction past the last move, input held [s]
  double h_max = 0.05;        // prediction step bound [s]
  Integrator integrator = Integrator::kAuto;  // how the prediction steps (shooting.hpp)
  double q = 1.0;             // weight on (w_bit - r)^2
  double r_du = 0.0;          // weight on (p_j - p_{j-1})^2
  double band = 0.2;          // soft band on bit speed, fraction of r
  double rho_band = 100.0;    // its penalty weight
  double settle_band = 0;     // the band while a target change from steady running settles
                              // (the wave pause), fraction of r; 0: band. A step is judged by
                              // when the bit enters and stays in a narrow band; a cure by damping,
                              // which a narrow band fights (docs/controllers.md "The settle band")
  double rho_torque = 1e-4;   // penalty weight on torque above Limits::torque_max [1/(N m)^2]
  double q_torque = 0;        // weight on (T_surface - its slow mean)^2 [(rad/s)^2/(N m)^2]
  double tau_torque = 1.0;    // time constant of that mean [s]
  TorqueReference torque_ref = TorqueReference::kMean;
  double torque_ref_weight = 1.0;  // kSteady's share of the steady torque, in [0, 1]
  double torque_follow = 0;   // while running steady (the bit estimate within band for
                              // wave_steady), the reference moves this share, in [0, 1], of the
                              // way to the measured torque: a departure from steady running is a
                              // load change the disturbance estimate has not yet seen
  double steady_friction = 1; // while running steady at a target (the bit estimate within band
                              // for wave_steady, outside the wave pause, the setpoint > 0), the
                              // estimator's bit-friction noise q_friction is scaled by this, in
                              // [0, 1]: a bit slipping steadily has no stick transitions, so a
                              // change of its torque is a load, which goes into the disturbance
                              // (docs/controllers.md "The load step"). 1: as configured
  double q_wave = 0;          // weight on the downward wave (T_surface - T_mean + z_wave (u - r))^2
  double z_wave = 0;          // the pipe's characteristic impedance [N m s/rad]
  double wave_pause = 0;      // q_wave is off for this long after a target change [s]
  double wave_steady = 0;     // ... if the bit estimate stayed within band of the setpoint in
                              // force this long before it [s] (0: after every change)
  bool torque_pause = false;  // q_torque is off in that pause too (a step must accelerate the
                              // string; with a PI drive, where q_wave is 0, the term held it back)
  int max_eval = 40;          // per solve (a cold one, after a reset or track: twice this)
  // A bound on a solve's work in prediction steps (evaluations x the grid's steps per
  // evaluation): a grid with more steps gets fewer evaluations, down to 1. An evaluation's time
  // is about proportional to its steps, so this bounds a solve's time on every grid alike where
  // max_eval bounds only the count. 0: max_eval alone. NmpcProblem::max_eval is the result.
  int max_steps = 0;
  double max_time = 0.004;    // per solve [s]
  double ftol_rel = 1e-8;
  double xtol_rel = 1e-6;
  // A solve stops at a cost this small (NLopt's stopval). The cost is a sum of squares, >= 0,
  // so no plan can be better by more: mean (w_bit - r)^2 of 1e-12 is 1e-6 rad/s RMS, a
  // thousandth of the bus's setpoint step. Without it a settled loop, whose warm start is
  // already optimal (cost ~1e-21), spent 25 evaluations on two line searches in rounding noise.
  double stop_cost = 1e-12;
  double feas_tol = 1e-9;     // [rad/s] tolerance of the constraint check on NLopt's x
  // The loop delay [s]: from the moment the plant was in the state a measurement reports to the
  // moment a setpoint sent at that tick takes effect (sensor delay + actuation delay, the
  // part measured at each step added, Measurement::measured_delay). The estimator runs on measurement
  // time and the prediction starts over the delay with the setpoints in flight (nmpc.hpp).
  double delay = 0;
  KernelChoice kernel = KernelChoice::kAuto;  // fixed-size cost kernel where one exists
};

// Fixed after construction: the owner keeps it const.
struct NmpcProblem {
  // Throws InputError for blocks the formulation cannot take. The estimator and the
  // prediction run on `reduced`.
  NmpcProblem(model::ReducedModel reduced, const NmpcConfig& config, double control_period,
              const Limits& hard_limits);
  // The estimator on `reduced`, the cost's prediction on `prediction`, a model in the same
  // coordinates (the linear MPC: the EKF on the nonlinear model, the prediction on its tangent,
  // linear_mpc.hpp). Throws InputError if the orders differ.
  NmpcProblem(model::ReducedModel reduced, model::ReducedModel prediction,
              const NmpcConfig& config, double control_period, const Limits& hard_limits);

  model::ReducedModel model;       // the estimator's
  model::ReducedModel prediction;  // the cost's and the prediction over the loop delay
  NmpcConfig cfg;
  double period = 0;          // control period [s]
  Limits limits;
  int moves = 0;              // decision variables: one knot per block
  ShootingProblem shooting;   // the cost's constant part: step counts and sizes per segment
  int max_eval = 0;           // a solve's evaluation budget: cfg.max_eval within cfg.max_steps
  double horizon = 0;         // blocks plus hold [s]
  long pause_ticks = 0;       // wave_pause in control periods
  long steady_need = 0;       // wave_steady in control periods
  int history = 0;            // setpoints kept for the delay: covers delay + kMaxAge, 2 periods more
  double delay_step = 0;      // longest RK4 step of the prediction over the delay [s] (10 ms, less for a fast pole)
  static constexpr double kMaxAge = 0.1;  // [s] largest Measurement::measured_delay taken (longer: clamped)
};

}  // namespace stickslip::control
