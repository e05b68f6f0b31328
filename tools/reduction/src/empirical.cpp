#include "stickslip/reduction/empirical.hpp"

#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include "stickslip/common/error.hpp"
#include "stickslip/reduction/balance.hpp"

namespace stickslip::reduction {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::vector<double> time_grid(const EmpiricalOptions& o) {
  std::vector<double> t{0.0};
  double dt = o.dt_min;
  while (t.back() < o.horizon - 1e-12) {
    t.push_back(std::min(o.horizon, t.back() + dt));
    dt = std::min(o.dt_max, dt * o.growth);
  }
  return t;
}

MatrixXd EmpiricalGramians::Wc(const std::vector<int>& subset) const {
  MatrixXd W = MatrixXd::Zero(Wc_size[0].rows(), Wc_size[0].cols());
  for (int i : subset) W += Wc_size[static_cast<size_t>(i)];
  return W / static_cast<double>(subset.size());
}
MatrixXd EmpiricalGramians::Wo(const std::vector<int>& subset) const {
  MatrixXd W = MatrixXd::Zero(Wo_size[0].rows(), Wo_size[0].cols());
  for (int i : subset) W += Wo_size[static_cast<size_t>(i)];
  return W / static_cast<double>(subset.size());
}

EmpiricalGramians empirical_gramians(const SourceFactory& make, const VectorXd& b,
                                     const EmpiricalOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::unique_ptr<TrajectorySource> first = make();
  const int n = first->states(), p = first->outputs();
  const std::vector<double> t = time_grid(o);
  const long N = static_cast<long>(t.size());
  VectorXd w(N);  // trapezoid weights
  w.setZero();
  for (long k = 1; k < N; ++k) {
    const double h = t[static_cast<size_t>(k)] - t[static_cast<size_t>(k - 1)];
    w(k - 1) += 0.5 * h;
    w(k) += 0.5 * h;
  }
  const int S = static_cast<int>(o.sizes.size());
  // jobs: per size m and sign l: one controllability run, n observability runs
  struct Job {
    int m, l, i;  // i = -1: controllability
  };
  std::vector<Job> jobs;
  for (int m = 0; m < S; ++m)
    for (int l = 0; l < 2; ++l) {
      jobs.push_back({m, l, -1});
      for (int i = 0; i < n; ++i) jobs.push_back({m, l, i});
    }
  const int total = static_cast<int>(jobs.size());
  // results
  std::vector<MatrixXd> Yobs(static_cast<size_t>(S * 2 * n));  // p x N per (m,l,i)
  std::vector<VectorXd> Xend_obs(static_cast<size_t>(S * 2 * n));
  std::vector<MatrixXd> Wc_int(static_cast<size_t>(S * 2));
  std::vector<VectorXd> Xend_c(static_cast<size_t>(S * 2));
  std::atomic<int> next{0}, done{0}, failures{0};
  std::atomic<long> sim_ns{0};
  std::mutex progress_mu;
  auto worker = [&](TrajectorySource* src) {
    MatrixXd X, Y;
    VectorXd xe;
    for (;;) {
      const int j = next.fetch_add(1);
      if (j >= total || failures.load() > 0) break;
      const Job& jb = jobs[static_cast<size_t>(j)];
      const double c = o.sizes[static_cast<size_t>(jb.m)] * (jb.l == 0 ? 1.0 : -1.0);
      VectorXd dx0 = (jb.i < 0) ? VectorXd(c * b) : VectorXd(VectorXd::Unit(n, jb.i) * c);
      const auto s0 = std::chrono::steady_clock::now();
      const bool ok = src->run(dx0, t, jb.i < 0 ? &X : nullptr, Y, xe);
      sim_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - s0).count();
      if (!ok) {
        ++failures;
        break;
      }
      if (jb.i < 0) {
        const size_t k = static_cast<size_t>(jb.m * 2 + jb.l);
        Wc_int[k] = X * w.asDiagonal() * X.transpose();
        Xend_c[k] = xe;
      } else {
        const size_t k = static_cast<size_t>((jb.m * 2 + jb.l) * n + jb.i);
        Yobs[k] = Y;
        Xend_obs[k] = xe;
      }
      const int d = ++done;
      if (o.progress) {
        std::lock_guard<std::mutex> lk(progress_mu);
        o.progress(d, total);
      }
    }
  };
  const int nt = std::max(1, std::min(o.threads, 8));
  std::vector<std::unique_ptr<TrajectorySource>> srcs;
  srcs.push_back(std::move(first));
  for (int i = 1; i < nt; ++i) srcs.push_back(make());
  std::vector<std::thread> th;
  for (int i = 1; i < nt; ++i) th.emplace_back(worker, srcs[static_cast<size_t>(i)].get());
  worker(srcs[0].get());
  for (auto& x : th) x.join();
  if (failures.load() > 0)
    throw InputError("empirical Gramians", "a perturbed simulation failed (solver failure or divergence): "
                                           "the perturbation sizes are too large for this operating point");
  // tail closure
  MatrixXd WoLin;
  const bool tail = o.tail_A && o.tail_C;
  if (tail) WoLin = observability_gramian(*o.tail_A, *o.tail_C);
  EmpiricalGramians g;
  g.sizes = o.sizes;
  double tr_c = 0, tr_ct = 0, tr_o = 0, tr_ot = 0;
  for (int m = 0; m < S; ++m) {
    const double c2 = o.sizes[static_cast<size_t>(m)] * o.sizes[static_cast<size_t>(m)];
    MatrixXd Wc = MatrixXd::Zero(n, n), Wo = MatrixXd::Zero(n, n);
    MatrixXd Qtail = MatrixXd::Zero(n, n);
    for (int l = 0; l < 2; ++l) {
      const size_t k = static_cast<size_t>(m * 2 + l);
      Wc += Wc_int[k] / (2.0 * c2);
      Qtail += Xend_c[k] * Xend_c[k].transpose() / (2.0 * c2);
      // Psi_ij = int y_i . y_j
      MatrixXd Yall(n, N * p);  // row i: the outputs of run i, flattened (time-major)
      MatrixXd Xe(n, n);
      for (int i = 0; i < n; ++i) {
        const MatrixXd& Y = Yobs[k * static_cast<size_t>(n) + static_cast<size_t>(i)];
        MatrixXd Yw = Y * w.cwiseSqrt().asDiagonal();  // p x N
        Yall.row(i) = Eigen::Map<const Eigen::RowVectorXd>(Yw.data(), N * p);
        Xe.col(i) = Xend_obs[k * static_cast<size_t>(n) + static_cast<size_t>(i)];
      }
      Wo += (Yall * Yall.transpose()) / (2.0 * c2);
      if (tail) {
        const MatrixXd To = Xe.transpose() * WoLin * Xe / (2.0 * c2);
        tr_ot += To.trace();
        Wo += To;
      }
    }
    tr_c += Wc.trace();
    tr_o += Wo.trace();
    if (tail) {
      const MatrixXd Tc = lyapunov(*o.tail_A, Qtail);
      tr_ct += Tc.trace();
      Wc += Tc;
      tr_c += Tc.trace();
    }
    g.Wc_size.push_back(0.5 * (Wc + Wc.transpose()));
    g.Wo_size.push_back(0.5 * (Wo + Wo.transpose()));
  }
  g.tail_fraction_c = tr_c > 0 ? tr_ct / tr_c : 0;
  g.tail_fraction_o = tr_o > 0 ? tr_ot / tr_o : 0;
  g.simulations = total;
  g.sim_seconds = static_cast<double>(sim_ns.load()) * 1e-9;
  g.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return g;
}

