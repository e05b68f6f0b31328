#include "stickslip/daemon/core.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/proto/receiver.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::daemon {

using supervisor::Mode;
using supervisor::Source;

// The frames stickslipd consumes, each through its E2E receiver (proto's RxSet dispatches by id
// and counts every other id as unknown).
struct CoreBase::Receivers
    : proto::RxSet<proto::TopDriveStatus, proto::DrillerCommand, proto::PlantHeartbeat> {
  using RxSet::RxSet;
};

// The bus carries the state machine's reasons and the guard's trips in the DBC's value tables.
static_assert(supervisor::kReasonCount == static_cast<int>(proto::kTransitionReasonValues.size()));
static_assert(static_cast<int>(proto::TransitionReason::SpeedStall) ==
              static_cast<int>(supervisor::Reason::SpeedStall));
static_assert(static_cast<int>(proto::TransitionReason::TargetChanged) ==
              static_cast<int>(supervisor::Reason::TargetChanged));
static_assert(static_cast<int>(proto::GuardTrip::Runaway) ==
              static_cast<int>(supervisor::GuardTrip::Runaway));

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

// Divergence: the bit-speed variance far above the estimator's own converged value. An absolute
// bound does not carry from well to well (converged SD: thesis-1200m 4.1 rad/s, field-1200m 0.5,
// deviated-3000m 3.0), and the old 25 (rad/s)^2 tripped on every switch-on in stick-slip,
// where the thesis preset's variance peaks at 2.9x its converged value (docs/daemon.md).
bool diverged(const SolveAnswer& a, double max_growth) {
  return !(a.bit_variance <= max_growth * a.bit_variance_converged) &&
         !(a.bit_variance <= 0);  // no estimator (fakes, laws): nothing to judge
}
}  // namespace

CoreBase::CoreBase(const DaemonConfig& cfg, double drive_inertia, Bus& bus,
                   std::array<control::Controller*, 5> laws, control::Controller& fallback,
                   BankModels models)
    : cfg_(cfg), period_(cfg.period()), drive_inertia_(drive_inertia), bus_(bus), laws_(laws),
      fallback_(fallback), sm_(cfg.sm), policy_(cfg.max_shifts),
      guard_(cfg.omega_min, cfg.limits.omega_max, cfg.limits.slew, cfg.period()),
      rx_(std::make_unique<Receivers>(bus_stats_)),
      telemetry_(std::make_unique<runtime::SpscQueue<TelemetryRow, 4096>>()),
      events_(std::make_unique<runtime::SpscQueue<EventRecord, 256>>()), target_(cfg.target),
      models_(or_single(std::move(models))), model_(models_.own),
      monitor_(cfg.mismatch, cfg.period(), models_.torque_hysteresis), speed_guard_(cfg.guard) {
  model_in_use_ = models_.own;
  select(cfg.controller);
  driller_kind_ = cfg.controller;
  monitor_.set_model(models_.periods[static_cast<std::size_t>(model_)]);
}

CoreBase::~CoreBase() = default;

// The one place a controller kind is resolved: a law in the tick, else the optimizer for it.
void CoreBase::select(int kind) {
  kind_ = kind;
  law_ = laws_[static_cast<std::size_t>(kind)];
  optimizer_ = law_ != nullptr ? Optimizer::None : optimizer_for(kind);
}

void CoreBase::read_frames(int64_t now_ns) {
  can_frame f;
  const auto now = static_cast<uint64_t>(now_ns);
  while (bus_.recv(f)) {
    const proto::RxResult r = rx_->on_frame(f, now);
    // The bad-frame window counts the frames meant for this node: all but standard frames of
    // ids it does not consume (error and extended frames count).
    const bool foreign =
        r == proto::RxResult::UnknownId && (f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) == 0;
    if (!foreign) ++window_rx_;
  }
}

bool CoreBase::bad_burst(int64_t now_ns) {
  const uint64_t rejected = bus_stats_.rx_rejected() - bus_stats_.unknown_ids;
  window_bad_ = rejected - rejected_seen_;
  if (now_ns - window_start_ >= static_cast<int64_t>(cfg_.bad_frame_window * 1e9)) {
    burst_ = window_rx_ >= 4 && 2 * window_bad_ > window_rx_;
    window_start_ = now_ns;
    window_rx_ = 0;
    rejected_seen_ = rejected;
  }
  return burst_;
}

