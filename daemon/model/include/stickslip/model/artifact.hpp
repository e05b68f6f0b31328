#pragma once
// The commissioning artifact: everything `stickslip commission` hands to the controllers.
//
// File format: TOML (human-readable; read back through ConfigTable so a bad field is named),
// doubles with 17 significant digits, followed by a last line
//   # end of artifact, fnv1a64 <16 hex digits>
// over every byte before that line. A truncated or edited file fails that check; a file from
// another plant fails the config-hash check. Written atomically (write_file_atomic).
//
// State conventions: full states are in eq. 3.27's (thesis) order [w_0..w_{n-1}, phi_0..
// phi_{n-1}, (w_td, xi)], as plant::linearize uses. The nonlinear reduced state is
//   xr = W (x - x_ss)            and back   x ~= x_ss + V xr
// (W = P T^-1 Tx^-1, V = Tx T P^T of section 3.2 with the scaling Tx folded in).
#include <Eigen/Dense>
#include <filesystem>
#include <string>
#include <vector>

#include "stickslip/model/reduced_model.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::model {

inline constexpr int kArtifactFormat = 1;
inline constexpr const char* kArtifactFileName = "reduced_model.toml";

struct Artifact {
  // provenance
  int format = kArtifactFormat;
  std::string tool_version;   // STICKSLIP_VERSION of the commissioning tool
  std::string config_name;    // Model::name
  std::string config_hash;    // config_hash(model): hex fnv1a64 of the canonical plant text
  std::string created_utc;    // ISO 8601
  // reduction of the nonlinear model (balanced empirical Gramians)
  std::string method;         // "truncation" or "residualization"
  double omega_op = 0;        // operating point [rad/s] (Gramians centred there)
  int full_order = 0;         // plant states
  std::vector<double> sizes;  // perturbation sizes used [rad/s of the input]
  std::vector<double> hankel; // empirical Hankel singular values (scaled system), all of them
  Eigen::VectorXd state_scale;   // Tx = diag(state_scale), thesis order (n)
  double input_scale = 1;        // Tu
  Eigen::Vector2d output_scale{1, 1};  // Ty (bit speed, surface torque)
  Eigen::VectorXd x_ss;       // full steady state at omega_op, thesis order (n)
  Eigen::MatrixXd W;          // r x n: xr = W (x - x_ss)
  Eigen::MatrixXd V;          // n x r: x ~= x_ss + V xr
  ReducedModel nonlinear;
  // linear MPC model: balanced truncation of the linearization at linear_omega
  double linear_omega = 0;
  std::vector<double> linear_hankel;
  LinearReducedModel linear;
  // validation summary (from the commission run, for the record)
  double fit_percent = 0;        // mean NRMSE fit of bit speed on the validation cases [%]
};

// The hash the artifact and the controller's config must agree on.
std::string config_hash(const plant::Model& m);

// Write atomically. Throws InputError if the artifact is inconsistent (sizes) or not finite.
void save_artifact(const std::filesystem::path& path, const Artifact& a);
std::string artifact_text(const Artifact& a);  // the exact bytes save_artifact writes

// Load and check: checksum (truncated/corrupt), format version, every field's presence and
// size, finiteness, and config_hash == expected_config_hash (pass "" to skip that check, e.g.
// for inspection tools). Throws InputError naming the file and what is wrong.
Artifact load_artifact(const std::filesystem::path& path, const std::string& expected_config_hash);
Artifact parse_artifact(const std::string& text, const std::string& source_name,
                        const std::string& expected_config_hash);

// Full plant state (Layout order, as Simulator::state()) -> reduced state xr. Allocates.
Eigen::VectorXd to_reduced(const Artifact& a, const plant::Model& m, const double* x_layout);

}  // namespace stickslip::model
