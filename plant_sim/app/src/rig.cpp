#include "stickslip/rig/rig.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/proto/receiver.hpp"

namespace stickslip::rig {

RigConfig load_rig_config(const ConfigTable& root) {
  RigConfig c;
  if (auto r = root.table("rig")) {
    c.rate_hz = r->number_in_or("rate_hz", 1.0, 2000.0, c.rate_hz);
    c.control_period = r->number_in_or("control_period", 1e-4, 1.0, c.control_period);
    c.setpoint_timeout = r->number_in_or("setpoint_timeout", 1e-3, 10.0, c.setpoint_timeout);
    c.hold_time = r->number_in_or("hold_time", 0.0, 60.0, c.hold_time);
    c.safe_speed = r->number_in_or("safe_speed", 0.0, 50.0, c.safe_speed);
    c.safe_ramp = r->number_in_or("safe_ramp", 1e-3, 100.0, c.safe_ramp);
    c.report_motor_torque = r->choice("report_torque", {"surface", "motor"}, "surface") == "motor";
    c.delays.sensor = r->number_in_or("sensor_delay", 0.0, plant::kMaxLoopDelay, 0.0);
    c.delays.actuation = r->number_in_or("actuation_delay", 0.0, plant::kMaxLoopDelay, 0.0);
    r->reject_unknown();
  }
  if (auto d = root.table("driller")) {
    c.driller_panel = d->boolean_or("panel", c.driller_panel);
    c.driller_period = d->number_in_or("period", 1e-3, 10.0, c.driller_period);
    d->reject_unknown();
  }
  return c;
}

PlantSimConfig load_plant_sim_config(const ConfigTable& root) {
  PlantSimConfig c;
  if (root.has("well"))
    root.fail("well", "was replaced by `plant_sim --well WELL`: plant_sim.toml holds the rig "
                      "settings only, the well comes from the command line (docs/daemon.md "
                      "\"Bring up a well\")");
  if (auto b = root.table("bus")) {
    c.interface_name = b->string_or("interface", c.interface_name);
    b->reject_unknown();
  }
  c.rig = load_rig_config(root);
  c.mode = root.choice("mode", {"realtime", "lockstep"}, c.mode);
  root.reject_unknown();
  return c;
}

plant::LoopDelays run_delays(const RigConfig& cfg, const Scenario& sc) {
  plant::LoopDelays d = cfg.delays;
  if (sc.sensor_delay) d.sensor = *sc.sensor_delay;
  if (sc.actuation_delay) d.actuation = *sc.actuation_delay;
  return d;
}

namespace {
// The shortest plant step either mode takes (real time 1/rate_hz; lockstep the control period
// cut into 1/rate_hz substeps), which sizes the sensor delay's buffer.
double shortest_step(const RigConfig& c) {
  const int sub = std::max(1, static_cast<int>(std::lround(c.control_period * c.rate_hz)));
  return std::min(1.0 / c.rate_hz, c.control_period / sub);
}
constexpr double kMaxSetpointRate = 2000;  // [1/s] the actuation queue's size (a flood is faster; it drops its oldest)
}  // namespace

struct Rig::Rx {
  explicit Rx(proto::BusStats& s) : setpoint(s) {}
  proto::Receiver<proto::SpeedSetpoint> setpoint;
};

Rig::Rig(const plant::Model& model, const plant::SimOptions& opts, const RigConfig& cfg,
         Scenario scenario, std::shared_ptr<const plant::WellAtDepth> well)
    : model_(&model), opts_(opts), well_(std::move(well)), cfg_(cfg), scenario_(std::move(scenario)),
      delays_(run_delays(cfg_, scenario_)),
      sensed_(delays_.sensor, shortest_step(cfg_)),
      arriving_(delays_.actuation, kMaxSetpointRate),
      sim_(std::make_unique<plant::Simulator>(model, opts)), rx_(std::make_unique<Rx>(stats_)) {
  // A `delay` fault holds frames in a fixed queue: refuse one it cannot hold (it would turn
  // into loss). Status frames go out at rate_hz (real time) or every 1/rate_hz of plant time.
  for (const Event& e : scenario_.events)
    if (e.fault == Fault::Delay && e.fault_delay * cfg_.rate_hz >= kMaxDelayed)
      throw InputError("fault_delay", "a delay of " + std::to_string(e.fault_delay) + " s holds " +
                                          std::to_string(static_cast<int>(e.fault_delay * cfg_.rate_hz)) +
                                          " frames at " + std::to_string(cfg_.rate_hz) +
                                          " Hz; at most " + std::to_string(kMaxDelayed - 1) + " fit");
  // Every depth the scenario drills to must be a string the well can give: refused before the
  // run, naming the event, rather than plant_sim stopping at the event.
  if (well_)
    for (const Event& e : scenario_.events)
      if (e.bit_depth) {
        try {
          (void)well_->at(*e.bit_depth);
        } catch (const InputError& err) {
          throw InputError("bit_depth", "the event at t = " + std::to_string(e.t) + " s: " + err.what());
        }
      }
  if (scenario_.drilling.on()) start_drilling();
  top_drive_ = scenario_.start_speed;
  cmd_ = top_drive_;
  if (scenario_.start_rest)
    sim_->reset_rest();  // string at rest; the drive ramps to the driller's speed at its slew
  else
    sim_->reset_steady(cmd_);
  apply_events();
  sense();
  sample_ = RigSample{0, cmd_, sim_->command(), sim_->outputs().top_drive_speed,
                      sim_->outputs().motor_torque, sim_->outputs().surface_torque,
                      sim_->outputs().bit_speed, sim_->outputs().bit_torque, 0};
}

Rig::~Rig() = default;

// The string at the new depth, from the state now: the elements below keep their speeds and
// twists, the ones added at the top take the old top element's (plant::state_at_depth); the
// bit's friction parameters in force (a weight-on-bit or mu event) carry over. Allocates: a
// scenario event, not the step loop.
void Rig::move_bit_to(double depth) {
  auto m = std::make_unique<plant::Model>(well_->at(depth));
  auto sim = std::make_unique<plant::Simulator>(*m, opts_);
  sim->reset(plant::state_at_depth(*model_, sim_->state(), *m), sim_->command(), sim_->time());
  plant::Params p = sim->params();
  p.bit.normal = sim_->params().bit.normal;
  p.bit.mu = sim_->params().bit.mu;
  sim->set_params(p);
  sim_ = std::move(sim);
  deeper_ = std::move(m);
  model_ = deeper_.get();
}

// [drilling]: the depth reported from the start, the connections' events merged in, and the
// deepest string the run reaches checked against the well before it starts.
void Rig::start_drilling() {
  const Drilling& d = scenario_.drilling;
  drill_d0_ = d.depth > 0 ? d.depth : model_->string_length;
  bit_depth_ = drill_d0_;
  add_connections(scenario_, drill_d0_);
  if (!well_) return;
  const double deepest = drilling_depth(d, drill_d0_, scenario_.duration);
  try {
    if (d.depth > 0) (void)well_->at(d.depth);
    (void)well_->at(deepest);
  } catch (const InputError& err) {
    throw InputError("[drilling]", "the run drills from " + std::to_string(drill_d0_) + " to " +
                                       std::to_string(deepest) + " m: " + err.what());
  }
  if (std::abs(drill_d0_ - model_->string_length) >= model_->element_length) move_bit_to(drill_d0_);
  sim_depth_ = model_->string_length;  // whole elements: within one of the reported depth
}

// Drilling: the depth as it rises; the simulated string follows in whole elements (the
// lumped string's resolution), so the rig rebuilds it (allocating) once per element drilled.
void Rig::drill() {
  bit_depth_ = drilling_depth(scenario_.drilling, drill_d0_, sim_->time());
  if (well_ && bit_depth_ - sim_depth_ >= model_->element_length) {
    move_bit_to(bit_depth_);
    sim_depth_ = model_->string_length;
  }
}

double Rig::time() const { return sim_->time(); }

void Rig::on_frame(const can_frame& f) {
  ++stats_.rx_frames;
  const uint32_t id = f.can_id & CAN_SFF_MASK;
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) == 0 && id == proto::SpeedSetpoint::kId) {
    if (fault_ == Fault::IgnoreSetpoints || driller_drives_) return;
    const uint64_t now = static_cast<uint64_t>(std::llround(sim_->time() * 1e9));
    if (rx_->setpoint.on_frame(f, now) == proto::RxResult::Ok) {
      arriving_.push(sim_->time(), rx_->setpoint.latest().speed);
      take_due_setpoints();  // at once when there is no actuation delay
      ++setpoints_;
    }
    return;
  }
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) == 0 &&
      (id == proto::ControllerHeartbeat::kId || id == proto::ControllerStatus::kId)) {
    ++stats_.rx_ok;
    return;
  }
  ++stats_.unknown_ids;
}

