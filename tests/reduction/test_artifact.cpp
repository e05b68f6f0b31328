// The commissioning artifact: round trip to the last bit, and refusal of truncated, corrupt,
// mismatched or incomplete files with a message naming what is wrong.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "stickslip/common/error.hpp"
#include "stickslip/common/hash.hpp"
#include "stickslip/model/artifact.hpp"

using namespace stickslip;
using namespace stickslip::model;

namespace {
Artifact sample() {
  Artifact a;
  const int n = 6, r = 3;
  a.tool_version = "0.1.0";
  a.config_name = "unit";
  a.config_hash = "0123456789abcdef";
  a.created_utc = "2026-01-01T00:00:00Z";
  a.method = "residualization";
  a.omega_op = 10;
  a.full_order = n;
  a.sizes = {0.1, 0.5, 1};
  a.hankel = {3.0, 1.0 / 3.0, 1e-300, 0};
  a.state_scale = Eigen::VectorXd::Random(n).cwiseAbs();
  a.input_scale = 10;
  a.output_scale = {10, 1764.123456789};
  a.x_ss = Eigen::VectorXd::Random(n);
  a.W = Eigen::MatrixXd::Random(r, n);
  a.V = Eigen::MatrixXd::Random(n, r);
  ReducedModel& m = a.nonlinear;
  m.A = Eigen::MatrixXd::Random(r, r);
  m.B = Eigen::VectorXd::Random(r);
  m.f0 = Eigen::VectorXd::Random(r);
  m.c_bit = Eigen::RowVectorXd::Random(r);
  m.d_bit = 10.000000000000002;
  m.e_bit = -1e-17;
  m.c_torque = Eigen::RowVectorXd::Random(r);
  m.d_torque = 1764.5;
  m.e_torque = 974.27;
  m.x_op = Eigen::VectorXd::Zero(r);
  m.u_op = 10;
  FrictionChannel c;
  c.E = Eigen::VectorXd::Random(r);
  c.cy = Eigen::RowVectorXd::Random(r);
  c.du = 0.25;
  c.dy = 10;
  c.g_torque = 0.01;
  c.law.mu = 0.1;
  c.law.normal = 163333.3333;
  c.law.radius = 0.108;
  c.law.omega0 = 0.55;
  c.law.p = 1.5;
  c.law.D = -0.28;
  c.law.omega1 = INFINITY;
  c.element = 2;
  m.channels.push_back(c);
  a.linear_omega = 7;
  a.linear_hankel = {1.5, 0.5};
  a.linear.A = Eigen::MatrixXd::Random(4, 4);
  a.linear.B = Eigen::MatrixXd::Random(4, 1);
  a.linear.C = Eigen::MatrixXd::Random(2, 4);
  a.linear.D = Eigen::MatrixXd::Random(2, 1);
  a.linear.u_op = 7;
  a.linear.y_op = {7, 1800};
  a.fit_percent = 95.5;
  return a;
}
std::string message(const std::string& text, const std::string& hash = "") {
  try {
    parse_artifact(text, "test.toml", hash);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
}  // namespace

TEST_CASE("artifact: save and load round-trip every value exactly") {
  const Artifact a = sample();
  const auto dir = std::filesystem::temp_directory_path() / "stickslip_artifact_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / kArtifactFileName;
  save_artifact(path, a);
  const Artifact b = load_artifact(path, a.config_hash);
  CHECK(b.config_name == a.config_name);
  CHECK(b.method == a.method);
  CHECK(b.sizes == a.sizes);
  CHECK(b.hankel == a.hankel);
  CHECK(b.state_scale == a.state_scale);
  CHECK(b.output_scale == a.output_scale);
  CHECK(b.W == a.W);
  CHECK(b.V == a.V);
  CHECK(b.nonlinear.A == a.nonlinear.A);
  CHECK(b.nonlinear.B == a.nonlinear.B);
  CHECK(b.nonlinear.c_bit == a.nonlinear.c_bit);
  CHECK(b.nonlinear.d_bit == a.nonlinear.d_bit);
  CHECK(b.nonlinear.e_bit == a.nonlinear.e_bit);
  CHECK(b.nonlinear.e_torque == a.nonlinear.e_torque);
  REQUIRE(b.nonlinear.channels.size() == 1);
  const auto &c = b.nonlinear.channels[0], &c0 = a.nonlinear.channels[0];
  CHECK(c.E == c0.E);
  CHECK(c.cy == c0.cy);
  CHECK(c.du == c0.du);
  CHECK(c.g_torque == c0.g_torque);
  CHECK(c.element == 2);
  CHECK(c.law.normal == c0.law.normal);
  CHECK(std::isinf(c.law.omega1));
  CHECK(b.linear.A == a.linear.A);
  CHECK(b.linear.C == a.linear.C);
  CHECK(b.linear.y_op == a.linear.y_op);
  CHECK(b.fit_percent == a.fit_percent);
  CHECK(artifact_text(b) == artifact_text(a));
  std::filesystem::remove_all(dir);
}

TEST_CASE("artifact: refuses truncated, corrupt, foreign and incomplete files") {
  const std::string text = artifact_text(sample());
  REQUIRE(message(text, "0123456789abcdef").empty());
  CHECK(has(message(""), "empty"));
  CHECK(has(message(text.substr(0, text.size() / 2)), "truncated"));
  CHECK(has(message(text.substr(0, text.size() - 1)), "truncated"));
  {
    std::string t = text;
    const size_t p = t.find("omega_op = 10");
    t.replace(p, 13, "omega_op = 11");
    CHECK(has(message(t), "corrupt"));
  }
  CHECK(has(message(text, "fedcba9876543210"), "config_hash"));
  CHECK(has(message(text, "fedcba9876543210"), "re-run stickslip commission"));
  // a well-formed checksum over incomplete contents: the missing key is named
  auto resign = [](std::string body) {
    return body + "# end of artifact, fnv1a64 " + hex64(fnv1a64(body)) + "\n";
  };
  const std::string body = text.substr(0, text.rfind("# end of artifact"));
  {
    std::string t = body;
    const size_t p = t.find("e_torque = ");
    t.erase(p, t.find('\n', p) - p + 1);
    CHECK(has(message(resign(t)), "nonlinear.e_torque"));
  }
  {
    std::string t = body;
    const size_t p = t.find("format = 1");
    t.replace(p, 10, "format = 9");
    CHECK(has(message(resign(t)), "version 9"));
  }
  {
    std::string t = body;
    const size_t p = t.find("\n[V]");
    t.replace(p, 4, "\n[X]");
    CHECK(has(message(resign(t)), "V"));
  }
  CHECK_THROWS_AS(load_artifact("/nonexistent/reduced_model.toml", ""), InputError);
}

TEST_CASE("artifact: an inconsistent artifact is not saved") {
  Artifact a = sample();
  a.nonlinear.B.resize(2);
  CHECK_THROWS_AS(artifact_text(a), InputError);
  a = sample();
  a.W(0, 0) = NAN;
  CHECK_THROWS_AS(artifact_text(a), InputError);
}

TEST_CASE("artifact: -0 is written as 0 (text -> load -> text is a fixed point)") {
  Artifact a = sample();
  a.nonlinear.e_bit = -0.0;
  a.nonlinear.B(0) = -0.0;
  const std::string t1 = artifact_text(a);
  CHECK(t1.find("= -0\n") == std::string::npos);
  const std::string t2 = artifact_text(parse_artifact(t1, "t1", ""));
  CHECK(t2 == t1);
}

TEST_CASE("artifact: a friction channel on a missing element or with a non-finite law is refused") {
  const std::string text = artifact_text(sample());
  const std::string body = text.substr(0, text.rfind("# end of artifact"));
  auto resign = [](std::string b) { return b + "# end of artifact, fnv1a64 " + hex64(fnv1a64(b)) + "\n"; };
  {
    std::string t = body;
    const size_t p = t.find("element = 2");
    t.replace(p, 11, "element = 3");  // a plant of 6 states has 3 elements: 0..2
    CHECK(has(message(resign(t)), "element"));
  }
  {
    std::string t = body;
    const size_t p = t.find("omega0 = ");
    t.replace(p, t.find('\n', p) - p, "omega0 = 1e-200");
    CHECK(has(message(resign(t)), "not finite"));
  }
}