namespace {
class LinearSource : public TrajectorySource {
 public:
  LinearSource(MatrixXd A, MatrixXd C) : A_(std::move(A)), C_(std::move(C)) {}
  int states() const override { return static_cast<int>(A_.rows()); }
  int outputs() const override { return static_cast<int>(C_.rows()); }
  bool run(const VectorXd& dx0, const std::vector<double>& t, MatrixXd* dX, MatrixXd& dY,
           VectorXd& xe) override {
    const long N = static_cast<long>(t.size());
    if (dX) dX->resize(A_.rows(), N);
    dY.resize(C_.rows(), N);
    VectorXd x = dx0;
    for (long k = 0; k < N; ++k) {
      if (k > 0) {
        const double h = t[static_cast<size_t>(k)] - t[static_cast<size_t>(k - 1)];
        const long key = std::lround(h * 1e12);
        auto it = cache_.find(key);
        if (it == cache_.end()) it = cache_.emplace(key, MatrixXd((A_ * h).exp())).first;
        x = it->second * x;
      }
      if (dX) dX->col(k) = x;
      dY.col(k) = C_ * x;
    }
    xe = x;
    return true;
  }

 private:
  MatrixXd A_, C_;
  std::map<long, MatrixXd> cache_;
};

class FunctionSource : public TrajectorySource {
 public:
  using F = std::function<VectorXd(const VectorXd&, double)>;
  using H = std::function<VectorXd(const VectorXd&)>;
  FunctionSource(F f, H h, VectorXd xs, double us, int sub)
      : f_(std::move(f)), h_(std::move(h)), xs_(std::move(xs)), us_(us), sub_(sub) {
    ys_ = h_(xs_);
  }
  int states() const override { return static_cast<int>(xs_.size()); }
  int outputs() const override { return static_cast<int>(ys_.size()); }
  bool run(const VectorXd& dx0, const std::vector<double>& t, MatrixXd* dX, MatrixXd& dY,
           VectorXd& xe) override {
    const long N = static_cast<long>(t.size());
    if (dX) dX->resize(xs_.size(), N);
    dY.resize(ys_.size(), N);
    VectorXd x = xs_ + dx0;
    for (long k = 0; k < N; ++k) {
      if (k > 0) {
        const double h = (t[static_cast<size_t>(k)] - t[static_cast<size_t>(k - 1)]) / sub_;
        for (int s = 0; s < sub_; ++s) {
          const VectorXd k1 = f_(x, us_), k2 = f_(x + 0.5 * h * k1, us_),
                         k3 = f_(x + 0.5 * h * k2, us_), k4 = f_(x + h * k3, us_);
          x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        }
        if (!x.allFinite()) return false;
      }
      if (dX) dX->col(k) = x - xs_;
      dY.col(k) = h_(x) - ys_;
    }
    xe = x - xs_;
    return true;
  }

 private:
  F f_;
  H h_;
  VectorXd xs_, ys_;
  double us_;
  int sub_;
};
}  // namespace

SourceFactory linear_source(const MatrixXd& A, const MatrixXd& C) {
  return [A, C] { return std::make_unique<LinearSource>(A, C); };
}
SourceFactory function_source(std::function<VectorXd(const VectorXd&, double)> f,
                              std::function<VectorXd(const VectorXd&)> h, const VectorXd& x_ss,
                              double u_ss, int substeps) {
  return [=] { return std::make_unique<FunctionSource>(f, h, x_ss, u_ss, substeps); };
}

}  // namespace stickslip::reduction
