#pragma once
// The rig: the full-order plant behind a drive that takes speed setpoints from the bus, plus
// the driller panel of a HIL run (scenario events). Bus-agnostic (frames in, frames out) and
// clocked by simulation time, so the same object runs real time and lockstep.
//
// Drive-side setpoint watchdog (what a real drive does): a setpoint that stops arriving is held
// for `hold_time` after `setpoint_timeout` (StatusWord SETPOINT_TIMEOUT), then the drive ramps
// to `safe_speed` at `safe_ramp` (RAMP_TO_SAFE). A fresh setpoint takes over again at once.
// Until the first setpoint, and in between, the drive runs at the driller's top-drive speed
// (scenario `top_drive`).
//
// Loop delays (plant/delay_line.hpp, the same as `stickslip eval`'s): TopDriveStatus reports the
// drive's speed and torque of `sensor_delay` before (SimTruth is never delayed), and a setpoint
// takes effect, watchdog included, `actuation_delay` after it arrives.
#include <linux/can.h>

#include <cstdint>
#include <array>
#include <memory>

#include "stickslip/plant/config.hpp"
#include "stickslip/plant/delay_line.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/plant/simulator.hpp"
#include "stickslip/proto/bus_stats.hpp"
#include "stickslip/rig/scenario.hpp"

namespace stickslip::rig {

struct RigConfig {
  double rate_hz = 100;           // status publication and real-time step rate
  double control_period = 0.02;   // lockstep: simulated time per controller tick
  double setpoint_timeout = 0.06; // s without a setpoint before the drive holds
  double hold_time = 1.0;         // s of holding before the ramp to the safe speed
  double safe_speed = 0.0;        // rad/s
  double safe_ramp = 1.0;         // rad/s^2
  bool report_motor_torque = false; // TopDriveStatus.MotorTorque: surface torque (default) or raw
  bool driller_panel = true;      // send DrillerCommand frames from the scenario
  double driller_period = 0.1;    // s
  plant::LoopDelays delays;       // [rig] sensor_delay, actuation_delay [s]
  // The torque sensor as a model error has it (plant_sim --model-error): MotorTorque reports
  // gain x torque + bias.
  double torque_sensor_gain = 1, torque_sensor_bias = 0;  // [-], [N m]
};

// Loads [rig] and [driller] (validated, unknown keys refused).
RigConfig load_rig_config(const ConfigTable& root);

// plant_sim.toml: the bus, the rig and the timing mode; the well comes from `--well`.
struct PlantSimConfig {
  std::string interface_name = "vcan0";
  RigConfig rig;
  std::string mode = "realtime";  // or "lockstep"
};
// Validated, unknown keys refused; a `well` key (the file named the well until it moved to the
// command line) is refused naming what replaced it.
PlantSimConfig load_plant_sim_config(const ConfigTable& root);
// The delays a run has: the scenario's where it sets them, else the config's.
plant::LoopDelays run_delays(const RigConfig& cfg, const Scenario& sc);

struct RigSample {  // one row of truth for telemetry / KPIs
  double t, setpoint, command, top_drive_speed, motor_torque, surface_torque, bit_speed,
      bit_torque;
  uint16_t status_word;
};

class Rig {
 public:
  static constexpr int kMaxDelayed = 16;  // TopDriveStatus frames in flight under `delay`
  // well: the string at other bit depths; given, a scenario's `bit_depth` event moves the
  // simulated bit there (the string cut or extended at the top, plant::state_at_depth), else
  // the string keeps its length and only the panel reports the depth.
  Rig(const plant::Model& model, const plant::SimOptions& opts, const RigConfig& cfg,
      Scenario scenario, std::shared_ptr<const plant::WellAtDepth> well = nullptr);
  ~Rig();

  // A frame from the bus (setpoints, controller heartbeat); others are counted and ignored.
  // A setpoint is the drive's from now (rig time(), after its actuation delay): the next
  // advance() steps with it.
  void on_frame(const can_frame& f);
  // The frames on_frame() gets arrived during the last `s` of plant time (real time: the step
  // just advanced, 1/rate_hz, as plant_sim reads the bus after each step; lockstep: 0, the plant
  // waits for them). The setpoint acts from now, but the watchdog counts from the window's
  // start, the arrival to the step: the hold comes at the first step more than
  // setpoint_timeout after the setpoint arrived, as a drive that timestamps its receptions does.
  void set_receive_window(double s) { rx_window_ = s; }
  // Applies due events, runs the drive watchdog and advances the plant by dt.
  // False if the integrator failed (the rig then reports FAULT in StatusWord).
  bool advance(double dt);