void Rig::apply_events() {
  const double t = sim_->time();
  while (next_event_ < scenario_.events.size() &&
         scenario_.events[next_event_].t <= t + 1e-9) {
    const Event& e = scenario_.events[next_event_++];
    if (e.enable || e.controller || e.target || e.bit_depth) driller_dirty_ = true;
    if (e.enable) enable_ = *e.enable;
    // Disabling the law hands the drive back to the driller's own speed until it is enabled.
    if (e.enable) driller_drives_ = !*e.enable;
    if (driller_drives_) have_setpoint_ = false;
    if (e.controller) controller_ = *e.controller;
    if (e.target) target_ = *e.target;
    if (e.top_drive) top_drive_ = *e.top_drive;
    if (e.bit_depth) {
      bit_depth_ = *e.bit_depth;
      if (well_) move_bit_to(bit_depth_);
    }
    if (e.weight_on_bit || e.mu) {
      plant::Params p = sim_->params();
      if (e.weight_on_bit) p.bit.normal = *e.weight_on_bit;
      if (e.mu) p.bit.mu = *e.mu;
      sim_->set_params(p);
    }
    if (e.fault != Fault::None) {
      fault_ = e.fault;
      fault_until_ = e.t + e.fault_duration;
      fault_event_ = e;
      fault_frames_ = 0;
    }
  }
  if (fault_ != Fault::None && t >= fault_until_ - 1e-9) fault_ = Fault::None;
  if (scenario_.drilling.on()) drill();
}

