// Fuzz target: the commissioning-artifact loader (model::parse_artifact, i.e. load_artifact
// without the file read).
//
// Input: the text of an artifact. It is loaded twice: as is (exercises the checksum line:
// truncated, corrupt, missing) and resealed, i.e. with its checksum line recomputed over the
// body, so mutations reach the field checks behind the checksum.
// Invariants:
//  - the only exception is stickslip::InputError, naming the source;
//  - an artifact that loads is consistent: 1 <= r <= n and 1 <= q <= n; W r x n, V n x r,
//    x_ss and state_scale n; A r x r, B, f0, c_bit, c_torque, x_op r; at least one friction
//    channel, each with E and cy of size r and an element index of the plant (< n/2); the
//    linear model q x q, q x 1, 2 x q, 2 x 1;
//  - every number in it is finite (omega1 may be +inf) and every friction law is finite, with
//    its slope, over the bus speed range |w| <= 60 rad/s (no NaN from the model);
//  - the loader and the writer agree: artifact_text(loaded) is accepted by the writer, loads
//    back to the same numbers and is a fixed point (text -> load -> text is the same text);
//  - a config-hash mismatch is refused, naming config_hash.
#include <cmath>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "fuzz_check.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/hash.hpp"
#include "stickslip/model/artifact.hpp"

using namespace stickslip;
using namespace stickslip::model;

namespace {

constexpr const char* kEnd = "# end of artifact, fnv1a64 ";
constexpr const char* kSrc = "fuzz/reduced_model.toml";

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }
template <class T>
bool dims(const T& m, long r, long c) {
  return m.rows() == r && m.cols() == c;
}

void check_law(const plant::FrictionLaw& f, std::size_t ch) {
  FUZZ_CHECK(std::isfinite(f.mu) && std::isfinite(f.normal) && std::isfinite(f.radius) &&
                 std::isfinite(f.omega0) && f.omega0 > 0 && std::isfinite(f.p) &&
                 std::isfinite(f.D) && !std::isnan(f.omega1) && f.omega1 > 0,
             "channel %zu law: mu %g N %g r %g omega0 %g p %g D %g omega1 %g", ch, f.mu, f.normal,
             f.radius, f.omega0, f.p, f.D, f.omega1);
  for (double w : {-60.0, -10.0, -1.0, -1e-3, 0.0, 1e-3, 0.55, 1.0, 10.0, 25.0, 60.0}) {
    FUZZ_CHECK(std::isfinite(f.torque(w)) && std::isfinite(f.slope(w)),
               "channel %zu friction law not finite at w = %g: T = %g, dT/dw = %g (omega0 %g, "
               "mu*N*r %g)",
               ch, w, f.torque(w), f.slope(w), f.omega0, f.scale());
  }
}

void check_artifact(const Artifact& a) {
  const long n = a.full_order, r = a.nonlinear.order(), q = a.linear.order();
  FUZZ_CHECK(n >= 1 && r >= 1 && r <= n && q >= 1 && q <= n, "orders n %ld r %ld q %ld", n, r, q);
  FUZZ_CHECK(a.state_scale.size() == n && a.x_ss.size() == n, "state_scale %ld x_ss %ld, n %ld",
             static_cast<long>(a.state_scale.size()), static_cast<long>(a.x_ss.size()), n);
  FUZZ_CHECK(dims(a.W, r, n) && dims(a.V, n, r), "W %ldx%ld V %ldx%ld (r %ld n %ld)",
             static_cast<long>(a.W.rows()), static_cast<long>(a.W.cols()),
             static_cast<long>(a.V.rows()), static_cast<long>(a.V.cols()), r, n);
  const ReducedModel& m = a.nonlinear;
  FUZZ_CHECK(dims(m.A, r, r) && m.B.size() == r && m.f0.size() == r && m.c_bit.size() == r &&
                 m.c_torque.size() == r && m.x_op.size() == r,
             "nonlinear model sizes disagree with r = %ld", r);
  FUZZ_CHECK(!m.channels.empty(), "no friction channel");
  for (std::size_t i = 0; i < m.channels.size(); ++i) {
    const FrictionChannel& c = m.channels[i];
    FUZZ_CHECK(c.E.size() == r && c.cy.size() == r, "channel %zu sizes", i);
    FUZZ_CHECK(c.element >= 0 && 2L * c.element < n,
               "channel %zu acts on element %d; a plant of %ld states has %ld elements", i,
               c.element, n, n / 2);
    FUZZ_CHECK(finite(c.E) && finite(c.cy) && std::isfinite(c.du) && std::isfinite(c.dy) &&
                   std::isfinite(c.g_torque),
               "channel %zu not finite", i);
    check_law(c.law, i);
  }
  const LinearReducedModel& l = a.linear;
  FUZZ_CHECK(dims(l.A, q, q) && dims(l.B, q, 1) && dims(l.C, 2, q) && dims(l.D, 2, 1),
             "linear model sizes disagree with q = %ld", q);
  FUZZ_CHECK(finite(a.state_scale) && finite(a.x_ss) && finite(a.W) && finite(a.V) &&
                 finite(m.A) && finite(m.B) && finite(m.f0) && finite(m.c_bit) &&
                 finite(m.c_torque) && finite(m.x_op) && finite(l.A) && finite(l.B) &&
                 finite(l.C) && finite(l.D) && finite(a.output_scale) && finite(l.y_op),
             "non-finite matrix entries");
  FUZZ_CHECK(std::isfinite(a.omega_op) && std::isfinite(a.input_scale) &&
                 std::isfinite(a.fit_percent) && std::isfinite(a.linear_omega) &&
                 std::isfinite(m.u_op) && std::isfinite(m.d_bit) && std::isfinite(m.e_bit) &&
                 std::isfinite(m.d_torque) && std::isfinite(m.e_torque) && std::isfinite(l.u_op),
             "non-finite scalar");
  for (double v : a.sizes) FUZZ_CHECK(std::isfinite(v), "non-finite size");
  for (double v : a.hankel) FUZZ_CHECK(std::isfinite(v), "non-finite Hankel value");
  for (double v : a.linear_hankel) FUZZ_CHECK(std::isfinite(v), "non-finite Hankel value");
  FUZZ_CHECK(a.method == "truncation" || a.method == "residualization", "method %s",
             a.method.c_str());
}