void CoreBase::send_status(double t) {
  proto::ControllerStatus st;
  st.mode = static_cast<proto::ControllerMode>(sm_.mode());
  st.active_controller =
      static_cast<proto::ControllerKind>(fallback_engaged_ ? kSoftSpeed : kind_);
  st.model_mismatch = monitor_.mismatch();
  st.deadline_misses = static_cast<uint16_t>(stats_.misses > 16383 ? 16383 : stats_.misses);
  const double b = std::isfinite(bit_estimate_) ? bit_estimate_ : 0.0;
  st.est_bit_speed = b < -60 ? -60 : (b > 60 ? 60 : b);
  const double us = static_cast<double>(last_solve_ns_) / 1e3;
  st.last_solve_time = us > 65535 ? 65535 : (us < 0 ? 0 : us);
  can_frame f;
  if (proto::encode(st, ctr_status_++, f) == proto::EncodeResult::Ok) bus_.send(f);
  if (tick_no_ % 5 == 0 || transitioned_) send_supervisor_status();
  if (tick_no_ % 5 == 0) {
    proto::ControllerHeartbeat hb;
    hb.state = sm_.mode() == Mode::Fault ? proto::NodeState::Error : proto::NodeState::Run;
    hb.uptime = std::floor(t);
    if (proto::encode(hb, ctr_hb_++, f) == proto::EncodeResult::Ok) bus_.send(f);
  }
}

void CoreBase::send_supervisor_status() {
  proto::SupervisorStatus ss;
  ss.last_from = static_cast<proto::ControllerMode>(last_tr_.from);
  ss.last_to = static_cast<proto::ControllerMode>(last_tr_.to);
  ss.last_reason = static_cast<proto::TransitionReason>(last_tr_.reason);
  ss.speed_guard = static_cast<proto::GuardTrip>(speed_guard_.tripped());
  ss.guard_trips = static_cast<uint16_t>(std::min<uint64_t>(speed_guard_.trips(), 65535));
  ss.transitions = static_cast<uint16_t>(std::min<uint64_t>(stats_.transitions, 65535));
  can_frame f;
  if (proto::encode(ss, ctr_sup_++, f) == proto::EncodeResult::Ok) bus_.send(f);
}

supervisor::Observations CoreBase::observe(int64_t now_ns) {
  const auto now = static_cast<uint64_t>(now_ns);
  supervisor::Observations o;
  o.plant_fresh = rx_->get<proto::TopDriveStatus>().fresh(now);
  o.operator_fresh = rx_->get<proto::DrillerCommand>().fresh(now);
  const proto::DrillerCommand& dc = rx_->get<proto::DrillerCommand>().latest();
  o.operator_enable = dc.enable && dc.mode_request == proto::ControllerMode::Active;
  o.bad_frame_burst = bad_burst(now_ns);
  o.estimator_ok = estimator_ok_;
  o.miss_streak = policy_.misses_in_row();
  o.fail_streak = fail_streak_;
  o.good_streak = good_streak_;
  return o;
}

// The driller's controller choice, target and bit depth (from a fresh DrillerCommand).
void CoreBase::follow_driller() {
  const proto::DrillerCommand& dc = rx_->get<proto::DrillerCommand>().latest();
  driller_kind_ = static_cast<int>(dc.controller_request);
  target_ = dc.target_bit_speed;
  follow_depth(dc.bit_depth);
}

// The model-bank member for the reported depth; a change restarts the mismatch check on the
// new model's prediction (the NMPC's own switch is bumpless, OptimizerSolver).
void CoreBase::follow_depth(double bit_depth) {
  bit_depth_ = bit_depth;
  const int m = choose_model(models_, model_, bit_depth, cfg_.bank_hysteresis);
  if (m == model_) return;
  model_ = m;
  ++stats_.model_switches;
  monitor_.set_model(models_.periods[static_cast<std::size_t>(m)]);
}

