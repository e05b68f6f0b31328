#pragma once
// Linear balanced truncation and residualization (section 3.1): Lyapunov Gramians, square-root
// balancing (Cholesky factors, SVD of Lo^T Lc), truncation and residualization, DC gains.
//
// Convention (as printed in Example 3.1): x = T xbar, xbar = Tinv x, with T = Lc V S^-1/2 and
// Tinv = S^-1/2 U^T Lo^T where Lo^T Lc = U S V^T.
#include <Eigen/Dense>
#include <string>

namespace stickslip::reduction {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  int order() const { return static_cast<int>(A.rows()); }
};

// Solves A X + X A^T + Q = 0 by Bartels-Stewart on the real Schur form of A. A must be stable
// (throws std::runtime_error if lambda_i + lambda_j is (nearly) zero). O(n^3 + n^4/...) with
// dense solves per Schur block: ~10 ms for n = 88.
Eigen::MatrixXd lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);
// The same through the n^2 x n^2 Kronecker system: a reference for small n (tests).
Eigen::MatrixXd lyapunov_kronecker(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

// Wc: A Wc + Wc A^T + B B^T = 0;  Wo: A^T Wo + Wo A + C^T C = 0.
Eigen::MatrixXd controllability_gramian(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);
Eigen::MatrixXd observability_gramian(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);

struct Balancing {
  Eigen::VectorXd sigma;   // Hankel singular values sqrt(eig(Wc Wo)), descending, all n
  int rank = 0;            // how many are > rel_tol * sigma_1: the balanced states kept in T
  Eigen::MatrixXd T;       // n x rank: x = T xbar
  Eigen::MatrixXd Tinv;    // rank x n: xbar = Tinv x (Tinv T = I)
};

// Square-root balancing. Both Gramians must be symmetric positive (semi)definite: a Cholesky
// factor is used when it exists, else a symmetric eigen-factor (a numerically semidefinite
// Gramian of a long string). Throws InputError naming `what` if a Gramian is not finite, has a
// significantly negative eigenvalue (not a Gramian), or is zero.
Balancing balance(const Eigen::MatrixXd& Wc, const Eigen::MatrixXd& Wo,
                  const std::string& what = "Gramian", double rel_tol = 1e-13);

StateSpace transform(const StateSpace& s, const Balancing& b);  // (Tinv A T, Tinv B, C T, D)
StateSpace truncate(const StateSpace& balanced, int r);
// Balanced residualization (singular perturbation: xbar2' = 0): keeps the DC gain.
StateSpace residualize(const StateSpace& balanced, int r);
Eigen::MatrixXd dc_gain(const StateSpace& s);  // D - C A^-1 B
bool is_stable(const Eigen::MatrixXd& A, double margin = 0.0);  // max Re(eig) < -margin
double max_real_eig(const Eigen::MatrixXd& A);

// Balanced truncation to r states of a system that may have unstable modes: the unstable part
// (Re(lambda) >= -stab_margin) is kept whole, the stable part is balanced and truncated to
// r - (number unstable). Returns the reduced system; `hankel` gets the stable part's values and
// `unstable` the number of kept unstable modes. Throws InputError if r < that number.
StateSpace reduce_linear(const StateSpace& s, int r, Eigen::VectorXd* hankel, int* unstable,
                         double stab_margin = 1e-9);

}  // namespace stickslip::reduction
