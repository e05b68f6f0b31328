#include "stickslip/model/artifact.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/hash.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/linearize.hpp"

#include "model_file.hpp"

namespace stickslip::model {
namespace {

constexpr const char* kEndPrefix = "# end of artifact, fnv1a64 ";

std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  if (v == 0) return "0";  // -0 too: "-0" is a TOML integer that reads back as +0
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // keep it a TOML float where it looks like an integer (either is accepted on reading)
  return s;
}

std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') o += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) continue;
    o += ch;
  }
  return o + "\"";
}

template <class Vec>
std::string array(const Vec& v, long n) {
  std::string o = "[";
  for (long i = 0; i < n; ++i) {
    if (i) o += (i % 6 == 0) ? ",\n  " : ", ";
    o += num(v[static_cast<decltype(v.size())>(i)]);
  }
  return o + "]";
}
std::string array(const std::vector<double>& v) { return array(v, static_cast<long>(v.size())); }
std::string array(const Eigen::VectorXd& v) { return array(v, v.size()); }
std::string array(const Eigen::RowVectorXd& v) {
  return array(Eigen::VectorXd(v.transpose()), v.size());
}

void matrix(std::ostringstream& o, const std::string& name, const Eigen::MatrixXd& M) {
  o << "\n[" << name << "]\nrows = " << M.rows() << "\ncols = " << M.cols() << "\ndata = ";
  std::vector<double> d;
  d.reserve(static_cast<size_t>(M.size()));
  for (long r = 0; r < M.rows(); ++r)
    for (long c = 0; c < M.cols(); ++c) d.push_back(M(r, c));
  o << array(d) << "\n";
}

void check_finite(const Eigen::MatrixXd& M, const char* what) {
  if (!M.allFinite())
    throw InputError("artifact", std::string(what) + " has non-finite entries; not saved");
}

// ---- reading ----
Eigen::VectorXd vec(const ConfigTable& t, const char* key, long n) {
  const std::vector<double> v = t.numbers(key);
  if (n >= 0 && static_cast<long>(v.size()) != n)
    t.fail(key, "has " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
  for (double x : v)
    if (!std::isfinite(x)) t.fail(key, "has a non-finite value");
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<long>(v.size()));
}

Eigen::MatrixXd mat(const ConfigTable& parent, const char* key, long rows, long cols) {
  const ConfigTable t = parent.required_table(key);
  const long r = t.integer_in("rows", 0, 100000), c = t.integer_in("cols", 0, 100000);
  if (rows >= 0 && r != rows) t.fail("rows", "is " + std::to_string(r) + ", expected " + std::to_string(rows));
  if (cols >= 0 && c != cols) t.fail("cols", "is " + std::to_string(c) + ", expected " + std::to_string(cols));
  const Eigen::VectorXd d = vec(t, "data", r * c);
  t.reject_unknown();
  Eigen::MatrixXd M(r, c);
  for (long i = 0; i < r; ++i)
    for (long j = 0; j < c; ++j) M(i, j) = d(i * c + j);
  return M;
}

// Elements of a plant with n states: 2 per element (+2 with a PI drive): at most n / 2.
long m_elements(long n) { return n / 2; }

}  // namespace

std::string config_hash(const plant::Model& m) {
  return hex64(fnv1a64(plant::canonical_model_text(m)));
}