// The speed guard on this tick's measured top-drive speed: armed while engaged (the mode the
// last setpoint was sent in) under a fresh driller enable, with fresh plant frames.
supervisor::GuardTrip CoreBase::step_guard(const supervisor::Observations& o, double speed) {
  const Mode m = sm_.mode();
  const bool engaged = (m == Mode::Active || m == Mode::Fallback) && o.operator_fresh &&
                       o.operator_enable && o.plant_fresh && !o.bad_frame_burst;
  if (speed_guard_.step(speed, target_, engaged, period_) != supervisor::GuardTrip::None)
    ++stats_.guard_trips;
  return speed_guard_.tripped();
}

// The controller in use: the driller's; after a speed-guard trip the baseline law (SoftSpeed if
// the baseline itself tripped); else the baseline (the well's best tuned one) in place of an
// optimizer while the model mismatches, if so configured ([daemon] mismatch_fallback).
void CoreBase::choose_controller() {
  int want = driller_kind_;
  if (speed_guard_.tripped() != supervisor::GuardTrip::None)
    want = driller_kind_ == cfg_.baseline ? kSoftSpeed : cfg_.baseline;
  else if (cfg_.mismatch_fallback && monitor_.mismatch() &&
           optimizer_for(want) != Optimizer::None &&
           laws_[static_cast<std::size_t>(cfg_.baseline)] != nullptr)
    want = cfg_.baseline;
  if (laws_[static_cast<std::size_t>(want)] == nullptr && optimizer_for(want) == Optimizer::None)
    want = driller_kind_;  // no such law built (tests): FALLBACK's SoftSpeed drives instead
  if (want == kind_) return;
  select(want);
  need_reset_ = true;
  policy_.reset();
  good_streak_ = fail_streak_ = 0;
}

void CoreBase::note_estimate(const SolveAnswer& ans) noexcept {
  bit_estimate_ = ans.bit_speed;
  if (ans.model >= 0 && ans.model < models_.size()) model_in_use_ = ans.model;
  nis_ = ans.innovation_variance > 0 ? ans.innovation * ans.innovation / ans.innovation_variance : -1;
}

void CoreBase::step_mode(double t, const supervisor::Observations& o) {
  if (const supervisor::Transition tr = sm_.step(o)) {
    ++stats_.transitions;
    last_tr_ = tr;
    transitioned_ = true;
    events_->try_push(EventRecord{t, static_cast<uint8_t>(tr.from), static_cast<uint8_t>(tr.to),
                                  static_cast<uint8_t>(tr.reason)});
    if (tr.to == Mode::Active && tr.from == Mode::Fallback) {
      need_reset_ = true;
      policy_.reset();
    }
  }
}

// The status age low-passed over about a second, plus the drive latency: the wake-up jitter of a
// single tick (a few hundred microseconds) is not a change of the loop delay, and a prediction
// that followed it would differ tick by tick for nothing.
double CoreBase::measured_delay(int64_t status_age_ns) noexcept {
  const double age = 1e-9 * static_cast<double>(status_age_ns);
  if (age <= 0) return cfg_.drive_latency;  // none measured (lockstep, no frame yet)
  age_mean_ = age_mean_ < 0 ? age : age_mean_ + period_ / (kAgeSmoothing + period_) * (age - age_mean_);
  return age_mean_ + cfg_.drive_latency;
}

TickInput CoreBase::read(int64_t now_ns) {
  if (t0_ns_ < 0) {
    t0_ns_ = now_ns;
    window_start_ = now_ns;
  }
  // A period no tick ran (the loop skipped its due time after a stall): nothing was sent in it,
  // so the setpoint in force held through it; the MPCs carry their estimate over it on that.
  if (last_tick_ns_ >= 0 && static_cast<double>(now_ns - last_tick_ns_) > 1.5e9 * period_)
    prev_sp_in_force_ = sp_in_force_;
  last_tick_ns_ = now_ns;
  TickInput in;
  in.t = static_cast<double>(now_ns - t0_ns_) / 1e9;
  ++stats_.ticks;
  nis_ = -1;
  transitioned_ = false;
  read_frames(now_ns);
  supervisor::Observations o = observe(now_ns);
  if (o.operator_fresh) follow_driller();
  const proto::TopDriveStatus& ts = rx_->get<proto::TopDriveStatus>().latest();
  o.speed_guard = step_guard(o, ts.speed);
  choose_controller();
  step_mode(in.t, o);

  in.m.top_drive_speed = ts.speed;
  in.m.torque = ts.motor_torque;
  in.status_age_ns = bus_.status_age_ns();
  if (cfg_.delay_compensation) in.m.measured_delay = measured_delay(in.status_age_ns);
  if (cfg_.torque_compensation)
    in.m.torque -= drive_inertia_ * (sp_in_force_ - prev_sp_in_force_) / period_;
  in.motor_torque = ts.motor_torque;
  in.status_word = ts.status_word;
  in.mode = sm_.mode();
  in.plant_fresh = o.plant_fresh;
  return in;
}

