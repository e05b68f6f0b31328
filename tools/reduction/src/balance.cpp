#include "stickslip/reduction/balance.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <vector>

#include "stickslip/common/error.hpp"

namespace stickslip::reduction {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd lyapunov_kronecker(const MatrixXd& A, const MatrixXd& Q) {
  const long n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  // vec(A X + X A^T) = (I (x) A + A (x) I) vec(X)
  MatrixXd K = MatrixXd::Zero(n * n, n * n);
  for (long i = 0; i < n; ++i)
    for (long j = 0; j < n; ++j) {
      K.block(i * n, j * n, n, n) += I(i, j) * A;
      K.block(i * n, j * n, n, n) += A(i, j) * I;
    }
  const VectorXd q = -Eigen::Map<const VectorXd>(Q.data(), n * n);
  const VectorXd x = K.partialPivLu().solve(q);
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

MatrixXd lyapunov(const MatrixXd& A, const MatrixXd& Q) {
  const long n = A.rows();
  if (n == 0) return MatrixXd(0, 0);
  Eigen::RealSchur<MatrixXd> schur(A);
  if (schur.info() != Eigen::Success) throw std::runtime_error("lyapunov: Schur form failed");
  const MatrixXd& S = schur.matrixT();
  const MatrixXd& U = schur.matrixU();
  // S Y + Y S^T = F,  F = -U^T Q U;  X = U Y U^T.  Column j of Y S^T = sum_{k>=j} S(j,k) y_k.
  const MatrixXd F = -(U.transpose() * Q * U);
  MatrixXd Y = MatrixXd::Zero(n, n);
  const MatrixXd I = MatrixXd::Identity(n, n);
  long j = n - 1;
  while (j >= 0) {
    const bool pair = j > 0 && std::abs(S(j, j - 1)) > 0.0;
    if (!pair) {
      VectorXd rhs = F.col(j);
      for (long k = j + 1; k < n; ++k) rhs -= S(j, k) * Y.col(k);
      const MatrixXd M = S + S(j, j) * I;
      Eigen::PartialPivLU<MatrixXd> lu(M);
      const double cond = lu.rcond();
      if (!(cond > 1e-14)) throw std::runtime_error("lyapunov: A has eigenvalues with lambda_i + lambda_j ~ 0 (not stable)");
      Y.col(j) = lu.solve(rhs);
      j -= 1;
    } else {
      const long a = j - 1, b = j;
      VectorXd ra = F.col(a), rb = F.col(b);
      for (long k = b + 1; k < n; ++k) {
        ra -= S(a, k) * Y.col(k);
        rb -= S(b, k) * Y.col(k);
      }
      // [S + s_aa I, s_ab I; s_ba I, S + s_bb I] [y_a; y_b] = [ra; rb]
      MatrixXd M(2 * n, 2 * n);
      M << S + S(a, a) * I, S(a, b) * I, S(b, a) * I, S + S(b, b) * I;
      VectorXd r(2 * n);
      r << ra, rb;
      Eigen::PartialPivLU<MatrixXd> lu(M);
      if (!(lu.rcond() > 1e-14)) throw std::runtime_error("lyapunov: A has eigenvalues with lambda_i + lambda_j ~ 0 (not stable)");
      const VectorXd y = lu.solve(r);
      Y.col(a) = y.head(n);
      Y.col(b) = y.tail(n);
      j -= 2;
    }
  }
  MatrixXd X = U * Y * U.transpose();
  return 0.5 * (X + X.transpose());
}

MatrixXd controllability_gramian(const MatrixXd& A, const MatrixXd& B) {
  return lyapunov(A, B * B.transpose());
}
MatrixXd observability_gramian(const MatrixXd& A, const MatrixXd& C) {
  return lyapunov(A.transpose(), C.transpose() * C);
}

namespace {
// W = L L^T with L square (Cholesky when possible, else eigen-factor of the PSD part).
MatrixXd sqrt_factor(const MatrixXd& W0, const std::string& what) {
  if (!W0.allFinite()) throw InputError(what, "has non-finite entries (a simulation diverged?)");
  const MatrixXd W = 0.5 * (W0 + W0.transpose());
  const double scale = W.diagonal().cwiseAbs().maxCoeff();
  if (!(scale > 0)) throw InputError(what, "is zero: no input reaches the states, or no state reaches the outputs");
  Eigen::LLT<MatrixXd> llt(W);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(W);
  const VectorXd& l = es.eigenvalues();
  if (l(0) < -1e-8 * l(l.size() - 1))
    throw InputError(what, "is not positive semidefinite: smallest eigenvalue " +
                               std::to_string(l(0)) + ", largest " + std::to_string(l(l.size() - 1)) +
                               " (perturbation sizes outside the region where the system is stable, or too short a horizon)");
  return es.eigenvectors() * l.cwiseMax(0.0).cwiseSqrt().asDiagonal();
}
}  // namespace

Balancing balance(const MatrixXd& Wc, const MatrixXd& Wo, const std::string& what,
                  double rel_tol) {
  const MatrixXd Lc = sqrt_factor(Wc, "controllability " + what);
  const MatrixXd Lo = sqrt_factor(Wo, "observability " + what);
  Eigen::JacobiSVD<MatrixXd> svd(Lo.transpose() * Lc, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Balancing b;
  b.sigma = svd.singularValues();
  const double s1 = b.sigma(0);
  if (!(s1 > 0)) throw InputError(what, "balancing: all Hankel singular values are zero");
  b.rank = 0;
  while (b.rank < b.sigma.size() && b.sigma(b.rank) > rel_tol * s1) ++b.rank;
  const long k = b.rank;
  const VectorXd is = b.sigma.head(k).cwiseSqrt().cwiseInverse();
  b.T = Lc * svd.matrixV().leftCols(k) * is.asDiagonal();
  b.Tinv = is.asDiagonal() * svd.matrixU().leftCols(k).transpose() * Lo.transpose();
  return b;
}

StateSpace transform(const StateSpace& s, const Balancing& b) {
  return StateSpace{b.Tinv * s.A * b.T, b.Tinv * s.B, s.C * b.T, s.D};
}

StateSpace truncate(const StateSpace& s, int r) {
  return StateSpace{s.A.topLeftCorner(r, r), s.B.topRows(r), s.C.leftCols(r), s.D};
}

StateSpace residualize(const StateSpace& s, int r) {
  const long n = s.A.rows(), q = n - r;
  if (q == 0) return s;
  const auto A11 = s.A.topLeftCorner(r, r), A12 = s.A.topRightCorner(r, q);
  const auto A21 = s.A.bottomLeftCorner(q, r);
  const MatrixXd A22 = s.A.bottomRightCorner(q, q);
  Eigen::PartialPivLU<MatrixXd> lu(A22);
  if (!(lu.rcond() > 1e-14)) throw InputError("residualization", "A22 of the discarded states is singular");
  const MatrixXd X = lu.solve(A21), Y = lu.solve(s.B.bottomRows(q));
  return StateSpace{A11 - A12 * X, s.B.topRows(r) - A12 * Y, s.C.leftCols(r) - s.C.rightCols(q) * X,
                    s.D - s.C.rightCols(q) * Y};
}

MatrixXd dc_gain(const StateSpace& s) { return s.D - s.C * s.A.partialPivLu().solve(s.B); }

double max_real_eig(const MatrixXd& A) {
  if (A.rows() == 0) return -INFINITY;
  Eigen::EigenSolver<MatrixXd> es(A, false);
  return es.eigenvalues().real().maxCoeff();
}
bool is_stable(const MatrixXd& A, double margin) { return max_real_eig(A) < -margin; }

StateSpace reduce_linear(const StateSpace& s, int r, VectorXd* hankel, int* unstable,
                         double stab_margin) {
  const long n = s.A.rows();
  Eigen::EigenSolver<MatrixXd> es(s.A, true);
  const Eigen::VectorXcd lam = es.eigenvalues();
  const Eigen::MatrixXcd X = es.eigenvectors();
  // real basis of the unstable invariant subspace
  std::vector<VectorXd> cols;
  for (long i = 0; i < n; ++i) {
    if (lam(i).real() < -stab_margin) continue;
    if (lam(i).imag() < -1e-12) continue;  // the conjugate's partner adds both parts
    cols.push_back(X.col(i).real());
    if (lam(i).imag() > 1e-12) cols.push_back(X.col(i).imag());
  }
  const long k = static_cast<long>(cols.size());
  if (unstable) *unstable = static_cast<int>(k);
  if (k > r)
    throw InputError("linear reduction", "the linearization has " + std::to_string(k) +
                                             " unstable modes, more than the order " + std::to_string(r));
  if (k == 0) {
    const Balancing b = balance(controllability_gramian(s.A, s.B),
                                observability_gramian(s.A, s.C), "linear Gramian");
    if (hankel) *hankel = b.sigma;
    if (b.rank < r) throw InputError("linear reduction", "Gramians have rank " + std::to_string(b.rank) + " < order");
    return truncate(transform(s, b), r);
  }
  MatrixXd Vu(n, k);
  for (long i = 0; i < k; ++i) Vu.col(i) = cols[static_cast<size_t>(i)];
  Eigen::HouseholderQR<MatrixXd> qr(Vu);
  const MatrixXd Q = qr.householderQ();
  Vu = Q.leftCols(k);
  const MatrixXd Qs = Q.rightCols(n - k);  // orthogonal complement
  // Block-triangularize in [Vu, Qs]: A' = [Auu Aus; 0 Ass]; decouple with a Sylvester solve:
  // Auu Z - Z Ass = -Aus  => x = Vu xu + (Qs + Vu Z) xs gives block diagonal form.
  const MatrixXd Auu = Vu.transpose() * s.A * Vu, Aus = Vu.transpose() * s.A * Qs,
                 Ass = Qs.transpose() * s.A * Qs;
  // Kronecker solve (k small): (I (x) Auu - Ass^T (x) I) vec(Z) = -vec(Aus)
  const long m = n - k;
  MatrixXd K = MatrixXd::Zero(k * m, k * m);
  for (long a = 0; a < m; ++a)
    for (long b = 0; b < m; ++b) {
      if (a == b) K.block(a * k, b * k, k, k) += Auu;
      K.block(a * k, b * k, k, k) -= Ass(b, a) * MatrixXd::Identity(k, k);
    }
  const VectorXd z = K.partialPivLu().solve(-Eigen::Map<const VectorXd>(Aus.data(), k * m));
  const MatrixXd Z = Eigen::Map<const MatrixXd>(z.data(), k, m);
  const MatrixXd Vs = Qs + Vu * Z;
  MatrixXd Tb(n, n);
  Tb << Vu, Vs;
  const MatrixXd Ti = Tb.inverse();
  const MatrixXd Ab = Ti * s.A * Tb, Bb = Ti * s.B, Cb = s.C * Tb;
  StateSpace st{Ab.bottomRightCorner(m, m), Bb.bottomRows(m), Cb.rightCols(m), s.D};
  const Balancing b = balance(controllability_gramian(st.A, st.B), observability_gramian(st.A, st.C),
                              "linear Gramian (stable part)");
  if (hankel) *hankel = b.sigma;
  if (b.rank < r - k) throw InputError("linear reduction", "stable part's Gramians rank too low");
  const StateSpace sr = truncate(transform(st, b), static_cast<int>(r - k));
  StateSpace out;
  out.A = MatrixXd::Zero(r, r);
  out.A.topLeftCorner(k, k) = Ab.topLeftCorner(k, k);
  out.A.bottomRightCorner(r - k, r - k) = sr.A;
  out.B.resize(r, s.B.cols());
  out.B << Bb.topRows(k), sr.B;
  out.C.resize(s.C.rows(), r);
  out.C << Cb.leftCols(k), sr.C;
  out.D = s.D;
  return out;
}

}  // namespace stickslip::reduction
