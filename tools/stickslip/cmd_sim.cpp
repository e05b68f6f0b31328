// `stickslip sim`: an open-loop run of the full-order plant, all outputs every output step.
#include <cstdio>
#include <fstream>
#include <span>

#include "command.hpp"
#include "plot.hpp"
#include "profile.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/metrics.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::cli {
namespace {

struct SimArgs {
  std::string config, profile, csv, json, plot, start = "rest";
  double duration = 60;
  bool states = false;
};

std::string csv_header(const plant::Layout& L, bool states) {
  std::string out = "t,setpoint,command,top_drive_speed,motor_torque,surface_torque,bit_speed,"
                    "bit_torque";
  if (states) {
    for (int i = 0; i < L.n; ++i) out += ",w" + std::to_string(i + 1);
    for (int i = 0; i < L.n; ++i) out += ",phi" + std::to_string(i + 1);
  }
  return out + '\n';
}

// One CSV row: time, setpoint and outputs, then (with --states) every element's speed and twist.
void append_row(std::string& out, const plant::Simulator& sim, double sp, bool states) {
  char buf[64];
  const auto& o = sim.outputs();
  std::snprintf(buf, sizeof buf, "%.4f", sim.time());
  out += buf;
  for (double v : {sp, sim.command(), o.top_drive_speed, o.motor_torque, o.surface_torque,
                   o.bit_speed, o.bit_torque}) {
    std::snprintf(buf, sizeof buf, ",%.8g", v);
    out += buf;
  }
  if (states) {
    const plant::Layout L = sim.layout();
    for (int i = 0; i < L.n; ++i) {
      std::snprintf(buf, sizeof buf, ",%.8g", sim.state()[L.w(i)]);
      out += buf;
    }
    for (int i = 0; i < L.n; ++i) {
      std::snprintf(buf, sizeof buf, ",%.8g", sim.state()[L.phi(i)]);
      out += buf;
    }
  }
  out += '\n';
}

// Runs the profile for the duration; the bit speed every output step, the CSV text in csv.
std::vector<double> simulate(const SimArgs& a, plant::Simulator& sim, const SpeedProfile& prof,
                             double dt, std::string& csv) {
  const double w0 = prof.at(0);
  if (a.start == "steady")
    sim.reset_steady(w0);
  else  // string at rest, top drive already turning at the first speed (a constant speed)
    sim.reset(std::vector<double>(sim.size(), 0.0), w0);
  csv = csv_header(sim.layout(), a.states);
  const long steps = std::lround(a.duration / dt);
  std::vector<double> bit;
  bit.reserve(steps + 1);
  append_row(csv, sim, w0, a.states);
  bit.push_back(sim.outputs().bit_speed);
  for (long k = 0; k < steps; ++k) {
    const double sp = prof.at(sim.time());
    if (sim.step(dt, sp) != plant::SimStatus::Ok)
      throw std::runtime_error("simulation failed at t = " + std::to_string(sim.time()) +
                               " s (CVODE); try tighter [simulation] tolerances");
    append_row(csv, sim, sp, a.states);
    bit.push_back(sim.outputs().bit_speed);
  }
  return bit;
}

// Summary over the last 20 s (or the whole run if shorter): printed, and as JSON with --json.
void summarize(const SimArgs& a, int states, const std::vector<double>& bit, double dt) {
  const size_t win = std::min(bit.size(), static_cast<size_t>(std::lround(20.0 / dt)));
  std::span<const double> last(bit.data() + bit.size() - win, win);
  const double ssi = plant::stick_slip_index(last);
  const double period = plant::oscillation_period(last, dt);
  const auto [lo, hi] = std::minmax_element(last.begin(), last.end());
  std::printf("%-28s %s\n", "config", a.config.c_str());
  std::printf("%-28s %d\n", "states", states);
  std::printf("%-28s %s\n", "top-drive speed profile", a.profile.c_str());
  std::printf("%-28s %.1f s\n", "duration", a.duration);
  std::printf("%-28s %.3f (>= 0.9 stick-slip, <= 0.05 steady)\n", "SSI, last 20 s", ssi);
  std::printf("%-28s %.2f s\n", "oscillation period", period);
  std::printf("%-28s %.3f .. %.3f rad/s\n", "bit speed range, last 20 s", *lo, *hi);
  if (a.json.empty()) return;
  JsonWriter j;
  j.begin_object()
      .field("config", a.config)
      .field("states", states)
      .field("profile", a.profile)
      .field("duration_s", a.duration)
      .field("ssi_last_20s", ssi)
      .field("period_s", period)
      .field("bit_speed_min", *lo)
      .field("bit_speed_max", *hi)
      .end_object();
  write_file_atomic(a.json, j.str() + "\n");
}

void run(const SimArgs& a) {
  const ConfigDoc doc = ConfigDoc::load(a.config);
  const plant::Model model = plant::load_model(doc.root());
  const plant::SimOptions opts = plant::load_sim_options(doc.root());
  const SpeedProfile prof = parse_speed_profile(a.profile);
  if (!(a.duration > 0)) throw InputError("--duration", "must be > 0");

  plant::Simulator sim(model, opts);
  std::string csv;
  const std::vector<double> bit = simulate(a, sim, prof, opts.output_step, csv);
  if (!a.csv.empty()) write_file_atomic(a.csv, csv);
  summarize(a, sim.size(), bit, opts.output_step);
  if (!a.plot.empty()) {
    if (a.csv.empty()) throw InputError("--plot", "needs --csv (the plot is drawn from it)");
    run_plot_script("plot_timeseries.py",
                    shell_quote(a.csv) + " " + shell_quote(a.plot) + " --title " +
                        shell_quote(model.name + ", top drive " + a.profile + " rad/s") +
                        " --panel bit_speed,top_drive_speed:rad/s --panel surface_torque:N\\ m");
  }
}

void setup(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  auto* sub = app.add_subcommand("sim", "open-loop run of the full-order plant");
  add_config(*sub, a->config);
  sub->add_option("--top-drive-speed", a->profile,
                  "speed profile: \"7\" or \"0:5,20:7\" (time:rad/s, steps at the slew limit)")
      ->required();
  sub->add_option("--duration", a->duration, "simulated time [s]")->capture_default_str();
  sub->add_option("--csv", a->csv, "write all outputs every output step to this CSV");
  sub->add_option("--json", a->json, "write the summary figures as JSON");
  sub->add_option("--plot", a->plot, "draw bit and top-drive speed and torque to this PNG");
  sub->add_option("--start", a->start, "initial state: rest (string at rest) or steady")
      ->check(CLI::IsMember({"rest", "steady"}))
      ->capture_default_str();
  sub->add_flag("--states", a->states, "add every element's speed and twist to the CSV");
  sub->footer(
      "Examples:\n"
      "  build/tools/stickslip sim config/thesis-1200m.toml --top-drive-speed 7 --duration 60 --csv out.csv\n"
      "  build/tools/stickslip sim config/thesis-1200m.toml --top-drive-speed 0:5,30:10 --duration 80 \\\n"
      "      --csv run.csv --plot run.png --json run.json");
  sub->callback([a] { run(*a); });
}
STICKSLIP_COMMAND(setup);

}  // namespace
}  // namespace stickslip::cli
