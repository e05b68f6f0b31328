#pragma once
// stickslipd's configuration (config/stickslipd.toml): which well and artifact, the bus, the
// loop (rate, solve budget, fallback), real-time options, limits, the controllers' parameters.
// Every key is validated and unknown keys are refused, naming the key.
#include <filesystem>
#include <string>

#include "stickslip/control/baselines.hpp"
#include "stickslip/control/controller.hpp"
#include "stickslip/control/estimator.hpp"
#include "stickslip/control/nmpc.hpp"
#include "stickslip/runtime/realtime.hpp"
#include "stickslip/runtime/state_machine.hpp"

namespace stickslip::daemon {

struct DaemonConfig {
  std::filesystem::path well;      // well config (the plant the artifact was commissioned for)
  std::filesystem::path artifact;  // commissioning artifact (reduced_model.toml)
  std::string interface_name = "vcan0";
  double rate_hz = 50;
  double budget = 0.010;           // s after the tick's start by which the setpoint must be out
  int max_shifts = 3;              // misses in a row bridged by the shifted plan
  runtime::StateMachineConfig sm;  // miss_limit = max_shifts
  double bad_frame_window = 0.2;   // s; a burst is more than half the frames in it rejected
  int controller = 0;              // default ControllerKind (proto numbering)
  double target = 0;               // default target until the driller sends one [rad/s]
  double max_bit_variance = 25.0;  // (rad/s)^2: above it the estimator counts as diverged
  bool torque_compensation = true; // surface torque = motor torque - J * d(setpoint)/dt
  runtime::RealtimeOptions rt;
  std::filesystem::path telemetry; // CSV per tick ("" = none)
  control::Limits limits;
  double omega_min = 0.0;
  control::EstimatorConfig estimator;
  control::NmpcConfig nmpc;
  control::NmpcConfig linear_mpc;
  control::SoftSpeedConfig softspeed;
  control::ImpedanceConfig impedance;
  double period() const { return 1.0 / rate_hz; }
};

// Paths in the file are relative to the file's directory.
DaemonConfig load_daemon_config(const std::filesystem::path& file);

}  // namespace stickslip::daemon
