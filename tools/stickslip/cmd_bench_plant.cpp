// `stickslip bench plant`: real-time factor of the CVODE plant at 10 ms output steps, through
// stick-slip and through speed steps, with the ideal speed source and with the PI drive.
// Repeated runs; medians and spread, since one timing on a shared machine means little.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "command.hpp"
#include "machine.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  std::string config = std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml", json;
  int repeat = 5;
  double duration = 60;
};

struct Case {
  const char* name;
  bool drive;
  bool stickslip;
};

// One run: simulated seconds per wall second.
double run_once(const plant::Model& m, const plant::SimOptions& o, const Case& c, double T) {
  plant::Simulator sim(m, o);
  const double dt = 0.01;
  if (c.stickslip)
    sim.reset(std::vector<double>(sim.size(), 0.0), 7.0);  // 7 rad/s from rest: stick-slip
  else
    sim.reset_steady(10.0);
  const long n = std::lround(T / dt);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < n; ++k) {
    // steps: 10 -> 15 -> 10 -> 25 every 10 s
    double sp = 7.0;
    if (!c.stickslip) {
      const double speeds[] = {10, 15, 10, 25, 10, 15};
      sp = speeds[(k / 1000) % 6];
    }
    if (sim.step(dt, sp) != plant::SimStatus::Ok) return 0;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return T / wall;
}

double pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

void run(const Args& a) {
  const ConfigDoc doc = ConfigDoc::load(a.config);
  const plant::Model ideal = [&] {
    plant::Model m = plant::load_model(doc.root());
    m.drive.kind = plant::DriveKind::Ideal;
    return m;
  }();
  plant::Model pi = ideal;
  pi.drive.kind = plant::DriveKind::PI;
  const plant::SimOptions opts = plant::load_sim_options(doc.root());
  const Case cases[] = {{"stick-slip 7 rad/s, ideal drive", false, true},
                        {"steps 10/15/25, ideal drive", false, false},
                        {"stick-slip 7 rad/s, PI drive", true, true},
                        {"steps 10/15/25, PI drive", true, false}};
  std::printf("real-time factor of %s (%d states ideal, %d with PI drive), 10 ms steps, "
              "%.0f s simulated, %d runs each, one thread\n",
              ideal.name.c_str(), ideal.states(), pi.states(), a.duration, a.repeat);
  const Machine mach = describe_machine();
  std::printf("  on %s\n", to_string(mach).c_str());
  std::printf("  %-34s %9s %9s %9s %9s\n", "case", "median", "min", "p90", "max");
  JsonWriter j;
  j.begin_object().field("config", a.config).field("repeat", a.repeat);
  j.field("cpu", mach.cpu).field("cpus", mach.cpus).field("cpu_mhz", mach.mhz);
  j.key("cases").begin_array();
  for (const Case& c : cases) {
    std::vector<double> rtf;
    for (int r = 0; r < a.repeat; ++r)
      rtf.push_back(run_once(c.drive ? pi : ideal, opts, c, a.duration));
    const double med = pct(rtf, 0.5);
    std::printf("  %-34s %8.0fx %8.0fx %8.0fx %8.0fx\n", c.name, med, pct(rtf, 0), pct(rtf, 0.9),
                pct(rtf, 1));
    j.begin_object()
        .field("case", c.name)
        .field("rtf_median", med)
        .field("rtf_min", pct(rtf, 0))
        .field("rtf_max", pct(rtf, 1))
        .key("rtf_runs")
        .value(rtf)
        .end_object();
  }
  j.end_array().end_object();
  std::printf("goal: >= 200x on one core\n");
  if (!a.json.empty()) write_file_atomic(a.json, j.str() + "\n");
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = group(app, "bench", "benchmarks (repeated runs, medians and percentiles)")
                  ->add_subcommand("plant", "real-time factor of the full-order plant");
  sub->add_option("--config", a->config, "well config")->check(CLI::ExistingFile);
  sub->add_option("--repeat", a->repeat, "runs per case")->check(CLI::Range(1, 1000));
  sub->add_option("--duration", a->duration, "simulated seconds per run")
      ->check(CLI::Range(1.0, 3600.0));
  sub->add_option("--json", a->json, "write the figures as JSON");
  sub->footer("Examples (from the repository root):\n"
              "  build/tools/stickslip bench plant\n"
              "  build/tools/stickslip bench plant --repeat 9 --json bench.json\n"
              "  build/tools/stickslip bench plant --config config/field-1200m.toml --duration 30");
  sub->callback([a] { run(*a); });
}
STICKSLIP_COMMAND(setup);

}  // namespace
}  // namespace stickslip::cli
