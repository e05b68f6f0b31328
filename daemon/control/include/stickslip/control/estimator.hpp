#pragma once
// Extended Kalman filter on the reduced model, augmented with an integrating disturbance
// (Pannocchia & Rawlings 2003) so the loop is offset-free despite the reduced model's bias.
//
// Augmented state z = [x (r reduced states); d (bit-torque disturbance, N m)]:
//   x' = f(x, u) + E0 d + w_x,   d' = w_d          (E0: how the bit torque enters)
// or, with q_disturbance_rate > 0, z = [x; d; dd] with d' = dd + w_d, dd' = w_dd (a ramp load).
//   y  = surface torque = c_torque x + d_torque + e_torque u + sum_c g_c T_c(v_c) + v
//        (model::surface_torque; H = c_torque + sum_c g_c slope_c cy_c, relinearised each update)
// One measurement (torque) and one integrating disturbance, nd = ny as Pannocchia & Rawlings
// require. The top-drive speed is the model's input (the speed command, which the ideal drive
// follows exactly), so it carries no information for the filter; it is used by the second
// correction below.
//
// Bit-speed bias. Torque alone cannot make the bit-speed estimate offset-free: the friction law
// is nearly flat in speed, so the steady torque hardly depends on the bit speed. But the physics
// gives an exact identity: the string cannot wind up without bound, so the mean bit speed equals
// the mean top-drive speed. The estimator keeps an output bias b on the model's bit speed,
//   b' = (LP(w_td) - LP(w_bit,model) - b) / tau_b        (LP: first-order low-pass tau_lp),
// and reports w_bit = c_bit x + e_bit u + d_bit + b (model::bit_speed at the last input u). In
// steady state the estimate equals the measured top-drive speed, so a controller that drives the
// estimate to r drives the bit to r.
//
// Discretisation: the state and the transition matrix come from the RK4 of predictor.hpp over
// the control period (the input ramps from the previous command to the current one, as the
// plant's slew-limited drive does). Process noise enters where the uncertainty is: the bit
// friction (q_friction E0 E0^T) and the input (q_input B B^T).
#include <Eigen/Dense>

#include "stickslip/control/controller.hpp"
#include "stickslip/control/predictor.hpp"

namespace stickslip::control {

struct EstimatorConfig {
  double q_friction = 1e5;    // bit-torque white noise intensity [(N m)^2 s]
  double q_input = 1e-3;      // input noise intensity [(rad/s)^2 s]
  double q_disturbance = 1e5; // random-walk intensity of d [(N m)^2 / s]
  // Ramp load state: with q_disturbance_rate > 0 the filter also carries the disturbance's rate
  // dd (d' = dd + w_d, dd' = w_dd: an integrated random walk), so a load that ramps in is
  // tracked without the random walk's lag. 0 (the default) keeps the plain random walk, bit for
  // bit. [(N m / s)^2 / s]
  double q_disturbance_rate = 0.0;
  // With the ramp state: the rate decays with this time constant (dd' = -dd / tau + w_dd), so a
  // rate the filter reads into stick-slip does not persist. 0: no decay. [s]
  double tau_disturbance_rate = 0.0;
  double r_torque = 400.0;    // torque measurement variance [(N m)^2]
  double tau_bias = 5.0;      // bias time constant [s]
  double tau_lowpass = 2.0;   // low-pass of the identity [s]
  double h_max = 0.01;        // RK4 step bound [s]
  // After each update the friction channels' speeds are kept from running backwards: an
  // estimate whose bit turns backwards sees the friction torque's sign flipped, its torque
  // sensitivity with it, and locked onto the mirror image of the stick-slip (anti-phase, bit
  // estimates of -40 rad/s on generated wells). The estimate is projected onto speed >= 0 with
  // the filter's covariance as metric (Simon & Chia's estimate projection); P is unchanged.
  bool forward_only = true;
};

class Ekf {
 public:
  Ekf(const model::ReducedModel& m, const EstimatorConfig& cfg, double period);

  // Start at the reduced model's steady state for input u; d from the measured torque.
  void reset(double u, double torque);
  // Propagate over one period while the input ramps u_from -> u_to, then update with m.
  // Returns kOk or kEstimatorReset.
  std::uint32_t update(double u_from, double u_to, const Measurement& m);
  // Propagate over one period without a measurement: a period no tick updated (a stalled
  // wake-up, a busy solver), so that the estimate stays on the plant's clock.
  void predict(double u_from, double u_to);

  const Eigen::VectorXd& x() const { return x_; }
  double disturbance() const { return d_; }
  double disturbance_rate() const { return dd_; }  // 0 unless q_disturbance_rate > 0
  double bias() const { return bias_; }
  double bit_speed() const;           // with the bias, at the last input (reset/update)
  double bit_speed_variance() const;  // c_bit P_xx c_bit^T
  // c_bit P0 c_bit^T, P0 the covariance converged at the operating point (the constructor's).
  double converged_bit_speed_variance() const { return var0_; }
  double predicted_torque(double u) const;  // model::surface_torque(x, u)
  double last_input() const { return u_; }
  // The last update's torque innovation (measured - predicted before the update) [N m] and
  // its predicted variance H P H^T + r [(N m)^2]: their ratio squared is the normalised
  // innovation the model-mismatch monitor averages (control/mismatch.hpp).
  double innovation() const { return innov_; }
  double innovation_variance() const { return innov_var_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  int order() const { return r_; }
  // The bit-friction noise (q_friction E0 E0^T) is scaled by s from the next period on; 1: as
  // configured. The NMPC lowers it while running steady (NmpcConfig::steady_friction). Back at
  // 1 the filter resumes the covariance it would have had unscaled (kept beside it meanwhile).
  void set_friction_noise_scale(double s);
  double friction_noise_scale() const { return friction_scale_; }

 private:
  const model::ReducedModel& m_;
  EstimatorConfig cfg_;
  double period_;
  int r_, substeps_;
  bool ramp_;  // q_disturbance_rate > 0: z = [x; d; dd]
  double rate_decay_ = 1.0;  // exp(-period / tau_disturbance_rate), 1 without decay
  Predictor pred_;
  Eigen::VectorXd x_, xs_;
  void output_jacobian(double u);
  void keep_forward(double u);

  double d_ = 0, dd_ = 0, bias_ = 0, lp_td_ = 0, lp_bit_ = 0, u_ = 0;
  double innov_ = 0, innov_var_ = 0, var0_ = 0;
  double friction_scale_ = 1.0;
  Eigen::MatrixXd Qf_;  // the q_friction part of Q_ over one period (r x r)
  Eigen::MatrixXd Pn_;  // while scaled: the covariance with the friction noise as configured
  Eigen::MatrixXd S_, F_, P_, Q_, tmp_, P0_;
  Eigen::VectorXd H_, PH_;
  Eigen::VectorXd x_init_;
};

}  // namespace stickslip::control
