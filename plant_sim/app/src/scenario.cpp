#include "stickslip/rig/scenario.hpp"

#include <algorithm>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/delay_line.hpp"
#include "stickslip/proto/controller_names.hpp"

namespace stickslip::rig {

const char* to_string(Fault f) noexcept {
  switch (f) {
    case Fault::None: return "none";
    case Fault::MuteStatus: return "mute_status";
    case Fault::BadCrc: return "bad_crc";
    case Fault::StaleCounter: return "stale_counter";
    case Fault::IgnoreSetpoints: return "ignore_setpoints";
    case Fault::MuteDriller: return "mute_driller";
    case Fault::Loss: return "loss";
    case Fault::BurstLoss: return "burst_loss";
    case Fault::Delay: return "delay";
    case Fault::Duplicate: return "duplicate";
    case Fault::Reorder: return "reorder";
    case Fault::WrongDlc: return "wrong_dlc";
    case Fault::OutOfRange: return "out_of_range";
    case Fault::ReservedBits: return "reserved_bits";
  }
  return "?";
}

Scenario parse_scenario(const ConfigTable& root) {
  Scenario s;
  s.name = root.string_or("name", "scenario");
  root.string_or("description", "");
  s.duration = root.number_in("duration", 1e-3, 1e6);
  s.start_rest = root.choice("start", {"steady", "rest"}, "steady") == "rest";
  s.start_speed = root.number_in_or("start_speed", 0.0, 50.0, 0.0);
  if (root.has("sensor_delay")) s.sensor_delay = root.number_in("sensor_delay", 0.0, plant::kMaxLoopDelay);
  if (root.has("actuation_delay"))
    s.actuation_delay = root.number_in("actuation_delay", 0.0, plant::kMaxLoopDelay);
  double last_t = 0;
  for (const ConfigTable& e : root.tables("event")) {
    Event ev;
    ev.t = e.number_in("t", 0.0, 1e6);
    if (ev.t < last_t) e.fail("t", "events must be in time order (previous at " +
                                       std::to_string(last_t) + " s)");
    last_t = ev.t;
    if (e.has("enable")) ev.enable = e.boolean_or("enable", false);
    if (e.has("controller")) {
      const std::string c = e.choice("controller", proto::controller_names(), "nmpc");
      ev.controller = proto::controller_kind(c);
    }
    if (e.has("target")) ev.target = e.number_in("target", 0.0, 50.0);
    if (e.has("top_drive")) ev.top_drive = e.number_in("top_drive", 0.0, 50.0);
    if (e.has("weight_on_bit")) ev.weight_on_bit = e.number_in("weight_on_bit", 0.0, 1e7);
    if (e.has("mu")) ev.mu = e.number_in("mu", 0.0, 5.0);
    if (e.has("bit_depth")) ev.bit_depth = e.number_in("bit_depth", 1.0, 16000.0);
    if (e.has("fault")) {
      static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (int f = 1; f <= static_cast<int>(Fault::ReservedBits); ++f)
          n.emplace_back(to_string(static_cast<Fault>(f)));
        return n;
      }();
      const std::string f = e.choice("fault", names, "mute_status");
      ev.fault = static_cast<Fault>(1 + (std::find(names.begin(), names.end(), f) - names.begin()));
      ev.fault_duration = e.number_in("fault_duration", 0.0, 1e6);
      ev.fault_rate = e.number_in_or("fault_rate", 0.0, 1.0, ev.fault_rate);
      ev.fault_delay = e.number_in_or("fault_delay", 0.0, 10.0, ev.fault_delay);
      ev.fault_burst = static_cast<int>(e.integer_in_or("fault_burst", 1, 19, ev.fault_burst));
    }
    e.reject_unknown();
    s.events.push_back(ev);
  }
  root.reject_unknown();
  return s;
}

Scenario load_scenario(const std::filesystem::path& file) {
  const ConfigDoc doc = ConfigDoc::load(file);
  return parse_scenario(doc.root());
}

}  // namespace stickslip::rig
