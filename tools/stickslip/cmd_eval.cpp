// `stickslip eval`: every controller on the full-order plant through the issue-4 scenarios
// (cure, steps 7->10 and 10->15 at two slew limits, the slew sweep, robustness cases, the cure
// at ten switch-on phases); prints one
// table, writes CSV traces, a JSON summary and PNG plots (tools/eval/plot_eval.py).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "command.hpp"
#include "plot.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/scenario.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  std::string config, controllers = std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml";
  std::string artifact, out, json;
  std::vector<std::string> only, sets{"main"};
  std::vector<double> slews{10, 1};
  std::vector<double> sweep{0.5, 1, 2, 3, 5, 10, 20};
  double t_end = 40;
  bool plots = true;
};

std::string fmt_time(double s) {
  char b[32];
  if (s < 0)
    std::snprintf(b, sizeof b, "never");
  else
    std::snprintf(b, sizeof b, "%.2f", s);
  return b;
}

void write_trace(const std::filesystem::path& p, const control::RunResult& r) {
  std::ostringstream o;
  o << "t,bit_speed,bit_speed_est,bit_speed_sd,setpoint,top_drive_speed,surface_torque,target\n";
  const auto& tr = r.trace;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    char b[256];
    std::snprintf(b, sizeof b, "%.3f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", tr.t[i], tr.bit[i],
                  tr.bit_est[i], tr.bit_sd[i], tr.setpoint[i], tr.top_speed[i], tr.torque[i],
                  tr.target[i]);
    o << b;
  }
  write_file_atomic(p, o.str());
}

std::string slug(std::string s) {
  std::string o;
  for (char c : s) {
    if (c == '+') o += "plus";
    else if (c == '-') o += "minus";
    else if (c == '%') o += "pct";
    else o += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  }
  return o;
}

constexpr int kPhases = 10;
constexpr double kPhaseStep = 0.18;  // s: ten switch-on times over one stick-slip period