bool same_numbers(const Artifact& a, const Artifact& b) {
  const auto& x = a.nonlinear;
  const auto& y = b.nonlinear;
  if (x.channels.size() != y.channels.size()) return false;
  for (std::size_t i = 0; i < x.channels.size(); ++i) {
    const auto &c = x.channels[i], &d = y.channels[i];
    if (c.element != d.element || c.E != d.E || c.cy != d.cy || c.du != d.du || c.dy != d.dy ||
        c.g_torque != d.g_torque || c.law.mu != d.law.mu || c.law.normal != d.law.normal ||
        c.law.radius != d.law.radius || c.law.omega0 != d.law.omega0 || c.law.p != d.law.p ||
        c.law.D != d.law.D || c.law.omega1 != d.law.omega1)
      return false;
  }
  return a.full_order == b.full_order && a.omega_op == b.omega_op && a.sizes == b.sizes &&
         a.hankel == b.hankel && a.state_scale == b.state_scale &&
         a.input_scale == b.input_scale && a.output_scale == b.output_scale && a.x_ss == b.x_ss &&
         a.W == b.W && a.V == b.V && x.A == y.A && x.B == y.B && x.f0 == y.f0 &&
         x.c_bit == y.c_bit && x.d_bit == y.d_bit && x.e_bit == y.e_bit &&
         x.c_torque == y.c_torque && x.d_torque == y.d_torque && x.e_torque == y.e_torque &&
         x.x_op == y.x_op && x.u_op == y.u_op && a.linear_omega == b.linear_omega &&
         a.linear_hankel == b.linear_hankel && a.linear.A == b.linear.A &&
         a.linear.B == b.linear.B && a.linear.C == b.linear.C && a.linear.D == b.linear.D &&
         a.linear.u_op == b.linear.u_op && a.linear.y_op == b.linear.y_op &&
         a.fit_percent == b.fit_percent && a.method == b.method && a.format == b.format;
}

template <class F>
bool only_input_errors(const char* what, F&& f) {
  try {
    f();
    return true;
  } catch (const InputError& e) {
    fuzz_note("  %s: refused: %s", what, e.what());
    FUZZ_CHECK(!e.where().empty(), "%s: InputError without a location: %s", what, e.what());
  } catch (const std::exception& e) {
    FUZZ_CHECK(false, "%s threw %s: %s", what, typeid(e).name(), e.what());
  } catch (...) {
    FUZZ_CHECK(false, "%s threw a non-std exception", what);
  }
  return false;
}

void load_and_check(const std::string& text) {
  Artifact a;
  if (!only_input_errors("parse_artifact", [&] { a = parse_artifact(text, kSrc, ""); })) return;
  fuzz_note("  loaded: n %d r %d q %d, %zu channels", a.full_order, a.nonlinear.order(),
            a.linear.order(), a.nonlinear.channels.size());
  check_artifact(a);
  // Loader and writer agree.
  std::string t1;
  FUZZ_CHECK(only_input_errors("artifact_text", [&] { t1 = artifact_text(a); }),
             "the writer refuses an artifact the loader accepted");
  Artifact b;
  FUZZ_CHECK(only_input_errors("parse_artifact", [&] { b = parse_artifact(t1, kSrc, ""); }),
             "the loader refuses the writer's text of an artifact it accepted");
  FUZZ_CHECK(same_numbers(a, b), "the numbers change through artifact_text and back");
  FUZZ_CHECK(artifact_text(b) == t1, "artifact_text is not a fixed point");
  // A different plant is refused, naming config_hash.
  const std::string other = a.config_hash == "0123456789abcdef" ? "fedcba9876543210" : "0123456789abcdef";
  try {
    (void)parse_artifact(text, kSrc, other);
    FUZZ_CHECK(false, "an artifact for config hash %s loaded for %s", a.config_hash.c_str(),
               other.c_str());
  } catch (const InputError& e) {
    FUZZ_CHECK(e.where().find("config_hash") != std::string::npos,
               "hash mismatch not named: %s", e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  load_and_check(text);
  // Resealed: drop a trailing checksum line, make the body end with a newline, append a valid
  // checksum line.
  std::string body = text;
  if (const std::size_t at = body.rfind(kEnd); at != std::string::npos &&
                                               (at == 0 || body[at - 1] == '\n'))
    body.resize(at);
  if (!body.empty() && body.back() != '\n') body += '\n';
  const std::string sealed = body + kEnd + hex64(fnv1a64(body)) + "\n";
  if (sealed != text) load_and_check(sealed);
  return 0;
}