std::string artifact_text(const Artifact& a) {
  const ReducedModel& nm = a.nonlinear;
  const long r = nm.order(), n = a.full_order;
  // consistency before anything is written
  auto need = [](bool ok, const std::string& why) {
    if (!ok) throw InputError("artifact", why + "; not saved");
  };
  need(n > 0 && r > 0 && r <= n, "orders: full " + std::to_string(n) + ", reduced " + std::to_string(r));
  need(nm.A.cols() == r && nm.B.size() == r && nm.f0.size() == r && nm.c_bit.size() == r &&
           nm.c_torque.size() == r && nm.x_op.size() == r,
       "nonlinear model matrices disagree with its order");
  need(a.state_scale.size() == n && a.x_ss.size() == n, "state_scale/x_ss size");
  need(a.W.rows() == r && a.W.cols() == n && a.V.rows() == n && a.V.cols() == r, "W/V sizes");
  need(!nm.channels.empty(), "no friction channel (channel 0 must be the bit)");
  for (const auto& c : nm.channels)
    need(c.E.size() == r && c.cy.size() == r, "friction channel sizes");
  const LinearReducedModel& lm = a.linear;
  const long q = lm.order();
  need(lm.A.cols() == q && lm.B.rows() == q && lm.B.cols() == 1 && lm.C.rows() == 2 &&
           lm.C.cols() == q && lm.D.rows() == 2 && lm.D.cols() == 1,
       "linear model sizes");
  check_finite(nm.A, "nonlinear A");
  check_finite(a.W, "W");
  check_finite(a.V, "V");
  check_finite(lm.A, "linear A");

  std::ostringstream o;
  o << "# stickslip reduced-model artifact, written by `stickslip commission`. Checksummed: do\n"
       "# not edit; re-commission instead. Full states in eq. 3.27 order; xr = W (x - x_ss).\n";
  o << "format = " << a.format << "\n";
  o << "tool_version = " << quote(a.tool_version) << "\n";
  o << "config_name = " << quote(a.config_name) << "\n";
  o << "config_hash = " << quote(a.config_hash) << "\n";
  o << "created_utc = " << quote(a.created_utc) << "\n";
  o << "method = " << quote(a.method) << "\n";
  o << "omega_op = " << num(a.omega_op) << "\n";
  o << "full_order = " << n << "\n";
  o << "sizes = " << array(a.sizes) << "\n";
  o << "hankel = " << array(a.hankel) << "\n";
  o << "state_scale = " << array(a.state_scale) << "\n";
  o << "input_scale = " << num(a.input_scale) << "\n";
  o << "output_scale = [" << num(a.output_scale(0)) << ", " << num(a.output_scale(1)) << "]\n";
  o << "x_ss = " << array(a.x_ss) << "\n";
  o << "fit_percent = " << num(a.fit_percent) << "\n";
  o << "linear_omega = " << num(a.linear_omega) << "\n";
  o << "linear_hankel = " << array(a.linear_hankel) << "\n";
  matrix(o, "W", a.W);
  matrix(o, "V", a.V);
  o << "\n[nonlinear]\norder = " << r << "\n";
  o << "u_op = " << num(nm.u_op) << "\n";
  o << "B = " << array(nm.B) << "\nf0 = " << array(nm.f0) << "\n";
  o << "c_bit = " << array(nm.c_bit) << "\nd_bit = " << num(nm.d_bit)
    << "\ne_bit = " << num(nm.e_bit) << "\n";
  o << "c_torque = " << array(nm.c_torque) << "\nd_torque = " << num(nm.d_torque)
    << "\ne_torque = " << num(nm.e_torque) << "\n";
  o << "x_op = " << array(nm.x_op) << "\n";
  matrix(o, "nonlinear.A", nm.A);
  for (const auto& c : nm.channels) {
    o << "\n[[nonlinear.channel]]\nelement = " << c.element << "\n";
    o << "E = " << array(c.E) << "\ncy = " << array(c.cy) << "\n";
    o << "du = " << num(c.du) << "\ndy = " << num(c.dy) << "\ng_torque = " << num(c.g_torque)
      << "\n";
    o << "mu = " << num(c.law.mu) << "\nnormal = " << num(c.law.normal)
      << "\nradius = " << num(c.law.radius) << "\nomega0 = " << num(c.law.omega0)
      << "\np = " << num(c.law.p) << "\nD = " << num(c.law.D) << "\nomega1 = " << num(c.law.omega1)
      << "\n";
  }
  o << "\n[linear]\norder = " << q << "\nu_op = " << num(lm.u_op) << "\n";
  o << "y_op = [" << num(lm.y_op(0)) << ", " << num(lm.y_op(1)) << "]\n";
  matrix(o, "linear.A", lm.A);
  matrix(o, "linear.B", lm.B);
  matrix(o, "linear.C", lm.C);
  matrix(o, "linear.D", lm.D);
  std::string body = o.str();
  return body + kEndPrefix + hex64(fnv1a64(body)) + "\n";
}

void save_artifact(const std::filesystem::path& path, const Artifact& a) {
  write_file_atomic(path, artifact_text(a));
}

