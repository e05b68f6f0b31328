#pragma once
// Linearization of the string about steady rotation, in eq. 3.27's state order
// [w_0..w_{n-1}, phi_0..phi_{n-1}, (w_td, xi)]. Outputs: y = [bit speed; surface torque].
#include <Eigen/Dense>
#include <vector>

#include "stickslip/plant/model.hpp"

namespace stickslip::plant {

struct LinearModel {
  Eigen::MatrixXd A, B, C, D;  // x' = A dx + B du, dy = C dx + D du
  Eigen::VectorXd x0;          // operating point (thesis order)
  double u0 = 0;               // input at the operating point
  Eigen::Vector2d y0;          // outputs at the operating point
};

LinearModel linearize(const Model& m, const Params& p, double omega);

// Permutation helpers between Layout order and thesis order.
Eigen::VectorXd to_thesis_order(const Model& m, const double* x_layout);
std::vector<double> from_thesis_order(const Model& m, const Eigen::VectorXd& x);

struct Mode {
  double frequency;  // damped natural frequency |Im(lambda)| [rad/s]
  double damping;    // damping ratio -Re/|lambda|
  double period() const;
};
// Oscillatory modes of A, lowest first.
std::vector<Mode> modes(const Eigen::MatrixXd& A);

// Undamped natural frequencies of the string with its top held fixed and bottom free
// (eigenvalues of J^-1 K), lowest first [rad/s].
std::vector<double> fixed_top_frequencies(const Model& m);

}  // namespace stickslip::plant