bool CoreBase::engage(const TickInput& in) {
  const bool engaged = in.mode == Mode::Active || in.mode == Mode::Fallback;
  if (engaged && !engaged_) {
    // Engaging (from STANDBY or FAULT): the setpoint in force is what the drive runs at now.
    guard_.reset(in.m.top_drive_speed);
    sp_in_force_ = prev_sp_in_force_ = guard_.last();
    need_reset_ = true;
  }
  engaged_ = engaged;
  if (!engaged) {
    // Not engaged: no setpoint (the drive's own watchdog holds and ramps); restart bumplessly.
    need_reset_ = true;
    fallback_engaged_ = false;
    policy_.reset();
    good_streak_ = fail_streak_ = 0;
    estimator_ok_ = true;
    guard_.reset(in.plant_fresh ? in.m.top_drive_speed : guard_.last());
    sp_in_force_ = prev_sp_in_force_ = guard_.last();
  }
  return engaged;
}

// STANDBY: keep the selected law's estimator converging on what the drive does, so that a
// switch-on starts from a settled estimate (as `stickslip eval` does before t_on).
void CoreBase::track_law(const TickInput& in) {
  law_->track(in.m, sp_in_force_, in.t);
  bit_estimate_ = law_->bit_estimate().speed;
}

double CoreBase::step_law(const TickInput& in) {
  if (need_reset_) {
    law_->reset(in.m, sp_in_force_, target_);
    need_reset_ = false;
  }
  law_->set_target(target_);
  const double u = law_->step(in.m, in.t).setpoint;
  last_solve_ns_ = 0;
  const control::BitEstimate be = law_->bit_estimate();
  bit_estimate_ = be.speed;
  return u;
}

SolveJob CoreBase::job(const TickInput& in, bool track) const {
  return SolveJob{in.m,  in.t,  target_,           sp_in_force_, optimizer_, !track && need_reset_,
                  track, prev_sp_in_force_, model_};
}

// FALLBACK: the optimizer's tracking answers, counted towards recovery.
void CoreBase::on_tracking_answer(Exchange e, const SolveAnswer& ans) {
  if (e == Exchange::Busy) ++stats_.busy;
  if (e == Exchange::Answered && ans.plan.status == supervisor::PlanStatus::Ok) {
    ++good_streak_;
    note_estimate(ans);
    estimator_ok_ = !diverged(ans, cfg_.max_bit_variance_growth);
  } else {
    good_streak_ = 0;
    ++stats_.misses;
  }
  need_reset_ = true;
}

// ACTIVE: a good plan's first move, else the shifted plan, else (Source::Fallback) SoftSpeed.
// wait_ns: from the tick's start to its deadline (the solve time reported on a miss).
supervisor::Source CoreBase::on_optimizer_answer(Exchange e, const SolveAnswer& ans,
                                                 int64_t wait_ns, double& u) {
  if (e == Exchange::Busy) ++stats_.busy;
  else need_reset_ = false;  // the job (with its reset) was taken
  if (e == Exchange::Answered && ans.plan.usable()) {
    ++good_streak_;
    fail_streak_ = 0;
    last_solve_ns_ = ans.plan.solve_ns;
    note_estimate(ans);
    estimator_ok_ =
        (ans.flags & control::kEstimatorReset) == 0 && !diverged(ans, cfg_.max_bit_variance_growth);
    u = policy_.on_answer(ans.plan);
    return Source::Solver;
  }
  good_streak_ = 0;
  if (e == Exchange::Answered) {
    ++fail_streak_;
    ++stats_.solver_failures;
    last_solve_ns_ = ans.plan.solve_ns;
  } else {
    ++stats_.misses;
    last_solve_ns_ = wait_ns;
  }
  return policy_.on_miss(u) ? Source::Shifted : Source::Fallback;
}