void run(const Args& a) {
  const ConfigDoc doc = ConfigDoc::load(a.config);
  const plant::Model pm = plant::load_model(doc.root());
  const plant::SimOptions so = plant::load_sim_options(doc.root());
  const control::ControllerSettings cs = control::load_controller_settings(a.controllers);
  std::optional<model::Artifact> art;
  if (!a.artifact.empty()) {
    std::filesystem::path p = a.artifact;
    if (std::filesystem::is_directory(p)) p /= model::kArtifactFileName;
    art = model::load_artifact(p, model::config_hash(pm));
  }
  control::InternalModels im;
  if (art) {
    im.nonlinear = &art->nonlinear;
    im.linear = &art->linear;
  }
  std::vector<std::string> names = a.only.empty() ? control::controller_names() : a.only;
  if (!art) {
    std::vector<std::string> kept;
    for (auto& n : names)
      if (n.find("mpc") == std::string::npos) kept.push_back(n);
      else std::fprintf(stderr, "eval: %s skipped: no --artifact\n", n.c_str());
    names = kept;
  }

  struct Job {
    std::string set;
    control::ScenarioSpec spec;
  };
  std::vector<Job> jobs;
  auto has = [&](const char* s) {
    for (auto& x : a.sets)
      if (x == s || x == "all") return true;
    return false;
  };
  if (has("main"))
    for (double s : a.slews) {
      jobs.push_back({"main", control::cure_scenario(s)});
      jobs.push_back({"main", control::step_scenario(7, 10, s)});
      jobs.push_back({"main", control::step_scenario(10, 15, s)});
    }
  if (has("sweep"))
    for (double s : a.sweep) {
      auto sp = control::cure_scenario(s);
      sp.name = "sweep cure";
      jobs.push_back({"sweep", sp});
    }
  // The cure time depends on where in the stick-slip cycle the controller is switched on (the
  // bit stuck and winding up, or slipping): ten switch-on times over one period (1.8 s).
  if (has("phases"))
    for (int k = 0; k < kPhases; ++k) {
      auto sp = control::cure_scenario(10);
      sp.t_on = 10.0 + kPhaseStep * k;
      sp.t_end = sp.t_on + 30.0;
      char nm[48];
      std::snprintf(nm, sizeof nm, "cure on at %.2f s", sp.t_on);
      sp.name = nm;
      jobs.push_back({"phases", sp});
    }
  if (has("robust")) {
    for (double f : {0.8, 1.2}) {
      auto sp = control::cure_scenario(10);
      sp.friction_scale = f;
      sp.name = f < 1 ? "cure friction -20%" : "cure friction +20%";
      jobs.push_back({"robust", sp});
    }
    auto n = control::cure_scenario(10);
    n.noise_rel = 0.01;
    n.name = "cure torque noise 1%";
    jobs.push_back({"robust", n});
    auto w = control::step_scenario(7, 7, 10);
    w.t_step = -1;
    w.wob_step = 0.3;
    w.t_wob = 5;
    w.name = "WOB +30% at 7";
    jobs.push_back({"robust", w});
    // Switched on in stick-slip towards another speed: the NMPC's wave pause applies.
    for (double r1 : {10.0, 5.0}) jobs.push_back({"robust", control::cure_to_scenario(r1, 10)});
  }
  for (auto& j : jobs) j.spec.t_end = std::max(j.spec.t_end, a.t_end);

  std::filesystem::path out = a.out;
  if (!out.empty()) std::filesystem::create_directories(out / "traces");
  JsonWriter js;
  js.begin_object().field("config", a.config).field("controllers_config", a.controllers);
  js.field("artifact", a.artifact).field("plant", pm.name);
  js.key("runs").begin_array();
  std::printf("%-22s %5s %-11s %8s %7s %6s %7s %5s %6s %7s %8s\n", "scenario", "slew",
              "controller", "settle_s", "sse_%", "SSI", "over_%", "viol", "flag%", "est_rms",
              "p99_ms");
  std::map<std::string, std::vector<double>> phase_settle;
  std::ostringstream csv;
  csv << "set,scenario,slew,controller,settle_s,sse_percent,ssi,overshoot_percent,violations,"
         "flagged_fraction,est_rms,step_p50_ms,step_p99_ms,step_max_ms,max_torque\n";
  for (const auto& job : jobs) {
    for (const auto& name : names) {
      auto factory = [&](const control::Limits& lim) {
        return control::make_controller(name, cs, pm, im, lim);
      };
      const auto r = control::run_scenario(pm, so, job.spec, factory, cs.omega_max);
      const auto& k = r.kpi;
      if (job.set == "phases") phase_settle[name].push_back(k.failed ? -1.0 : k.settle);
      const double ticks = static_cast<double>(std::max<size_t>(1, r.step_seconds.size()));
      const double flag_frac = 100.0 * static_cast<double>(k.flagged) / ticks;
      char over[16];
      if (k.overshoot_percent < 0)
        std::snprintf(over, sizeof over, "-");
      else
        std::snprintf(over, sizeof over, "%.1f", k.overshoot_percent);
      std::printf("%-22s %5.1f %-11s %8s %7.2f %6.3f %7s %5ld %6.1f %7.3f %8.3f%s\n",
                  job.spec.name.c_str(), job.spec.slew, name.c_str(), fmt_time(k.settle).c_str(),
                  k.sse_percent, k.ssi, over, k.violations, flag_frac, k.est_rms,
                  1e3 * k.step_p99, k.failed ? "  PLANT FAILED" : "");
      std::fflush(stdout);
      char line[512];
      std::snprintf(line, sizeof line, "%s,%s,%g,%s,%.4f,%.4f,%.4f,%.3f,%ld,%.3f,%.4f,%.4f,%.4f,%.4f,%.1f\n",
                    job.set.c_str(), job.spec.name.c_str(), job.spec.slew, name.c_str(), k.settle,
                    k.sse_percent, k.ssi, k.overshoot_percent, k.violations, flag_frac, k.est_rms,
                    1e3 * k.step_p50, 1e3 * k.step_p99, 1e3 * k.step_max, k.max_torque);
      csv << line;
      js.begin_object()
          .field("set", job.set)
          .field("scenario", job.spec.name)
          .field("slew", job.spec.slew)
          .field("controller", name)
          .field("settle_s", k.settle)
          .field("sse_percent", k.sse_percent)
          .field("ssi", k.ssi)
          .field("overshoot_percent", k.overshoot_percent)
          .field("violations", k.violations)
          .field("flagged_fraction_percent", flag_frac)
          .field("est_rms", k.est_rms)
          .field("step_p50_s", k.step_p50)
          .field("step_p99_s", k.step_p99)
          .field("step_max_s", k.step_max)
          .field("max_torque", k.max_torque)
          .field("plant_failed", k.failed)
          .end_object();
      if (!out.empty()) {
        char fn[256];
        std::snprintf(fn, sizeof fn, "%s_s%g_%s.csv", slug(job.spec.name).c_str(), job.spec.slew,
                      name.c_str());
        write_trace(out / "traces" / fn, r);
      }
    }
  }
  js.end_array();
  if (!phase_settle.empty()) {
    std::printf("\ncure at 10 rad/s^2 over %d switch-on times (10.0 to %.2f s): settle time\n",
                kPhases, 10.0 + kPhaseStep * (kPhases - 1));
    std::printf("%-11s %7s %7s %7s %6s\n", "controller", "mean_s", "min_s", "max_s", "never");
    js.key("phases").begin_array();
    for (const auto& name : names) {
      const auto& v = phase_settle[name];
      double sum = 0, lo = INFINITY, hi = 0;
      long never = 0, n = 0;
      for (double x : v) {
        if (x < 0) {
          ++never;
          continue;
        }
        sum += x, ++n, lo = std::min(lo, x), hi = std::max(hi, x);
      }
      const double mean = n ? sum / static_cast<double>(n) : -1;
      if (n)
        std::printf("%-11s %7.2f %7.2f %7.2f %6ld\n", name.c_str(), mean, lo, hi, never);
      else
        std::printf("%-11s %7s %7s %7s %6ld\n", name.c_str(), "never", "-", "-", never);
      js.begin_object().field("controller", name).field("mean_settle_s", mean);
      js.field("min_settle_s", n ? lo : -1.0).field("max_settle_s", n ? hi : -1.0);
      js.field("never", never).field("runs", static_cast<long>(v.size())).end_object();
    }
    js.end_array();
  }
  js.end_object();
  if (!a.json.empty()) write_file_atomic(a.json, js.str() + "\n");
  if (!out.empty()) {
    write_file_atomic(out / "summary.csv", csv.str());
    write_file_atomic(out / "summary.json", js.str() + "\n");
    if (a.plots) run_plot_script("tools/eval/plot_eval.py", shell_quote(out.string()));
  }
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "eval", "run every controller through the issue-4 scenarios on the full-order plant");
  add_config(*sub, a->config);
  sub->add_option("--controllers", a->controllers, "controller settings (TOML)")
      ->check(CLI::ExistingFile);
  sub->add_option("--artifact", a->artifact,
                  "commissioning artifact (file or the directory of `stickslip commission --out`); "
                  "without it the MPCs are skipped");
  sub->add_option("--only", a->only, "controllers to run (stiff-pi softspeed impedance linear-mpc nmpc)");
  sub->add_option("--set", a->sets, "scenario sets: main sweep robust phases all")->default_str("main");
  sub->add_option("--slews", a->slews, "slew limits of the main set [rad/s^2]")->default_str("10 1");
  sub->add_option("--sweep", a->sweep, "slew limits of the sweep [rad/s^2]");
  sub->add_option("--t-end", a->t_end, "minimum simulated time per run [s]");
  sub->add_option("--out", a->out, "directory for traces (CSV), summary.csv/json and plots");
  sub->add_option("--json", a->json, "write the summary as JSON");
  sub->add_flag("!--no-plots", a->plots, "do not draw PNGs");
  sub->footer(
      "Examples:\n"
      "  stickslip commission config/thesis-1200m.toml --out build/thesis-artifact\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --set all "
      "--out docs/eval\n"
      "  stickslip eval config/thesis-1200m.toml --only impedance softspeed --set sweep\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --set phases\n"
      "  stickslip eval config/thesis-1200m.toml --artifact build/thesis-artifact --only nmpc "
      "--slews 10 --json nmpc.json");
  sub->callback([a] { run(*a); });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
