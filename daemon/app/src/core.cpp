#include "stickslip/daemon/core.hpp"

#include <cmath>

#include "stickslip/proto/receiver.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::daemon {

using runtime::Mode;
using runtime::Source;

struct Core::Receivers {
  explicit Receivers(proto::BusStats& s) : status(s), driller(s), plant_hb(s) {}
  proto::Receiver<proto::TopDriveStatus> status;
  proto::Receiver<proto::DrillerCommand> driller;
  proto::Receiver<proto::PlantHeartbeat> plant_hb;
};

namespace {
constexpr int kSoftSpeed = static_cast<int>(proto::ControllerKind::Softspeed);
}  // namespace

Core::Core(const DaemonConfig& cfg, double drive_inertia, Bus& bus,
           std::array<control::Controller*, 5> laws, control::Controller& fallback,
           std::shared_ptr<runtime::Solver<SolveJob, SolveAnswer>> solver)
    : cfg_(cfg), period_(cfg.period()), drive_inertia_(drive_inertia), bus_(bus), laws_(laws),
      fallback_(fallback), worker_(std::move(solver)), sm_(cfg.sm), policy_(cfg.max_shifts),
      guard_(cfg.omega_min, cfg.limits.omega_max, cfg.limits.slew, cfg.period()),
      rx_(std::make_unique<Receivers>(bus_stats_)),
      telemetry_(std::make_unique<runtime::SpscQueue<TelemetryRow, 4096>>()),
      events_(std::make_unique<runtime::SpscQueue<EventRecord, 256>>()), kind_(cfg.controller),
      target_(cfg.target) {}

Core::~Core() { worker_.stop(std::chrono::milliseconds(200)); }

void Core::read_frames(int64_t now_ns) {
  can_frame f;
  const auto now = static_cast<uint64_t>(now_ns);
  while (bus_.recv(f)) {
    ++bus_stats_.rx_frames;
    ++window_rx_;
    if (f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) {
      ++bus_stats_.unknown_ids;
      continue;
    }
    switch (f.can_id & CAN_SFF_MASK) {
      case proto::TopDriveStatus::kId: rx_->status.on_frame(f, now); break;
      case proto::DrillerCommand::kId: rx_->driller.on_frame(f, now); break;
      case proto::PlantHeartbeat::kId: rx_->plant_hb.on_frame(f, now); break;
      default: ++bus_stats_.unknown_ids; --window_rx_; break;
    }
  }
}