TickCommand CoreBase::with_fallback(const TickInput& in, Source src, double u) {
  // FALLBACK: SoftSpeed drives, unless the speed guard's baseline law is in use.
  if (in.mode == Mode::Fallback)
    src = sm_.guard_fallback() && law_ != nullptr && kind_ != driller_kind_ ? Source::Baseline
                                                                           : Source::Fallback;
  if (src == Source::Fallback) {
    if (!fallback_engaged_) {
      fallback_.reset(in.m, guard_.last(), target_);
      fallback_engaged_ = true;
    }
    fallback_.set_target(target_);
    u = fallback_.step(in.m, in.t).setpoint;
    ++stats_.fallback_ticks;
  } else {
    if (fallback_engaged_) need_reset_ = true;  // the optimizer restarts from what is applied
    fallback_engaged_ = false;
  }
  return TickCommand{u, src, true};
}

void CoreBase::send_setpoint(double u) {
  proto::SpeedSetpoint sp;
  sp.speed = guard_.apply(u);
  can_frame f;
  if (proto::encode(sp, ctr_sp_++, f) == proto::EncodeResult::Ok) {
    bus_.send(f);
    proto::SpeedSetpoint back;
    proto::unpack(f, back);
    prev_sp_in_force_ = sp_in_force_;
    sp_in_force_ = back.speed;  // what the drive decodes
    sent_ = true;
    ++stats_.setpoints_sent;
  }
}

void CoreBase::write(const TickInput& in, const TickCommand& cmd, int64_t now_ns,
                     int64_t lateness_ns) {
  sent_ = false;
  if (cmd.engaged) send_setpoint(cmd.setpoint);
  if (in.plant_fresh) monitor_.update(in.t, in.m.torque, nis_);
  if (monitor_.mismatch()) ++stats_.mismatch_ticks;
  send_status(in.t);
  bus_.flush();
  healthy_ = lateness_ns < static_cast<int64_t>(period_ * 0.5e9);
  push_telemetry(in, cmd.source, now_ns, lateness_ns);
  ++tick_no_;
}

void CoreBase::push_telemetry(const TickInput& in, Source src, int64_t now_ns,
                              int64_t lateness_ns) {
  TelemetryRow row;
  row.t = in.t;
  row.tick = tick_no_;
  row.lateness_ns = lateness_ns;
  row.solve_ns = last_solve_ns_;
  row.latency_ns = sent_ ? bus_.setpoint_latency_ns() : 0;
  row.status_age_ns = in.status_age_ns;
  row.loop_delay = cfg_.settings.delay + in.m.measured_delay;
  row.top_drive_speed = in.m.top_drive_speed;
  row.motor_torque = in.motor_torque;
  row.torque = in.m.torque;
  row.bit_estimate = bit_estimate_;
  row.target = target_;
  row.setpoint = sent_ ? sp_in_force_ : std::nan("");
  row.misses = stats_.misses;
  row.status_word = in.status_word;
  row.mode = static_cast<uint8_t>(in.mode);
  row.controller = static_cast<uint8_t>(fallback_engaged_ ? kSoftSpeed : kind_);
  row.source = static_cast<uint8_t>(src);
  row.sent = static_cast<uint8_t>(sent_);
  row.clock_ns = now_ns;
  const proto::BusStats& b = bus_stats_;
  row.timeouts = b.timeouts;
  row.crc_errors = b.crc_errors;
  row.repeats = b.repeats;
  row.dlc_errors = b.dlc_errors;
  row.out_of_range = b.out_of_range;
  row.lost_frames = b.lost_frames;
  row.counter_jumps = b.counter_jumps;
  row.solver_failures = stats_.solver_failures;
  row.solver_busy = stats_.busy;
  row.bit_depth = bit_depth_;
  row.model_depth = model_depth();
  row.mismatch = static_cast<uint8_t>(monitor_.mismatch() ? 1 + monitor_.reasons() : 0);
  row.period_measured = monitor_.measured_period();
  row.period_model = monitor_.model_period();
  row.residual = monitor_.residual();
  row.reason = static_cast<uint8_t>(last_tr_.reason);
  row.guard = static_cast<uint8_t>(speed_guard_.tripped());
  row.guard_trips = speed_guard_.trips();
  telemetry_->try_push(row);
}

}  // namespace stickslip::daemon