// Setpoints whose actuation delay has run out are the drive's (its watchdog counts from then,
// less the receive window: from the arrival, to the step).
void Rig::take_due_setpoints() {
  double v = 0, te = 0;
  if (!arriving_.due(sim_->time(), v, te) || driller_drives_) return;  // in flight when disabled: dropped
  setpoint_ = v;
  last_sp_t_ = te - rx_window_;
  have_setpoint_ = true;
}

// What the drive's sensors read now, for the status frames sensor_delay later.
void Rig::sense() {
  const auto& o = sim_->outputs();
  sensed_.push(sim_->time(), {o.top_drive_speed, o.surface_torque, o.motor_torque});
}

double Rig::drive_command(double dt) {
  const double t = sim_->time();
  status_word_ = proto::TopDriveStatus::kStatusWordEnabled;
  if (!have_setpoint_) {
    cmd_ = top_drive_;
    return cmd_;
  }
  const double age = t - last_sp_t_;
  if (age <= cfg_.setpoint_timeout + 1e-9) {
    cmd_ = setpoint_;
  } else if (age <= cfg_.setpoint_timeout + cfg_.hold_time + 1e-9) {
    status_word_ |= proto::TopDriveStatus::kStatusWordSetpointTimeout;  // hold cmd_
  } else {
    status_word_ |= proto::TopDriveStatus::kStatusWordSetpointTimeout |
                    proto::TopDriveStatus::kStatusWordRampToSafe;
    const double step = cfg_.safe_ramp * dt;
    if (cmd_ > cfg_.safe_speed + step)
      cmd_ -= step;
    else if (cmd_ < cfg_.safe_speed - step)
      cmd_ += step;
    else
      cmd_ = cfg_.safe_speed;
  }
  return cmd_;
}

bool Rig::advance(double dt) {
  apply_events();
  take_due_setpoints();
  const double u = drive_command(dt);
  if (!sim_failed_ && sim_->step(dt, u) != plant::SimStatus::Ok) sim_failed_ = true;
  sense();
  apply_events();  // events due at the new time are in force for what is published now
  if (sim_failed_) status_word_ |= proto::TopDriveStatus::kStatusWordFault;
  const auto& o = sim_->outputs();
  if (std::abs(o.motor_torque) >= model_->drive.torque_limit)
    status_word_ |= proto::TopDriveStatus::kStatusWordTorqueLimit;
  sample_ = RigSample{sim_->time(), have_setpoint_ ? setpoint_ : top_drive_, sim_->command(),
                      o.top_drive_speed, o.motor_torque, o.surface_torque, o.bit_speed,
                      o.bit_torque, status_word_};
  return !sim_failed_;
}

