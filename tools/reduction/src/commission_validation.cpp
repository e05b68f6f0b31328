// Commissioning steps 6-8: validation of the chosen model and its comparisons, the linear MPC's
// model, the artifact (commission_steps.hpp).
#include <cmath>
#include <cstdio>
#include <ctime>

#include "commission_steps.hpp"
#include "stickslip/model/reduced_dynamics.hpp"
#include "stickslip/plant/dynamics.hpp"

namespace stickslip::reduction::steps {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

// Reduced model's linearization at steady input u: its equilibrium by Newton, then max Re eig.
double reduced_max_re(const model::ReducedModel& rm, double u, bool* found) {
  VectorXd x = VectorXd::Zero(rm.order()), f(rm.order()), Ju(rm.order());
  MatrixXd J(rm.order(), rm.order());
  *found = false;
  for (int it = 0; it < 60; ++it) {
    model::rhs(rm, x, u, f);
    model::jacobian(rm, x, u, J, Ju);
    if (f.norm() < 1e-10 * (1 + x.norm())) {
      *found = true;
      break;
    }
    VectorXd dx = J.partialPivLu().solve(-f);
    if (!dx.allFinite()) break;
    const double lim = 1.0 + x.norm();
    if (dx.norm() > lim) dx *= lim / dx.norm();
    x += dx;
  }
  model::jacobian(rm, x, u, J, Ju);
  return max_real_eig(J);
}

// One reduced model on every validation case, appended to R.models.
void report_model(const Well& w, const OperatingPoint& op, const Reduced& bt, const std::string& label,
                  const std::string& meth, CommissionResult& R) {
  ModelReport mr;
  mr.label = label;
  mr.method = meth;
  mr.order = bt.rm.order();
  for (size_t i = 0; i < w.O.validation.size(); ++i) {
    const Trace& full = R.full_traces[i];
    const Trace red = simulate_reduced(bt.rm, reduced_start(w.m, op, bt, full), full);
    ++R.validation_sims;
    mr.cases.push_back(compare(w.O.validation[i], full, red));
    mr.traces.push_back(red);
  }
  bool f;
  mr.max_real_eig = reduced_max_re(bt.rm, op.u_ss, &f);
  R.models.push_back(std::move(mr));
}

// The chosen model against other orders and methods from the same Gramians and the linear ones.
void report_comparisons(const Well& w, const OperatingPoint& op, const Gramians& g, const Balancing& bch,
                        CommissionResult& R) {
  const Candidate& best = R.chosen;
  char lab[160];
  for (int r : {1, 4, 10})
    for (const char* meth : {"truncation", "residualization"}) {
      if (r > bch.rank || (r == best.order && best.method == meth)) continue;
      std::snprintf(lab, sizeof lab, "empirical, %s, r = %d", meth, r);
      report_model(w, op, build_reduced(op, bch, r, meth), lab, meth, R);
    }
  for (int r : {4, 10}) {
    if (r > g.linear.rank) continue;
    std::snprintf(lab, sizeof lab, "linear Gramians, truncation, r = %d", r);
    report_model(w, op, build_reduced(op, g.linear, r, "truncation"), lab, "truncation", R);
  }
}

// The full and the chosen model's linearizations at steady rotation u, and the chosen model
// 20 s at u from the operating point.
StabilityPoint stability_at(const Well& w, const OperatingPoint& op, const Reduced& chosen, double u,
                            CommissionResult& R) {
  StabilityPoint sp;
  sp.omega = u;
  sp.full_max_re = max_real_eig(plant::linearize(w.m, w.m.nominal, u).A);
  bool found = false;
  sp.red_max_re = reduced_max_re(chosen.rm, u, &found);
  Trace in;
  for (int k = 0; k <= 2000; ++k) {
    in.t.push_back(0.01 * k);
    in.u.push_back(k == 0 ? op.u_ss : u);
  }
  const Trace red = simulate_reduced(chosen.rm, VectorXd::Zero(chosen.rm.order()), in);
  ++R.validation_sims;
  sp.red_bounded = red.ok;
  sp.red_bit_final = red.bit.empty() ? NAN : red.bit.back();
  return sp;
}

}  // namespace

