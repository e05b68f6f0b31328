#pragma once
// HIL scenario files (config/scenarios/*.toml): how a run starts and what happens when.
//
//   name = "step-7-10"
//   duration = 40.0            # s
//   start = "steady"           # "steady" (string turning at start_speed) or "rest"
//   start_speed = 7.0          # rad/s, also the drive's command until a setpoint arrives
//   sensor_delay = 0.02        # s: the rig's loop delays for this scenario, in place of
//   actuation_delay = 0.02     #    plant_sim.toml's [rig] ones (plant/delay_line.hpp)
//   [[event]]                  # any number, in time order
//   t = 0.0
//   enable = true              # driller panel: Enable (and ModeRequest ACTIVE when true);
//                              #   false hands the drive back to the driller: it runs at
//                              #   top_drive and takes no controller setpoint until enabled
//   controller = "nmpc"        # nmpc | softspeed | impedance | linear-mpc | stiff-pi
//   target = 7.0               # target bit speed [rad/s]
//   top_drive = 7.0            # the driller's own top-drive speed (what the drive runs at
//                              #   while no controller setpoint is in force)
//   weight_on_bit = 180000.0   # N (bit friction normal force)
//   mu = 0.12                  # bit friction coefficient
//   bit_depth = 1400.0         # m: the bit moves there (the simulated string cut or extended
//                              #   at the top, the survey followed) and the panel reports it
//                              #   (DrillerCommand BitDepth; 0 until set: the controller keeps
//                              #   its model)
//   fault = "mute_status"      # injected fault for `fault_duration` s, one of:
//                              #   mute_status     plant_sim stops publishing TopDriveStatus
//                              #   bad_crc         TopDriveStatus sent with a wrong CRC
//                              #   stale_counter   TopDriveStatus alive counter frozen
//                              #   ignore_setpoints setpoints not received (drive watchdog)
//                              #   mute_driller    no DrillerCommand frames
//                              #   loss            each TopDriveStatus lost with fault_rate
//                              #   burst_loss      fault_burst in a row lost, every 20 frames
//                              #   delay           TopDriveStatus sent fault_delay s late
//                              #   duplicate       every TopDriveStatus sent twice
//                              #   reorder         one TopDriveStatus in ten sent after the next
//                              #   wrong_dlc       TopDriveStatus with 7 data bytes
//                              #   out_of_range    speed beyond its DBC range, CRC valid
//                              #   reserved_bits   a bit no signal defines set, CRC valid
//   fault_duration = 1.0
//   fault_rate = 0.1           # loss: probability per frame (seeded, reproducible)
//   fault_burst = 5            # burst_loss: frames per burst
//   fault_delay = 0.05         # delay: s
// Keys are validated (unknown keys and bad values are refused, naming the key).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace stickslip {
class ConfigTable;
}

namespace stickslip::rig {

enum class Fault {
  None, MuteStatus, BadCrc, StaleCounter, IgnoreSetpoints, MuteDriller,
  Loss, BurstLoss, Delay, Duplicate, Reorder, WrongDlc, OutOfRange, ReservedBits
};
const char* to_string(Fault f) noexcept;

struct Event {
  double t = 0;
  std::optional<bool> enable;
  std::optional<int> controller;  // proto::ControllerKind value
  std::optional<double> target, top_drive, weight_on_bit, mu, bit_depth;
  Fault fault = Fault::None;
  double fault_duration = 0;
  double fault_rate = 0.1, fault_delay = 0.05;
  int fault_burst = 5;
};

struct Scenario {
  std::string name = "idle";
  double duration = 10;
  bool start_rest = false;
  double start_speed = 0;
  std::optional<double> sensor_delay, actuation_delay;  // [s]; unset: the rig config's
  std::vector<Event> events;
};

Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const ConfigTable& root);

}  // namespace stickslip::rig
