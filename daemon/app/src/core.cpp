#include "stickslip/daemon/core.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::daemon {

using supervisor::Mode;
using supervisor::Source;

// The bus carries the state machine's reasons and the guard's trips in the DBC's value tables.
static_assert(supervisor::kReasonCount == static_cast<int>(proto::kTransitionReasonValues.size()));
static_assert(static_cast<int>(proto::TransitionReason::SpeedStall) ==
              static_cast<int>(supervisor::Reason::SpeedStall));
static_assert(static_cast<int>(proto::TransitionReason::TargetChanged) ==
              static_cast<int>(supervisor::Reason::TargetChanged));
static_assert(static_cast<int>(proto::GuardTrip::Runaway) ==
              static_cast<int>(supervisor::GuardTrip::Runaway));

namespace {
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
    : cfg_(cfg), period_(cfg.period()), drive_inertia_(drive_inertia),
      io_(bus, cfg.bad_frame_window), sup_(cfg, models.torque_hysteresis),
      ctl_(cfg, laws, fallback, std::move(models)),
      telemetry_(std::make_unique<runtime::SpscQueue<TelemetryRow, 4096>>()),
      events_(std::make_unique<runtime::SpscQueue<EventRecord, 256>>()) {
  sup_.mismatch().set_model(ctl_.model_period());
}

CoreBase::~CoreBase() = default;

// The driller's controller choice, target and bit depth (from a fresh DrillerCommand). A new
// bank member restarts the mismatch check on its prediction (the NMPC's own switch is bumpless,
// OptimizerSolver).
void CoreBase::follow_driller() {
  if (!ctl_.follow_driller(io_.driller())) return;
  ++stats_.model_switches;
  sup_.mismatch().set_model(ctl_.model_period());
}

void CoreBase::choose_controller() {
  const bool tripped = sup_.speed_guard().tripped() != supervisor::GuardTrip::None;
  if (ctl_.choose(tripped, sup_.mismatch().mismatch())) sup_.restart();
}

void CoreBase::step_mode(double t, const supervisor::Observations& o) {
  const supervisor::Transition tr = sup_.step_mode(o);
  if (!tr) return;
  ++stats_.transitions;
  events_->try_push(EventRecord{t, static_cast<uint8_t>(tr.from), static_cast<uint8_t>(tr.to),
                                static_cast<uint8_t>(tr.reason)});
  if (tr.to == Mode::Active && tr.from == Mode::Fallback) ctl_.request_restart();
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
  if (t0_ns_ < 0) t0_ns_ = now_ns;
  // A period no tick ran (the loop skipped its due time after a stall): nothing was sent in it,
  // so the setpoint in force held through it; the MPCs carry their estimate over it on that.
  if (last_tick_ns_ >= 0 && static_cast<double>(now_ns - last_tick_ns_) > 1.5e9 * period_)
    prev_sp_in_force_ = sp_in_force_;
  last_tick_ns_ = now_ns;
  TickInput in;
  in.t = static_cast<double>(now_ns - t0_ns_) / 1e9;
  ++stats_.ticks;
  ctl_.clear_nis();
  io_.read_frames(now_ns);
  const proto::DrillerCommand& dc = io_.driller();
  supervisor::Observations o =
      sup_.observe(io_.plant_fresh(now_ns), io_.driller_fresh(now_ns),
                   dc.enable && dc.mode_request == proto::ControllerMode::Active,
                   io_.bad_burst(now_ns));
  if (o.operator_fresh) follow_driller();
  const proto::TopDriveStatus& ts = io_.top_drive();
  if (sup_.step_guard(o, ts.speed, ctl_.target())) ++stats_.guard_trips;
  choose_controller();
  step_mode(in.t, o);

  in.m.top_drive_speed = ts.speed;
  in.m.torque = ts.motor_torque;
  in.status_age_ns = io_.status_age_ns();
  if (cfg_.delay_compensation) in.m.measured_delay = measured_delay(in.status_age_ns);
  if (cfg_.torque_compensation)
    in.m.torque -= drive_inertia_ * (sp_in_force_ - prev_sp_in_force_) / period_;
  in.motor_torque = ts.motor_torque;
  in.status_word = ts.status_word;
  in.mode = sup_.mode();
  in.plant_fresh = o.plant_fresh;
  return in;
}

bool CoreBase::engage(const TickInput& in) {
  supervisor::SetpointGuard& guard = sup_.setpoint_guard();
  const bool engaged = in.mode == Mode::Active || in.mode == Mode::Fallback;
  if (engaged && !engaged_) {
    // Engaging (from STANDBY or FAULT): the setpoint in force is what the drive runs at now.
    guard.reset(in.m.top_drive_speed);
    sp_in_force_ = prev_sp_in_force_ = guard.last();
    ctl_.request_restart();
  }
  engaged_ = engaged;
  if (!engaged) {
    // Not engaged: no setpoint (the drive's own watchdog holds and ramps); restart bumplessly.
    ctl_.disengage();
    sup_.disengage();
    guard.reset(in.plant_fresh ? in.m.top_drive_speed : guard.last());
    sp_in_force_ = prev_sp_in_force_ = guard.last();
  }
  return engaged;
}

void CoreBase::track_law(const TickInput& in) { ctl_.track_law(in.m, sp_in_force_, in.t); }

double CoreBase::step_law(const TickInput& in) { return ctl_.step_law(in.m, sp_in_force_, in.t); }

SolveJob CoreBase::job(const TickInput& in, bool track) const {
  return ctl_.job(in.m, in.t, sp_in_force_, prev_sp_in_force_, track);
}

// FALLBACK: the optimizer's tracking answers, counted towards recovery.
void CoreBase::on_tracking_answer(Exchange e, const SolveAnswer& ans) {
  if (e == Exchange::Busy) ++stats_.busy;
  const bool good = e == Exchange::Answered && ans.plan.status == supervisor::PlanStatus::Ok;
  if (good) ctl_.note_estimate(ans);
  else ++stats_.misses;
  sup_.on_tracking(good, good && !diverged(ans, cfg_.max_bit_variance_growth));
  ctl_.request_restart();
}

// ACTIVE: a good plan's first move, else the shifted plan, else (Source::Fallback) SoftSpeed.
// wait_ns: from the tick's start to its deadline (the solve time reported on a miss).
supervisor::Source CoreBase::on_optimizer_answer(Exchange e, const SolveAnswer& ans,
                                                 int64_t wait_ns, double& u) {
  if (e == Exchange::Busy) ++stats_.busy;
  else ctl_.restart_taken();  // the job (with its reset) was taken
  if (e == Exchange::Answered && ans.plan.usable()) {
    ctl_.set_solve_ns(ans.plan.solve_ns);
    ctl_.note_estimate(ans);
    const bool estimator_ok =
        (ans.flags & control::kEstimatorReset) == 0 && !diverged(ans, cfg_.max_bit_variance_growth);
    u = sup_.on_plan(ans.plan, estimator_ok);
    return Source::Solver;
  }
  const bool answered = e == Exchange::Answered;
  if (answered) {
    ++stats_.solver_failures;
    ctl_.set_solve_ns(ans.plan.solve_ns);
  } else {
    ++stats_.misses;
    ctl_.set_solve_ns(wait_ns);
  }
  return sup_.on_failure(answered, u) ? Source::Shifted : Source::Fallback;
}

TickCommand CoreBase::with_fallback(const TickInput& in, Source src, double u) {
  // FALLBACK: SoftSpeed drives, unless the speed guard's baseline law is in use.
  if (in.mode == Mode::Fallback)
    src = sup_.guard_fallback() && ctl_.has_law() && ctl_.kind() != ctl_.driller_kind()
              ? Source::Baseline
              : Source::Fallback;
  if (src == Source::Fallback) {
    u = ctl_.step_fallback(in.m, last_setpoint(), in.t);
    ++stats_.fallback_ticks;
  } else {
    ctl_.leave_fallback();
  }
  return TickCommand{u, src, true};
}

void CoreBase::send_setpoint(double u) {
  double decoded = 0;
  if (!io_.send_setpoint(sup_.setpoint_guard().apply(u), decoded)) return;
  prev_sp_in_force_ = sp_in_force_;
  sp_in_force_ = decoded;  // what the drive decodes
  sent_ = true;
  ++stats_.setpoints_sent;
}

void CoreBase::send_status(double t) {
  proto::ControllerStatus st;
  st.mode = static_cast<proto::ControllerMode>(sup_.mode());
  st.active_controller = static_cast<proto::ControllerKind>(ctl_.reported_kind());
  st.model_mismatch = sup_.mismatch().mismatch();
  st.deadline_misses = static_cast<uint16_t>(stats_.misses > 16383 ? 16383 : stats_.misses);
  const double b = std::isfinite(ctl_.bit_estimate()) ? ctl_.bit_estimate() : 0.0;
  st.est_bit_speed = b < -60 ? -60 : (b > 60 ? 60 : b);
  const double us = static_cast<double>(ctl_.last_solve_ns()) / 1e3;
  st.last_solve_time = us > 65535 ? 65535 : (us < 0 ? 0 : us);
  io_.send(st);
  if (tick_no_ % 5 == 0 || sup_.transitioned()) send_supervisor_status();
  if (tick_no_ % 5 == 0) {
    proto::ControllerHeartbeat hb;
    hb.state = sup_.mode() == Mode::Fault ? proto::NodeState::Error : proto::NodeState::Run;
    hb.uptime = std::floor(t);
    io_.send(hb);
  }
}

void CoreBase::send_supervisor_status() {
  const supervisor::Transition tr = sup_.last_transition();
  const supervisor::SpeedGuard& g = sup_.speed_guard();
  proto::SupervisorStatus ss;
  ss.last_from = static_cast<proto::ControllerMode>(tr.from);
  ss.last_to = static_cast<proto::ControllerMode>(tr.to);
  ss.last_reason = static_cast<proto::TransitionReason>(tr.reason);
  ss.speed_guard = static_cast<proto::GuardTrip>(g.tripped());
  ss.guard_trips = static_cast<uint16_t>(std::min<uint64_t>(g.trips(), 65535));
  ss.transitions = static_cast<uint16_t>(std::min<uint64_t>(stats_.transitions, 65535));
  io_.send(ss);
}

void CoreBase::write(const TickInput& in, const TickCommand& cmd, int64_t now_ns,
                     int64_t lateness_ns) {
  sent_ = false;
  if (cmd.engaged) send_setpoint(cmd.setpoint);
  if (in.plant_fresh) sup_.mismatch().update(in.t, in.m.torque, ctl_.nis());
  if (sup_.mismatch().mismatch()) ++stats_.mismatch_ticks;
  send_status(in.t);
  io_.flush();
  healthy_ = lateness_ns < static_cast<int64_t>(period_ * 0.5e9);
  push_telemetry(in, cmd.source, now_ns, lateness_ns);
  ++tick_no_;
}

void CoreBase::push_telemetry(const TickInput& in, Source src, int64_t now_ns,
                              int64_t lateness_ns) {
  const control::MismatchMonitor& mon = sup_.mismatch();
  TelemetryRow row;
  row.t = in.t;
  row.tick = tick_no_;
  row.lateness_ns = lateness_ns;
  row.solve_ns = ctl_.last_solve_ns();
  row.latency_ns = sent_ ? io_.setpoint_latency_ns() : 0;
  row.status_age_ns = in.status_age_ns;
  row.loop_delay = cfg_.settings.delay + in.m.measured_delay;
  row.top_drive_speed = in.m.top_drive_speed;
  row.motor_torque = in.motor_torque;
  row.torque = in.m.torque;
  row.bit_estimate = ctl_.bit_estimate();
  row.target = ctl_.target();
  row.setpoint = sent_ ? sp_in_force_ : std::nan("");
  row.misses = stats_.misses;
  row.status_word = in.status_word;
  row.mode = static_cast<uint8_t>(in.mode);
  row.controller = static_cast<uint8_t>(ctl_.reported_kind());
  row.source = static_cast<uint8_t>(src);
  row.sent = static_cast<uint8_t>(sent_);
  row.clock_ns = now_ns;
  const proto::BusStats& b = io_.stats();
  row.timeouts = b.timeouts;
  row.crc_errors = b.crc_errors;
  row.repeats = b.repeats;
  row.dlc_errors = b.dlc_errors;
  row.out_of_range = b.out_of_range;
  row.lost_frames = b.lost_frames;
  row.counter_jumps = b.counter_jumps;
  row.solver_failures = stats_.solver_failures;
  row.solver_busy = stats_.busy;
  row.bit_depth = ctl_.bit_depth();
  row.model_depth = ctl_.model_depth();
  row.mismatch = static_cast<uint8_t>(mon.mismatch() ? 1 + mon.reasons() : 0);
  row.period_measured = mon.measured_period();
  row.period_model = mon.model_period();
  row.residual = mon.residual();
  row.reason = static_cast<uint8_t>(sup_.last_transition().reason);
  row.guard = static_cast<uint8_t>(sup_.speed_guard().tripped());
  row.guard_trips = sup_.speed_guard().trips();
  telemetry_->try_push(row);
}

}  // namespace stickslip::daemon
