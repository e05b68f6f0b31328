#pragma once
// Empirical Gramians (Lall, Marsden & Glavaski 1999; thesis Definitions 3.1, 3.2), centred on a
// steady state, in scaled coordinates.
//
//   Wc = sum_l sum_m 1/(r s c_m^2) int (x^{lm}(t) - x_ss)(x^{lm}(t) - x_ss)^T dt,
//        x^{lm}: response to the impulse u = u_ss + c_m T_l delta(t), T_l in {+1, -1};
//   Wo = sum_l sum_m 1/(r s c_m^2) int Psi^{lm}(t) dt,
//        Psi_ij = (y^{ilm} - y_ss)^T (y^{jlm} - y_ss), y^{ilm}: output from x(0) = x_ss + c_m T_l e_i.
// The plant is input-affine with a constant input vector b, so the impulse is the initial jump
// x(0) = x_ss + c_m T_l b, which is how it is simulated (no need for a numerical delta).
//
// The integrals run on a time grid that starts fine (dt_min) and grows geometrically to dt_max,
// so the fast, overdamped element modes are integrated accurately, up to a horizon H. The rest
// of each integral (t > H) can be closed with the linearization (tail closure): the deviation
// left at H is small by then, the system is locally linear, and
//   int_H^inf x x^T dt = X with A X + X A^T + x(H) x(H)^T = 0,
//   int_H^inf y_i . y_j dt = x_i(H)^T Wo_lin x_j(H).
// For a linear system the result equals the Lyapunov Gramians up to quadrature error.
//
// Gramians are kept per perturbation size, so any subset of sizes is a weighted sum of them and
// the automatic choice of sizes needs no further simulation.
#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <vector>

namespace stickslip::reduction {

// Simulates the system from x(0) = x_ss + dx0 (scaled deviation) with the input at u_ss and
// reports scaled deviations at the grid times (times[0] = 0).
class TrajectorySource {
 public:
  virtual ~TrajectorySource() = default;
  virtual int states() const = 0;
  virtual int outputs() const = 0;
  // dX: states x times (or nullptr), dY: outputs x times. Returns false on solver failure.
  virtual bool run(const Eigen::VectorXd& dx0, const std::vector<double>& times,
                   Eigen::MatrixXd* dX, Eigen::MatrixXd& dY, Eigen::VectorXd& dx_end) = 0;
};
using SourceFactory = std::function<std::unique_ptr<TrajectorySource>()>;

struct EmpiricalOptions {
  std::vector<double> sizes{0.01, 0.05, 0.1};  // c_m, scaled units
  double horizon = 4.0;       // [s]
  double dt_min = 1e-4, dt_max = 0.01, growth = 1.25;
  int threads = 2;
  // Tail closure with the scaled linearization (nullptr: none; integrals stop at the horizon).
  const Eigen::MatrixXd* tail_A = nullptr;
  const Eigen::MatrixXd* tail_C = nullptr;
  std::function<void(int done, int total)> progress;  // called from one thread at a time
};

struct EmpiricalGramians {
  std::vector<double> sizes;
  std::vector<Eigen::MatrixXd> Wc_size, Wo_size;  // per size, 1/(r c^2)-weighted over T_l
  Eigen::MatrixXd Wc(const std::vector<int>& subset) const;  // mean over the chosen sizes
  Eigen::MatrixXd Wo(const std::vector<int>& subset) const;
  int simulations = 0;
  double sim_seconds = 0;      // summed over threads
  double wall_seconds = 0;
  double tail_fraction_c = 0;  // trace share of the tail closure
  double tail_fraction_o = 0;
  int failures = 0;
};

std::vector<double> time_grid(const EmpiricalOptions& o);

// b: scaled input vector (impulse direction). Throws InputError when a simulation fails.
EmpiricalGramians empirical_gramians(const SourceFactory& make, const Eigen::VectorXd& b,
                                     const EmpiricalOptions& o);

// x' = A x, y = C x (deviations), exact sampling by matrix exponentials: for tests and for
// linear models.
SourceFactory linear_source(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);
// x' = f(x, u), y = h(x) around (x_ss, u_ss), fixed-step RK4 with `substeps` per grid step.
SourceFactory function_source(std::function<Eigen::VectorXd(const Eigen::VectorXd&, double)> f,
                              std::function<Eigen::VectorXd(const Eigen::VectorXd&)> h,
                              const Eigen::VectorXd& x_ss, double u_ss, int substeps = 4);

}  // namespace stickslip::reduction