  // Frames to publish now: TopDriveStatus (through the injected fault: lost, delayed,
  // duplicated, reordered, corrupted) and SimTruth. Returns the count (<= kMaxStatusFrames).
  static constexpr int kMaxStatusFrames = kMaxDelayed + 4;  // delayed, held, a pair, SimTruth
  int status_frames(can_frame out[kMaxStatusFrames]);
  can_frame heartbeat_frame();
  // DrillerCommand, if the panel is on and not muted; false otherwise.
  bool driller_frame(can_frame& out);

  double time() const;
  bool finished() const { return time() >= scenario_.duration - 1e-9; }
  const RigSample& sample() const { return sample_; }
  const plant::Model& model() const { return *model_; }  // the string simulated now
  const Scenario& scenario() const { return scenario_; }
  const plant::LoopDelays& delays() const { return delays_; }
  const RigConfig& config() const { return cfg_; }
  proto::BusStats& stats() { return stats_; }
  uint64_t setpoints_used() const { return setpoints_; }
  uint64_t status_frames_dropped() const { return dropped_; }  // by loss faults
  uint16_t status_word() const { return status_word_; }
  // The panel's state changed since the last DrillerCommand (send one now).
  bool driller_changed() const { return driller_dirty_; }

 private:
  struct Rx;
  void apply_events();
  double drive_command(double dt);
  void take_due_setpoints();
  void sense();
  void move_bit_to(double depth);
  void start_drilling();
  void drill();
  const plant::Model* model_;  // the string simulated now (the given one, or deeper_'s)
  plant::SimOptions opts_;
  std::shared_ptr<const plant::WellAtDepth> well_;
  std::unique_ptr<plant::Model> deeper_;  // the string after a bit_depth event
  RigConfig cfg_;
  Scenario scenario_;
  plant::LoopDelays delays_;
  plant::SensorDelay<3> sensed_;   // top-drive speed, surface torque, motor torque
  plant::ActuationDelay arriving_; // setpoints received, not yet in effect
  std::unique_ptr<plant::Simulator> sim_;
  std::unique_ptr<Rx> rx_;
  proto::BusStats stats_;
  std::size_t next_event_ = 0;
  // driller panel state
  bool enable_ = false;
  bool driller_drives_ = false;  // the panel disabled the law: its top_drive speed, no setpoints
  int controller_ = 0;
  double target_ = 0, top_drive_ = 0;
  double bit_depth_ = 0;  // reported to the controller; 0: not known
  double drill_d0_ = 0;   // [drilling]: the depth it starts from
  double sim_depth_ = 0;  // the bit depth of the string simulated now (drilling: moved in
                          // whole elements behind bit_depth_)
  // drive watchdog
  double setpoint_ = 0, last_sp_t_ = -1e9, cmd_ = 0;
  double rx_window_ = 0;  // set_receive_window()
  bool have_setpoint_ = false;
  uint16_t status_word_ = 0;
  // faults
  Fault fault_ = Fault::None;
  double fault_until_ = 0;
  Event fault_event_{};          // parameters of the fault in force
  uint64_t fault_rng_ = 0x9E3779B97F4A7C15ull;  // xorshift state: reproducible loss
  uint32_t fault_frames_ = 0;    // TopDriveStatus frames since the fault began
  bool held_valid_ = false;      // reorder: the frame held back
  can_frame held_{};
  struct Delayed {
    double release;
    can_frame f;
  };
  std::array<Delayed, kMaxDelayed> delayed_{};
  int delayed_n_ = 0;
  bool sim_failed_ = false;
  bool driller_dirty_ = true;
  uint8_t ctr_status_ = 0, ctr_truth_ = 0, ctr_hb_ = 0, ctr_drill_ = 0;
  uint64_t setpoints_ = 0, dropped_ = 0;
  RigSample sample_{};
};

}  // namespace stickslip::rig
