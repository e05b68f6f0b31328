#pragma once
// The string model as the reduction sees it, and the reduced model of eq. 3.23-3.24.
//
// In thesis order the plant's right-hand side is affine except for the friction laws:
//   f(x, u) = A0 x + B0 u + sum_c g_c T_c(w_c(x)) + fc
// (A0, B0: the friction-free linear part; g_c: -1/j_e on element e's speed; fc: constant).
// decompose() builds that split from the plant library and checks it against plant::rhs, so a
// plant change that adds another nonlinearity is caught instead of silently reduced wrongly.
// Then x1bar' = P T f(T^-1 [x1bar; x2bar_ss], u) is, exactly,
//   xr' = (W A0 V) xr + (W B0) u + sum_c (W g_c) T_c(c_c V xr + w_c,ss) + W (A0 x_ss + fc)
// with V = Tx T P^T, W = P T^-1 Tx^-1: O(r^2) per evaluation instead of O(n).
#include <Eigen/Dense>
#include <vector>

#include "stickslip/model/reduced_model.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/model.hpp"
#include "stickslip/reduction/empirical.hpp"

namespace stickslip::reduction {

struct PlantAffine {
  int n = 0;
  Eigen::MatrixXd A0;
  Eigen::VectorXd B0, fc;
  struct Channel {
    int element = 0;
    int state = 0;             // thesis index of the element's speed
    Eigen::VectorXd g;         // n
    plant::FrictionLaw law;
  };
  std::vector<Channel> channels;  // [0] bit, then wall elements
  // outputs: bit speed = c_bit x; surface torque = c_torque x + e_torque u
  Eigen::RowVectorXd c_bit, c_torque;
  double e_torque = 0;
  Eigen::VectorXd rhs(const Eigen::VectorXd& x, double u) const;  // thesis order, for checks
};

// Throws InputError if the split does not reproduce plant::rhs (relative 1e-8).
PlantAffine decompose(const plant::Model& m, const plant::Params& p);

// The scaling of section 3.2: Tx = diag(|x_ss|), Tu = u_ss, Ty = diag(|y_ss|), with
// replacements where a steady value is (near) zero (see docs/commissioning.md):
//   speeds -> omega (or 1 rad/s at omega = 0); twists -> the largest steady twist of the string,
//   else mu N r of the bit / k_i, else 1e-3 rad; PI integrator -> same rule through k_i;
//   surface torque -> |steady torque|, else mu N r of the bit, else 1 N m.
struct Scaling {
  Eigen::VectorXd x;        // n (thesis order)
  double u = 1;
  Eigen::Vector2d y{1, 1};
  std::vector<int> replaced;  // states whose steady value was zero and got a replacement scale
};
Scaling make_scaling(const plant::Model& m, const plant::Params& p, double omega);

// Reduced model by projection x = x_ss + V xr, xr' = W f(x, u) (truncation).
model::ReducedModel project_truncation(const PlantAffine& pa, const Eigen::MatrixXd& V,
                                       const Eigen::MatrixXd& W, const Eigen::VectorXd& x_ss,
                                       double u_ss);
// Residualization of the discarded balanced states: xbar2' = 0 with the friction torques
// treated as inputs; the (small) direct path from a channel's torque to its own speed through
// the discarded states is dropped; its size is returned in *loop_gain (|dw/dT * dT/dw| at the
// operating point, should be << 1). Tfull: n x k, Tinv_full: k x n physical balancing (k >= r).
model::ReducedModel project_residualization(const PlantAffine& pa, const Eigen::MatrixXd& Tfull,
                                            const Eigen::MatrixXd& Tinv_full, int r,
                                            const Eigen::VectorXd& x_ss, double u_ss,
                                            double* loop_gain);

// Trajectories of the full string (CVODE Simulator) for the empirical Gramians: scaled
// deviations of the thesis-order state and of [bit speed; surface torque] from the steady state.
// The factory keeps a reference to m; every source it makes owns its own simulator.
SourceFactory plant_source(const plant::Model& m, const plant::SimOptions& so, const Scaling& s,
                           const Eigen::VectorXd& x_ss, double u_ss, const Eigen::Vector2d& y_ss);

}  // namespace stickslip::reduction