Artifact parse_artifact(const std::string& text, const std::string& src,
                        const std::string& expected_config_hash) {
  // 1. checksum: the last line, over everything before it
  if (text.empty()) throw InputError(src, "empty file (not a commissioning artifact)");
  if (text.back() != '\n')
    throw InputError(src, "truncated: the file does not end with its checksum line");
  const size_t start = text.rfind('\n', text.size() - 2);
  const size_t ls = (start == std::string::npos) ? 0 : start + 1;
  const std::string last = text.substr(ls, text.size() - 1 - ls);
  const std::string prefix = kEndPrefix;
  if (last.compare(0, prefix.size(), prefix) != 0)
    throw InputError(src, "truncated or not an artifact: the last line is not its checksum line '" +
                              prefix + "...'");
  const std::string body = text.substr(0, ls);
  const std::string want = last.substr(prefix.size()), got = hex64(fnv1a64(body));
  if (want != got)
    throw InputError(src, "corrupt: checksum " + got + " of the contents does not match the recorded " +
                              want + " (file edited or damaged; re-run stickslip commission)");
  // 2. fields
  const ConfigDoc doc = ConfigDoc::parse(body, src);
  const ConfigTable root = doc.root();
  Artifact a;
  const detail::Head head = detail::read_head(
      root, {kArtifactFormat, expected_config_hash, "artifact", "stickslip commission"});
  a.format = head.format;
  a.config_name = head.config_name;
  a.config_hash = head.config_hash;
  a.tool_version = root.string("tool_version");
  a.created_utc = root.string("created_utc");
  a.method = root.choice("method", {"truncation", "residualization"}, "truncation");
  a.omega_op = root.number("omega_op");
  const long n = root.integer_in("full_order", 1, 100000);
  a.full_order = static_cast<int>(n);
  {
    const Eigen::VectorXd s = vec(root, "sizes", -1), h = vec(root, "hankel", -1);
    a.sizes.assign(s.data(), s.data() + s.size());
    a.hankel.assign(h.data(), h.data() + h.size());
  }
  a.state_scale = vec(root, "state_scale", n);
  a.input_scale = root.number("input_scale");
  a.output_scale = vec(root, "output_scale", 2);
  a.x_ss = vec(root, "x_ss", n);
  a.fit_percent = root.number("fit_percent");
  a.linear_omega = root.number("linear_omega");
  {
    const Eigen::VectorXd h = vec(root, "linear_hankel", -1);
    a.linear_hankel.assign(h.data(), h.data() + h.size());
  }
  const ConfigTable nt = root.required_table("nonlinear");
  const long r = nt.integer_in("order", 1, n);
  a.W = mat(root, "W", r, n);
  a.V = mat(root, "V", n, r);
  ReducedModel& nm = a.nonlinear;
  nm.A = mat(nt, "A", r, r);
  nm.u_op = nt.number("u_op");
  nm.B = vec(nt, "B", r);
  nm.f0 = vec(nt, "f0", r);
  nm.c_bit = vec(nt, "c_bit", r).transpose();
  nm.d_bit = nt.number("d_bit");
  nm.e_bit = nt.number("e_bit");
  nm.c_torque = vec(nt, "c_torque", r).transpose();
  nm.d_torque = nt.number("d_torque");
  nm.e_torque = nt.number("e_torque");
  nm.x_op = vec(nt, "x_op", r);
  const auto chans = nt.tables("channel");
  if (chans.empty()) nt.fail("channel", "missing: channel 0 must be the bit friction");
  for (const ConfigTable& ct : chans) {
    FrictionChannel c;
    c.element = static_cast<int>(ct.integer_in("element", 0, 100000));
    c.E = vec(ct, "E", r);
    c.cy = vec(ct, "cy", r).transpose();
    c.du = ct.number("du");
    c.dy = ct.number("dy");
    c.g_torque = ct.number("g_torque");
    c.law.mu = ct.number("mu");
    c.law.normal = ct.number("normal");
    c.law.radius = ct.number("radius");
    c.law.omega0 = ct.positive("omega0");
    c.law.p = ct.number("p");
    c.law.D = ct.number("D");
    c.law.omega1 = ct.positive_or_inf("omega1", INFINITY);
    const long elements = m_elements(n);
    if (c.element >= elements)
      ct.fail("element", "is " + std::to_string(c.element) + ", but the plant of " + std::to_string(n) +
                             " states has at most " + std::to_string(elements) + " elements");
    if (!std::isfinite(c.law.scale()))
      ct.fail("mu", "mu * normal * radius is not finite");
    for (double wv = -60.0; wv <= 60.0; wv += 0.25)
      if (!std::isfinite(c.law.torque(wv)) || !std::isfinite(c.law.slope(wv)))
        ct.fail("omega0", "the friction law is not finite at " + std::to_string(wv) +
                              " rad/s (within the speed range |w| <= 60 rad/s)");
    ct.reject_unknown();
    nm.channels.push_back(std::move(c));
  }
  nt.reject_unknown();
  const ConfigTable lt = root.required_table("linear");
  const long q = lt.integer_in("order", 1, n);
  LinearReducedModel& lm = a.linear;
  lm.A = mat(lt, "A", q, q);
  lm.B = mat(lt, "B", q, 1);
  lm.C = mat(lt, "C", 2, q);
  lm.D = mat(lt, "D", 2, 1);
  lm.u_op = lt.number("u_op");
  lm.y_op = vec(lt, "y_op", 2);
  lt.reject_unknown();
  root.reject_unknown();
  return a;
}

Artifact load_artifact(const std::filesystem::path& path, const std::string& expected_config_hash) {
  return parse_artifact(
      detail::read_model_file(path, "cannot open the commissioning artifact (run stickslip commission CONFIG --out DIR first)"),
      path.string(), expected_config_hash);
}

Eigen::VectorXd to_reduced(const Artifact& a, const plant::Model& m, const double* x_layout) {
  const Eigen::VectorXd x = plant::to_thesis_order(m, x_layout);
  if (x.size() != a.x_ss.size())
    throw InputError("artifact", "plant has " + std::to_string(x.size()) + " states, the artifact " +
                                     std::to_string(a.x_ss.size()));
  return a.W * (x - a.x_ss);
}

}  // namespace stickslip::model