namespace {
double clampv(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
}  // namespace

int Rig::status_frames(can_frame out[kMaxStatusFrames]) {
  int n = 0;
  const auto& o = sim_->outputs();
  const double now = sim_->time();
  // Delayed frames whose time has come go first (in order), also after the fault has ended.
  while (delayed_n_ > 0 && delayed_[0].release <= now + 1e-9) {
    out[n++] = delayed_[0].f;
    for (int i = 1; i < delayed_n_; ++i) delayed_[static_cast<std::size_t>(i - 1)] = delayed_[static_cast<std::size_t>(i)];
    --delayed_n_;
  }
  if (fault_ != Fault::Reorder && held_valid_) {  // reorder over: the held frame goes out
    out[n++] = held_;
    held_valid_ = false;
  }
  if (fault_ != Fault::MuteStatus) {
    const auto seen = sensed_.at(now);  // top-drive speed, surface torque, motor torque
    proto::TopDriveStatus s;
    s.speed = clampv(seen[0], -60, 60);
    // The drive reports the torque into the string: its motor torque less its own inertia
    // term (the inertia-compensated torque drives report; `report_torque = "motor"` sends the
    // raw motor torque instead).
    const double torque = cfg_.report_motor_torque ? seen[2] : seen[1];
    s.motor_torque = clampv(cfg_.torque_sensor_gain * torque + cfg_.torque_sensor_bias, -100000, 100000);
    s.status_word = status_word_;
    const uint8_t ctr = fault_ == Fault::StaleCounter ? ctr_status_ : ctr_status_++;
    can_frame f;
    if (proto::encode(s, ctr, f) == proto::EncodeResult::Ok) {
      const uint32_t k = fault_frames_++;
      switch (fault_) {
        case Fault::BadCrc: f.data[0] = static_cast<uint8_t>(f.data[0] ^ 0x5A); break;
        case Fault::WrongDlc: f.len = 7; break;
        case Fault::OutOfRange:  // raw speed 32767 (65.5 rad/s) > 30000, resealed: only the range check sees it
          proto::detail::put_intel(f.data, 12, 16, 32767u);
          proto::detail::seal(f, proto::TopDriveStatus::kId, ctr);
          break;
        case Fault::ReservedBits:  // bit 46 (between MotorTorque and StatusWord), resealed
          f.data[5] = static_cast<uint8_t>(f.data[5] | 0x40u);
          proto::detail::seal(f, proto::TopDriveStatus::kId, ctr);
          break;
        default: break;
      }
      bool send = true;
      if (fault_ == Fault::Loss) {
        fault_rng_ ^= fault_rng_ << 13;
        fault_rng_ ^= fault_rng_ >> 7;
        fault_rng_ ^= fault_rng_ << 17;
        send = static_cast<double>(fault_rng_ >> 11) * 0x1.0p-53 >= fault_event_.fault_rate;
      } else if (fault_ == Fault::BurstLoss) {
        send = static_cast<int>(k % 20) >= fault_event_.fault_burst;
      }
      if (!send) {
        ++dropped_;
      } else if (fault_ == Fault::Delay) {
        if (delayed_n_ < kMaxDelayed)
          delayed_[static_cast<std::size_t>(delayed_n_++)] = {now + fault_event_.fault_delay, f};
        else
          ++dropped_;
      } else if (fault_ == Fault::Reorder && (held_valid_ || k % 10 == 0)) {
        if (!held_valid_) {  // one frame in ten is held back and sent after the next one
          held_ = f;
          held_valid_ = true;
        } else {
          out[n++] = f;
          out[n++] = held_;
          held_valid_ = false;
        }
      } else {
        out[n++] = f;
        if (fault_ == Fault::Duplicate) out[n++] = f;
      }
    }
  }
  proto::SimTruth t;
  t.bit_speed = clampv(o.bit_speed, -60, 60);
  t.surface_torque = clampv(o.surface_torque, -100000, 100000);
  if (n < kMaxStatusFrames && proto::encode(t, ctr_truth_++, out[n]) == proto::EncodeResult::Ok) ++n;
  return n;
}

can_frame Rig::heartbeat_frame() {
  proto::PlantHeartbeat h;
  h.state = sim_failed_ ? proto::NodeState::Error : proto::NodeState::Run;
  h.uptime = std::floor(sim_->time());
  can_frame f{};
  proto::encode(h, ctr_hb_++, f);
  return f;
}

bool Rig::driller_frame(can_frame& out) {
  driller_dirty_ = false;
  if (!cfg_.driller_panel || fault_ == Fault::MuteDriller) return false;
  proto::DrillerCommand d;
  d.enable = enable_;
  d.mode_request = enable_ ? proto::ControllerMode::Active : proto::ControllerMode::Standby;
  d.controller_request = static_cast<proto::ControllerKind>(controller_);
  d.target_bit_speed = clampv(target_, 0, 50);
  d.bit_depth = clampv(bit_depth_, 0, 16000);
  return proto::encode(d, ctr_drill_++, out) == proto::EncodeResult::Ok;
}

}  // namespace stickslip::rig
