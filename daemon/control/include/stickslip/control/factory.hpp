#pragma once
// Controller settings (config/controllers.toml, documented in docs/controllers.md) and the
// construction of every controller from them, the well's plant model and its commissioning
// artifact. Loading allocates and throws InputError; the controllers it builds do not.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/baselines.hpp"
#include "stickslip/control/controller.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/linear_mpc.hpp"
#include "stickslip/control/nmpc.hpp"
#include "stickslip/model/reduced_model.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::control {

struct ControllerSettings {
  double period = 0.02;       // [s] every controller's period
  double omega_max = 25.0;    // [rad/s]
  double torque_max = 6000.0; // soft torque limit of the MPCs [N m]
  double delay = 0.0;         // loop delay the MPCs predict over [s] (NmpcConfig::delay)
  // The law this well runs by default: the NMPC, or the tuned baseline commissioning found
  // better on the well (its closed-loop stage writes it into the artifact's controllers.toml).
  std::string default_law = "nmpc";
  SoftSpeedConfig softspeed;  // impedance/inertia/period filled from the plant when 0
  ImpedanceConfig impedance;
  EstimatorConfig estimator;
  NmpcConfig nmpc;
  EstimatorConfig linear_estimator;
  NmpcConfig linear_mpc;
  LinearMpcConfig linear;     // [linear_mpc]'s prediction and linearization speed
  double linear_period = 0.02;
};

// Reads [controller], [softspeed], [impedance], [estimator], [nmpc], [linear_mpc] of `root`
// (unknown keys are refused). Missing tables keep the defaults. A file may be layered: `base =
// "controllers.toml"` and only the keys that differ (ConfigDoc::load_layered).
ControllerSettings load_controller_settings(const ConfigTable& root);
// An integrator as [nmpc] integrator writes it ("auto", "rk4", "etdrk4", "rosenbrock").
const char* integrator_name(Integrator i);
ControllerSettings load_controller_settings(const std::filesystem::path& file);
// Every setting a controllers file can give, as one file of TOML without a base: the effective
// settings of a layered file (`stickslip config controllers FILE`). It reads back as `s`.
std::string controller_settings_toml(const ControllerSettings& s);

// The internal models a controller can be given.
struct InternalModels {
  const model::ReducedModel* nonlinear = nullptr;      // "nmpc", "linear-mpc" (tangent)
  const model::LinearReducedModel* linear = nullptr;   // "linear-mpc" (commissioned; its u_op)
};

// The controllers make_controller builds, in the order tables show them: "stiff-pi",
// "softspeed", "impedance", "linear-mpc", "nmpc". The bus's names (proto::controller_names,
// from the DBC's value table) are the same set, in value order (tests/daemon/test_daemon_config.cpp).
const std::vector<std::string>& controller_names();

// Builds one controller. The plant model gives what commissioning knows from the config: the
// pipe impedance Z, the drive inertia and the first fixed-top mode (the expected stick-slip
// period) for the baselines.
std::unique_ptr<Controller> make_controller(const std::string& name, const ControllerSettings& s,
                                            const plant::Model& plant, const InternalModels& im,
                                            const Limits& limits);

// Builds an optimizing controller as its concrete type: "nmpc", or "linear-mpc" (the same NMPC
// with a linear prediction, linear_mpc.hpp), for a caller that steps it directly (stickslipd's solver worker).
std::unique_ptr<Nmpc> make_nmpc(const std::string& name, const ControllerSettings& s,
                                const plant::Model& plant, const InternalModels& im,
                                const Limits& limits);

}  // namespace stickslip::control
