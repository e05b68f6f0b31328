#include "stickslip/daemon/controller_manager.hpp"

namespace stickslip::daemon {

namespace {
constexpr int kSoftSpeed = static_cast<int>(proto::ControllerKind::Softspeed);

// No bank given (tests with fakes): one model of unknown period, so no mismatch check.
BankModels or_single(BankModels b) {
  if (b.depths.empty()) b.depths = {0.0}, b.periods = {0.0}, b.own = 0;
  return b;
}

// The optimizer that runs a controller kind (None: a law runs it in the tick).
Optimizer optimizer_for(int kind) {
  switch (static_cast<proto::ControllerKind>(kind)) {
    case proto::ControllerKind::Nmpc: return Optimizer::Nmpc;
    case proto::ControllerKind::LinearMpc: return Optimizer::LinearMpc;
    default: return Optimizer::None;
  }
}
}  // namespace

ControllerManager::ControllerManager(const DaemonConfig& cfg,
                                     std::array<control::Controller*, 5> laws,
                                     control::Controller& fallback, BankModels models)
    : cfg_(cfg), laws_(laws), fallback_(fallback), models_(or_single(std::move(models))),
      target_(cfg.target), model_(models_.own), model_in_use_(models_.own) {
  select(cfg.controller);
  driller_kind_ = cfg.controller;
}

// The one place a controller kind is resolved: a law in the tick, else the optimizer for it.
void ControllerManager::select(int kind) {
  kind_ = kind;
  law_ = laws_[static_cast<std::size_t>(kind)];
  optimizer_ = law_ != nullptr ? Optimizer::None : optimizer_for(kind);
}

bool ControllerManager::follow_driller(const proto::DrillerCommand& dc) {
  driller_kind_ = static_cast<int>(dc.controller_request);
  target_ = dc.target_bit_speed;
  bit_depth_ = dc.bit_depth;
  const int m = choose_model(models_, model_, bit_depth_, cfg_.bank_hysteresis);
  if (m == model_) return false;
  model_ = m;
  return true;
}

bool ControllerManager::choose(bool guard_tripped, bool mismatch) {
  int want = driller_kind_;
  if (cfg_.no_model && optimizer_for(want) != Optimizer::None) want = cfg_.baseline;  // no model to run it on
  if (guard_tripped)  // the law that tripped was the baseline: SoftSpeed
    want = want == cfg_.baseline ? kSoftSpeed : cfg_.baseline;
  else if (cfg_.mismatch_fallback && mismatch && optimizer_for(want) != Optimizer::None &&
           laws_[static_cast<std::size_t>(cfg_.baseline)] != nullptr)
    want = cfg_.baseline;
  if (laws_[static_cast<std::size_t>(want)] == nullptr && optimizer_for(want) == Optimizer::None)
    want = driller_kind_;  // no such law built (tests): FALLBACK's SoftSpeed drives instead
  if (want == kind_) return false;
  select(want);
  need_reset_ = true;
  return true;
}

// STANDBY: keep the selected law's estimator converging on what the drive does, so that a
// switch-on starts from a settled estimate (as `stickslip eval` does before t_on).
void ControllerManager::track_law(const control::Measurement& m, double sp_in_force, double t) {
  law_->track(m, sp_in_force, t);
  bit_estimate_ = law_->bit_estimate().speed;
}

double ControllerManager::step_law(const control::Measurement& m, double sp_in_force, double t) {
  if (need_reset_) {
    law_->reset(m, sp_in_force, target_);
    need_reset_ = false;
  }
  law_->set_target(target_);
  const double u = law_->step(m, t).setpoint;
  last_solve_ns_ = 0;
  bit_estimate_ = law_->bit_estimate().speed;
  return u;
}

SolveJob ControllerManager::job(const control::Measurement& m, double t, double sp_in_force,
                                double prev_sp, bool track) const {
  return SolveJob{m, t, target_, sp_in_force, optimizer_, !track && need_reset_, track, prev_sp,
                  model_};
}

void ControllerManager::note_estimate(const SolveAnswer& ans) noexcept {
  bit_estimate_ = ans.bit_speed;
  if (ans.model >= 0 && ans.model < models_.size()) model_in_use_ = ans.model;
  nis_ = ans.innovation_variance > 0 ? ans.innovation * ans.innovation / ans.innovation_variance
                                     : -1;
}

double ControllerManager::step_fallback(const control::Measurement& m, double last_sent,
                                        double t) {
  if (!fallback_engaged_) {
    fallback_.reset(m, last_sent, target_);
    fallback_engaged_ = true;
  }
  fallback_.set_target(target_);
  return fallback_.step(m, t).setpoint;
}

void ControllerManager::leave_fallback() noexcept {
  if (fallback_engaged_) need_reset_ = true;
  fallback_engaged_ = false;
}

void ControllerManager::disengage() noexcept {
  need_reset_ = true;
  fallback_engaged_ = false;
}

int ControllerManager::reported_kind() const noexcept {
  return fallback_engaged_ ? kSoftSpeed : kind_;
}

double ControllerManager::model_depth() const noexcept {
  return models_.depths[static_cast<std::size_t>(model_in_use_)];
}

double ControllerManager::model_period() const noexcept {
  return models_.periods[static_cast<std::size_t>(model_)];
}

}  // namespace stickslip::daemon
