#include "stickslip/rig/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/delay_line.hpp"
#include "stickslip/plant/model_error.hpp"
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
  if (auto d = root.table("drilling")) {
    Drilling& g = s.drilling;
    g.from = d->number_in_or("from", 0.0, 1e6, g.from);
    g.rop = d->number_in("rop", 0.1, 500.0);
    g.time_compression = d->number_in_or("time_compression", 1.0, 1e4, g.time_compression);
    g.depth = d->number_in_or("depth", 1.0, 16000.0, 0.0);
    g.connection_every = d->number_in_or("connection_every", 0.0, 1000.0, g.connection_every);
    if (g.connection_every > 0 && g.connection_every < 1)
      d->fail("connection_every", "a connection every " + std::to_string(g.connection_every) +
                                      " m; give 0 (none) or at least 1 m");
    g.connection_time = d->number_in_or("connection_time", 0.5, 3600.0, g.connection_time);
    g.restart_after = d->number_in_or("restart_after", 0.0, 600.0, g.restart_after);
    d->reject_unknown();
    // The law back on before the next connection stops the drive: events stay in time order.
    if (g.connection_every > 0 && g.restart_after >= g.connection_every / g.rate())
      d->fail("restart_after", std::to_string(g.restart_after) + " s reaches the next connection (" +
                                   std::to_string(g.connection_every / g.rate()) + " s of drilling apart)");
    for (const Event& e : s.events)
      if (e.bit_depth)
        d->fail("rop", "the scenario also moves the bit by events (bit_depth at t = " + std::to_string(e.t) +
                           " s): give one or the other");
  }
  root.reject_unknown();
  return s;
}

namespace {
// The first connection's depth after d0 and its start time; connections then come every
// `period` seconds (connection_every drilled, then connection_time held).
double first_connection(const Drilling& d, double d0) {
  return (std::floor(d0 / d.connection_every + 1e-9) + 1) * d.connection_every;
}
double first_connection_time(const Drilling& d, double d0) {
  return d.from + (first_connection(d, d0) - d0) / d.rate();
}
double connection_period(const Drilling& d) { return d.connection_every / d.rate() + d.connection_time; }
}  // namespace

std::vector<double> connection_times(const Drilling& d, double d0, double duration) {
  std::vector<double> t;
  if (!d.on() || d.connection_every <= 0) return t;
  for (double tk = first_connection_time(d, d0); tk < duration; tk += connection_period(d)) t.push_back(tk);
  return t;
}

// Allocation-free: the rig calls it every step.
double drilling_depth(const Drilling& d, double d0, double t) {
  if (!d.on() || t <= d.from) return d0;
  double drilled = t - d.from;  // seconds of drilling: less the connections begun before t
  if (d.connection_every > 0) {
    const double t0 = first_connection_time(d, d0), p = connection_period(d);
    if (t >= t0) {
      const double n = std::floor((t - t0) / p);  // whole connections (with their drilling) before
      drilled -= n * d.connection_time + std::min(d.connection_time, t - (t0 + n * p));
    }
  }
  return d0 + d.rate() * drilled;
}

void check_model_error(const plant::ModelError& e, const Scenario& sc, const std::string& where) {
  if (!e.none() && sc.drilling.on())
    throw InputError(where, "scenario '" + sc.name + "' drills ([drilling]): the string at the depths it "
                            "drills to would be the well's");
  for (const Event& ev : sc.events) {
    if (!e.none() && ev.bit_depth)
      throw InputError(where, "scenario '" + sc.name + "' moves the bit (bit_depth at t = " + std::to_string(ev.t) +
                                  " s): the string there would be the well's");
    if (e.wob != 1 && ev.weight_on_bit)
      throw InputError(where, "wob: scenario '" + sc.name + "' sets weight_on_bit itself");
    if (e.bit_friction != 1 && ev.mu) throw InputError(where, "bit_mu: scenario '" + sc.name + "' sets mu itself");
  }
}

void add_connections(Scenario& s, double d0) {
  const Drilling& d = s.drilling;
  std::vector<Event> out;
  std::size_t next = 0;
  bool enabled = false;
  double top_drive = s.start_speed;
  const auto take_until = [&](double t) {  // the scenario's own events up to t, in order (a
    for (; next < s.events.size() && s.events[next].t <= t; ++next) {  // connection's come after)
      const Event& e = s.events[next];
      if (e.enable) enabled = *e.enable;
      if (e.top_drive) top_drive = *e.top_drive;
      out.push_back(e);
    }
  };
  for (double tk : connection_times(d, d0, s.duration)) {
    take_until(tk);
    const bool was_enabled = enabled;
    const double speed = top_drive;
    Event stop;  // the driller takes the drive back and stops it for the connection
    stop.t = tk;
    stop.enable = false;
    stop.top_drive = 0;
    out.push_back(stop);
    take_until(tk + d.connection_time);
    Event turn;
    turn.t = tk + d.connection_time;
    turn.top_drive = speed;
    out.push_back(turn);
    if (was_enabled) {
      take_until(turn.t + d.restart_after);
      Event on;
      on.t = turn.t + d.restart_after;
      on.enable = true;
      out.push_back(on);
    }
    enabled = was_enabled;
  }
  take_until(1e300);
  s.events = std::move(out);
}
Scenario load_scenario(const std::filesystem::path& file) {
  const ConfigDoc doc = ConfigDoc::load(file);
  return parse_scenario(doc.root());
}

}  // namespace stickslip::rig
