#pragma once
// The controllers of the tick and which one runs (ros2_control's controller manager): the laws
// that run in place (SoftSpeed, impedance, stiff PI), the optimizer a kind hands to the worker
// (NMPC, linear MPC), the SoftSpeed fallback, the driller's choice and target, the model-bank
// member for the bit depth, and what the controller in use last estimated. It never reads or
// sends frames (BusIo) and never judges a mode (Supervision).
#include <array>
#include <cstdint>

#include "stickslip/control/controller.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/model_bank.hpp"
#include "stickslip/daemon/solve_job.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::daemon {

class ControllerManager {
 public:
  // laws[kind]: null for the kinds an optimizer runs; models: empty for one model of unknown
  // period (no mismatch check).
  ControllerManager(const DaemonConfig& cfg, std::array<control::Controller*, 5> laws,
                    control::Controller& fallback, BankModels models);

  // The driller's controller choice, target and bit depth; true when the bank member changed.
  bool follow_driller(const proto::DrillerCommand& dc);
  // The controller in use: the driller's (the baseline for an optimizer when there is no model);
  // after a speed-guard trip the baseline law (SoftSpeed if the baseline itself tripped); the
  // baseline in place of an optimizer while the model mismatches, if so configured. True when it
  // changed (it then restarts from what is applied).
  bool choose(bool guard_tripped, bool mismatch);

  // A law run in place: STANDBY tracking, and its step (restarted first when due).
  bool has_law() const noexcept { return law_ != nullptr; }
  void track_law(const control::Measurement& m, double sp_in_force, double t);
  double step_law(const control::Measurement& m, double sp_in_force, double t);
  // The optimizer's job; its answer's estimate.
  SolveJob job(const control::Measurement& m, double t, double sp_in_force, double prev_sp,
               bool track) const;
  void note_estimate(const SolveAnswer& ans) noexcept;
  void set_solve_ns(int64_t ns) noexcept { last_solve_ns_ = ns; }

  // SoftSpeed in place of what the tick would apply, started from the last setpoint sent.
  double step_fallback(const control::Measurement& m, double last_sent, double t);
  // The fallback not driving this tick: the controller in use restarts from what is applied.
  void leave_fallback() noexcept;
  bool fallback_engaged() const noexcept { return fallback_engaged_; }

  // The bumpless restart of the controller in use, due on its next step or job.
  void request_restart() noexcept { need_reset_ = true; }
  void restart_taken() noexcept { need_reset_ = false; }
  // Not engaged: restart on engaging, SoftSpeed no longer engaged.
  void disengage() noexcept;

  int kind() const noexcept { return kind_; }
  int driller_kind() const noexcept { return driller_kind_; }
  // What ControllerStatus and telemetry report: SoftSpeed while the fallback drives.
  int reported_kind() const noexcept;
  Optimizer optimizer() const noexcept { return optimizer_; }
  double target() const noexcept { return target_; }
  double bit_estimate() const noexcept { return bit_estimate_; }
  double nis() const noexcept { return nis_; }  // < 0: no estimator update this tick
  void clear_nis() noexcept { nis_ = -1; }
  int64_t last_solve_ns() const noexcept { return last_solve_ns_; }

  const BankModels& models() const noexcept { return models_; }
  int model_index() const noexcept { return model_; }
  int model_in_use() const noexcept { return model_in_use_; }
  double model_depth() const noexcept;
  double model_period() const noexcept;  // of model_index()
  double bit_depth() const noexcept { return bit_depth_; }

 private:
  void select(int kind);

  const DaemonConfig& cfg_;
  std::array<control::Controller*, 5> laws_;
  control::Controller& fallback_;
  BankModels models_;
  control::Controller* law_ = nullptr;
  Optimizer optimizer_ = Optimizer::None;
  int kind_ = 0;
  int driller_kind_ = 0;  // what the panel asked for (kind_ differs after a guard trip, under a
                          // mismatch fallback, and for an optimizer without a model)
  double target_ = 0;
  int model_ = 0, model_in_use_ = 0;
  double bit_depth_ = 0;
  bool need_reset_ = true, fallback_engaged_ = false;
  double bit_estimate_ = 0;
  double nis_ = -1;
  int64_t last_solve_ns_ = 0;
};

}  // namespace stickslip::daemon