Reduced validate_models(const Well& w, const OperatingPoint& op, const Gramians& g,
                        const Balancing& bch, CommissionResult& R, const Progress& tick) {
  tick("validation", 0, 1);
  const Candidate& best = R.chosen;
  Reduced chosen = build_reduced(op, bch, best.order, best.method);
  R.residual_loop_gain = chosen.loop;
  R.channels_before_merge = chosen.channels_unmerged;
  char lab[160];
  std::snprintf(lab, sizeof lab, "chosen: empirical, %s, r = %d", best.method.c_str(), best.order);
  report_model(w, op, chosen, lab, best.method, R);
  report_comparisons(w, op, g, bch, R);
  // stability of the chosen model from 3 to 30 rad/s
  for (double u : w.O.stability_speeds) R.stability.push_back(stability_at(w, op, chosen, u, R));
  return chosen;
}

void linear_mpc_model(const Well& w, CommissionResult& R, const Progress& tick) {
  tick("linear MPC model", 0, 1);
  const CommissionOptions& O = w.O;
  model::Artifact& a = R.artifact;
  const plant::LinearModel l7 = plant::linearize(w.m, w.m.nominal, O.linear_omega);
  R.linear_max_re = max_real_eig(l7.A);
  Scaling s7 = make_scaling(w.m, w.m.nominal, O.linear_omega);
  s7.y(1) /= O.torque_weight;
  const MatrixXd S7 = s7.x.asDiagonal(), S7i = s7.x.cwiseInverse().asDiagonal();
  const Eigen::Matrix2d Y7 = s7.y.asDiagonal();
  StateSpace ss{S7i * l7.A * S7, S7i * l7.B * s7.u, Y7.inverse() * l7.C * S7, Y7.inverse() * l7.D * s7.u};
  VectorXd hk;
  const StateSpace red = reduce_linear(ss, O.linear_order, &hk, &R.linear_unstable_kept);
  a.linear.A = red.A;
  a.linear.B = red.B / s7.u;
  a.linear.C = Y7 * red.C;
  a.linear.D = Y7 * red.D / s7.u;
  a.linear.u_op = O.linear_omega;
  a.linear.y_op = l7.y0;
  a.linear_omega = O.linear_omega;
  a.linear_hankel.assign(hk.data(), hk.data() + hk.size());
}

void fill_artifact(const Well& w, const OperatingPoint& op, const Gramians& g, const Reduced& chosen,
                   CommissionResult& R) {
  model::Artifact& a = R.artifact;
  a.tool_version = STICKSLIP_VERSION;
  a.config_name = w.m.name;
  a.config_hash = model::config_hash(w.m);
  a.created_utc = utc_now();
  a.method = R.chosen.method;
  a.omega_op = w.O.omega;
  a.full_order = R.full_order;
  for (int i : R.chosen.subset) a.sizes.push_back(g.pool_rad[static_cast<size_t>(i)]);
  a.hankel = R.hankel_empirical;
  a.state_scale = op.sc.x;
  a.input_scale = op.sc.u;
  a.output_scale = op.sc.y;
  a.x_ss = op.lin.x0;
  a.W = chosen.W;
  a.V = chosen.V;
  a.nonlinear = chosen.rm;
  // the artifact's fit: the chosen model's mean bit-speed fit on the validation steps
  double fit = 0;
  int nf = 0;
  for (const auto& c : R.models[0].cases)
    if (!c.stick_full) {
      fit += c.fit_bit;
      ++nf;
    }
  a.fit_percent = nf ? fit / nf : 0;
}

}  // namespace stickslip::reduction::steps