bool Core::bad_burst(int64_t now_ns) {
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

void Core::send_status(double t) {
  proto::ControllerStatus st;
  st.mode = static_cast<proto::ControllerMode>(sm_.mode());
  st.active_controller =
      static_cast<proto::ControllerKind>(fallback_engaged_ ? kSoftSpeed : kind_);
  st.deadline_misses = static_cast<uint16_t>(stats_.misses > 32767 ? 32767 : stats_.misses);
  const double b = std::isfinite(bit_estimate_) ? bit_estimate_ : 0.0;
  st.est_bit_speed = b < -60 ? -60 : (b > 60 ? 60 : b);
  const double us = static_cast<double>(last_solve_ns_) / 1e3;
  st.last_solve_time = us > 65535 ? 65535 : (us < 0 ? 0 : us);
  can_frame f;
  if (proto::encode(st, ctr_status_++, f) == proto::EncodeResult::Ok) bus_.send(f);
  if (tick_no_ % 5 == 0) {
    proto::ControllerHeartbeat hb;
    hb.state = sm_.mode() == Mode::Fault ? proto::NodeState::Error : proto::NodeState::Run;
    hb.uptime = std::floor(t);
    if (proto::encode(hb, ctr_hb_++, f) == proto::EncodeResult::Ok) bus_.send(f);
  }
}

void Core::tick(int64_t now_ns, int64_t deadline_ns, int64_t lateness_ns) {
  if (t0_ns_ < 0) {
    t0_ns_ = now_ns;
    window_start_ = now_ns;
  }
  const double t = static_cast<double>(now_ns - t0_ns_) / 1e9;
  const int64_t wall_start = runtime::now_ns();
  ++stats_.ticks;
  read_frames(now_ns);

  const auto now = static_cast<uint64_t>(now_ns);
  runtime::Observations o;
  o.plant_fresh = rx_->status.fresh(now);
  o.operator_fresh = rx_->driller.fresh(now);
  const proto::DrillerCommand& dc = rx_->driller.latest();
  o.operator_enable = dc.enable && dc.mode_request == proto::ControllerMode::Active;
  o.bad_frame_burst = bad_burst(now_ns);
  o.estimator_ok = estimator_ok_;
  o.miss_streak = policy_.misses_in_row();
  o.fail_streak = fail_streak_;
  o.good_streak = good_streak_;
  if (o.operator_fresh) {
    const int want = static_cast<int>(dc.controller_request);
    if (want != kind_) {
      kind_ = want;
      need_reset_ = true;
      policy_.reset();
      good_streak_ = fail_streak_ = 0;
    }
    target_ = dc.target_bit_speed;
  }
  if (const runtime::Transition tr = sm_.step(o)) {
    ++stats_.transitions;
    events_->try_push(EventRecord{t, static_cast<uint8_t>(tr.from), static_cast<uint8_t>(tr.to),
                                  static_cast<uint8_t>(tr.reason)});
    if (tr.to == Mode::Active && tr.from == Mode::Fallback) {
      need_reset_ = true;
      policy_.reset();
    }
  }

  const proto::TopDriveStatus& ts = rx_->status.latest();
  control::Measurement m;
  m.top_drive_speed = ts.speed;
  m.torque = ts.motor_torque;
  if (cfg_.torque_compensation)
    m.torque -= drive_inertia_ * (sp_in_force_ - prev_sp_in_force_) / period_;

  const Mode mode = sm_.mode();
  if ((mode == Mode::Active || mode == Mode::Fallback) && !engaged_) {
    // Engaging (from STANDBY or FAULT): the setpoint in force is what the drive runs at now.
    guard_.reset(m.top_drive_speed);
    sp_in_force_ = prev_sp_in_force_ = guard_.last();
    need_reset_ = true;
  }
  engaged_ = mode == Mode::Active || mode == Mode::Fallback;
  Source src = Source::Solver;
  sent_ = false;
  if (mode == Mode::Standby || mode == Mode::Fault) {
    // Not engaged: no setpoint (the drive's own watchdog holds and ramps); restart bumplessly.
    need_reset_ = true;
    fallback_engaged_ = false;
    policy_.reset();
    good_streak_ = fail_streak_ = 0;
    estimator_ok_ = true;
    guard_.reset(o.plant_fresh ? m.top_drive_speed : guard_.last());
    sp_in_force_ = prev_sp_in_force_ = guard_.last();
    if (mode == Mode::Standby && o.plant_fresh) {
      // Keep the selected controller's estimator converging on what the drive does, so that a
      // switch-on starts from a settled estimate (as `stickslip eval` does before t_on).
      control::Controller* law = laws_[static_cast<std::size_t>(kind_)];
      if (law != nullptr) {
        law->track(m, sp_in_force_, t);
        bit_estimate_ = law->bit_estimate().speed;
      } else {
        SolveJob job{m, t, target_, sp_in_force_, kind_, false, true};
        SolveAnswer ans;
        if (worker_.post(job, deadline_ns) == runtime::DeadlineWorker<SolveJob, SolveAnswer>::Post::Posted &&
            worker_.wait_answer(deadline_ns, ans))
          bit_estimate_ = ans.bit_speed;
      }
    }
  } else {
    double u = guard_.last();
    control::Controller* law = laws_[static_cast<std::size_t>(kind_)];
    if (law == nullptr && mode == Mode::Fallback) {
      // FALLBACK: SoftSpeed drives; the optimizer only tracks (its estimator follows what is
      // applied). Tracking answered in time, tick after tick, is the sign that the worker is
      // healthy again; the optimizer then restarts bumplessly (reset) on the way back to ACTIVE.
      SolveJob job{m, t, target_, sp_in_force_, kind_, false, true};
      SolveAnswer ans;
      const bool posted =
          worker_.post(job, deadline_ns) == runtime::DeadlineWorker<SolveJob, SolveAnswer>::Post::Posted;
      if (!posted) ++stats_.busy;
      if (posted && worker_.wait_answer(deadline_ns, ans) && ans.plan.status >= 0) {
        ++good_streak_;
        bit_estimate_ = ans.bit_speed;
        estimator_ok_ = !(ans.bit_variance > cfg_.max_bit_variance);
      } else {
        good_streak_ = 0;
        ++stats_.misses;
      }
      need_reset_ = true;
      src = Source::Fallback;
    } else if (law == nullptr) {  // optimizing controller on the worker, behind the deadline
      SolveJob job{m, t, target_, sp_in_force_, kind_, need_reset_, false, prev_sp_in_force_};
      SolveAnswer ans;
      bool answered = false;
      if (worker_.post(job, deadline_ns) == runtime::DeadlineWorker<SolveJob, SolveAnswer>::Post::Posted) {
        need_reset_ = false;
        answered = worker_.wait_answer(deadline_ns, ans);
      } else {
        ++stats_.busy;
      }
      if (answered && ans.plan.usable() && ans.plan.status >= 0) {
        ++good_streak_;
        fail_streak_ = 0;
        last_solve_ns_ = ans.plan.solve_ns;
        bit_estimate_ = ans.bit_speed;
        estimator_ok_ = (ans.flags & control::kEstimatorReset) == 0 &&
                        !(ans.bit_variance > cfg_.max_bit_variance);
        u = policy_.on_answer(ans.plan);
      } else {
        good_streak_ = 0;
        if (answered) {
          ++fail_streak_;
          ++stats_.solver_failures;
          last_solve_ns_ = ans.plan.solve_ns;
        } else {
          ++stats_.misses;
          last_solve_ns_ = deadline_ns - wall_start;
        }
        if (!policy_.on_miss(u)) src = Source::Fallback;
        else src = Source::Shifted;
      }
    } else {
      if (need_reset_) {
        law->reset(m, sp_in_force_, target_);
        need_reset_ = false;
      }
      law->set_target(target_);
      u = law->step(m, t).setpoint;
      last_solve_ns_ = 0;
      const control::BitEstimate be = law->bit_estimate();
      bit_estimate_ = be.speed;
    }
    if (mode == Mode::Fallback) src = Source::Fallback;
    if (src == Source::Fallback) {
      if (!fallback_engaged_) {
        fallback_.reset(m, guard_.last(), target_);
        fallback_engaged_ = true;
      }
      fallback_.set_target(target_);
      u = fallback_.step(m, t).setpoint;
      ++stats_.fallback_ticks;
    } else {
      if (fallback_engaged_) need_reset_ = true;  // the optimizer restarts from what is applied
      fallback_engaged_ = false;
    }
    u = guard_.apply(u);
    proto::SpeedSetpoint sp;
    sp.speed = u;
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
  send_status(t);
  bus_.flush();
  healthy_ = lateness_ns < static_cast<int64_t>(period_ * 0.5e9);
  TelemetryRow row{t, tick_no_, lateness_ns, last_solve_ns_, sent_ ? bus_.setpoint_latency_ns() : 0,
                   m.top_drive_speed, ts.motor_torque, m.torque, bit_estimate_, target_,
                   sent_ ? sp_in_force_ : std::nan(""), stats_.misses, ts.status_word,
                   static_cast<uint8_t>(mode), static_cast<uint8_t>(fallback_engaged_ ? kSoftSpeed : kind_),
                   static_cast<uint8_t>(src), static_cast<uint8_t>(sent_), now_ns};
  const proto::BusStats& b = bus_stats_;
  for (std::size_t i = 0; const uint64_t v : {b.timeouts, b.crc_errors, b.repeats, b.dlc_errors,
                                              b.out_of_range, b.lost_frames, b.counter_jumps})
    row.bus[i++] = v;
  telemetry_->try_push(row);
  ++tick_no_;
}

}  // namespace stickslip::daemon
