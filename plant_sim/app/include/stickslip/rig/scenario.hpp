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
//   [drilling]                 # the bit drills on (optional)
//   from = 20.0                # s: drilling starts
//   rop = 30.0                 # m/h of rig time
//   time_compression = 60      # rig seconds per simulated second (30 m/h x 60: 0.5 m/s)
//   depth = 1204.0             # m at `from` (default: the well's own bit depth)
//   connection_every = 30.0    # m: a connection at every multiple of it (0: none). The driller
//                              #   disables the law and stops the top drive; the depth holds
//   connection_time = 20.0     # s: then the top drive turns again at the driller's speed
//   restart_after = 5.0        # s: and the law, if it was enabled, is enabled again
// Keys are validated (unknown keys and bad values are refused, naming the key).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace stickslip {
class ConfigTable;
}
namespace stickslip::plant {
struct ModelError;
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

// Drilling on at a rate of penetration: the depth rises continuously, holding at connections.
struct Drilling {
  double from = 0, rop = 0, time_compression = 1;  // s, m/h (0: no drilling), -
  double depth = 0;                                // m at `from`; 0: the well's own
  double connection_every = 0, connection_time = 20, restart_after = 5;  // m, s, s
  bool on() const { return rop > 0; }
  double rate() const { return rop / 3600.0 * time_compression; }  // m per simulated second
};

struct Scenario {
  std::string name = "idle";
  double duration = 10;
  bool start_rest = false;
  double start_speed = 0;
  std::optional<double> sensor_delay, actuation_delay;  // [s]; unset: the rig config's
  std::vector<Event> events;
  Drilling drilling;
};

// The bit depth at time t of a drilling scenario that starts at depth d0 (connections hold it
// for connection_time each).
double drilling_depth(const Drilling& d, double d0, double t);
// The connections' start times within `duration`, for a start at depth d0.
std::vector<double> connection_times(const Drilling& d, double d0, double duration);
// The driller's events of each connection merged into s.events (the rig does it, with d0 the
// drilling's start depth): at its start the law disabled and the top drive stopped; after
// connection_time the top drive at the speed it had; restart_after later the law enabled again
// if it was. The scenario's own events in between keep their times (the driller's panel state
// after the connection is the one from before it).
void add_connections(Scenario& s, double d0);
// What a model error (plant/model_error.hpp) cannot mean for this scenario: it moves the bit
// (bit_depth events, [drilling]: the string there would be the well's) or sets the WOB or mu
// the error scales. Throws InputError under `where`.
void check_model_error(const plant::ModelError& e, const Scenario& s, const std::string& where);

Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const ConfigTable& root);

}  // namespace stickslip::rig
