// `stickslip eval` (evaluation.hpp): the runs and their table, CSV and JSON summaries.
#include "stickslip/eval/evaluation.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/eval/guarded.hpp"
#include "stickslip/eval/trace_io.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/delay_line.hpp"

namespace stickslip::eval {

namespace {

// The plant, the controllers' settings and internal models, and the controllers to run.
// Not copyable: the internal models point into the artifact.
struct Bench {
  explicit Bench(const EvalOptions& o);
  Bench(const Bench&) = delete;
  plant::Model pm;
  plant::SimOptions so;
  control::ControllerSettings cs;
  std::optional<model::Artifact> art;
  control::InternalModels im;
  std::vector<std::string> names;
  WellTargets targets;  // the scenarios' targets and times, from the well
};

// Without an artifact the MPCs have no internal model: they are skipped, with a note.
std::vector<std::string> without_mpcs(const std::vector<std::string>& names) {
  std::vector<std::string> kept;
  for (auto& n : names)
    if (n.find("mpc") == std::string::npos) kept.push_back(n);
    else std::fprintf(stderr, "eval: %s skipped: no --artifact\n", n.c_str());
  return kept;
}

Bench::Bench(const EvalOptions& o) {
  const ConfigDoc doc = ConfigDoc::load(o.config);
  const plant::CheckedWell well = plant::load_checked_well(doc.root());
  pm = well.model;
  so = plant::load_sim_options(doc.root());
  cs = control::load_well_settings(o.controllers, well.figures).settings;
  targets = well_targets(well, so);
  plant::check_delay("--sensor-delay", o.sensor_delay);
  plant::check_delay("--actuation-delay", o.actuation_delay);
  if (!(o.solve_time >= 0 && o.solve_time <= 60))
    throw InputError("--solve-time", "must be in [0, 60] s, got " + std::to_string(o.solve_time));
  if (o.solve_time > 0) cs.nmpc.max_time = cs.linear_mpc.max_time = o.solve_time;
  if (o.compensate && (o.sensor_delay > 0 || o.actuation_delay > 0))
    cs.delay = o.sensor_delay + o.actuation_delay;
  if (!o.artifact.empty()) {
    std::filesystem::path p = o.artifact;
    if (std::filesystem::is_directory(p)) p /= model::kArtifactFileName;
    art = model::load_artifact(p, model::config_hash(pm));
    im.nonlinear = &art->nonlinear;
    im.linear = &art->linear;
  }
  if (o.guarded && (o.guard_baseline.find("mpc") != std::string::npos || o.guard_baseline == "nmpc"))
    throw InputError("--guard-baseline", "'" + o.guard_baseline + "' is an optimizer: the guard falls back to a baseline");
  names = o.only.empty() ? control::controller_names() : o.only;
  if (!art) names = without_mpcs(names);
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

// The runs' table on stdout, summary CSV and JSON, and the traces.
class Summary {
 public:
  Summary(const EvalOptions& o, const std::string& plant_name, const std::string& timing)
      : out_(o.out) {
    if (!out_.empty()) std::filesystem::create_directories(out_ / "traces");
    js_.begin_object().field("config", o.config).field("controllers_config", o.controllers);
    js_.field("artifact", o.artifact).field("plant", plant_name).field("timing", timing);
    js_.field("sensor_delay_s", o.sensor_delay).field("actuation_delay_s", o.actuation_delay);
    std::printf("timing: %s\n", timing.c_str());
    js_.key("runs").begin_array();
    std::printf("%-22s %5s %-11s %8s %7s %6s %7s %5s %5s %6s %7s %8s\n", "scenario", "slew",
                "controller", "settle_s", "sse_%", "SSI", "over_%", "viol", "guard", "flag%",
                "est_rms", "p99_ms");
    csv_ << "set,scenario,slew,controller,settle_s,sse_percent,ssi,overshoot_percent,violations,"
            "guard_trips,flagged_fraction,est_rms,step_p50_ms,step_p99_ms,step_max_ms,max_torque\n";
  }

  void add(const ScenarioJob& job, const std::string& name, const RunResult& r) {
    const double ticks = static_cast<double>(std::max<size_t>(1, r.step_seconds.size()));
    const double flag_frac = 100.0 * static_cast<double>(r.kpi.flagged) / ticks;
    if (job.set == "phases") phase_settle_[name].push_back(r.kpi.failed ? -1.0 : r.kpi.settle);
    print_row(job, name, r.kpi, flag_frac);
    csv_row(job, name, r.kpi, flag_frac);
    json_run(job, name, r.kpi, flag_frac);
    if (!out_.empty()) {
      char fn[256];
      std::snprintf(fn, sizeof fn, "%s_s%g_%s.csv", slug(job.spec.name).c_str(), job.spec.slew,
                    name.c_str());
      write_trace_csv(out_ / "traces" / fn, r.trace);
    }
  }

  // The phases set: each controller's settle time over the switch-on times.
  void phases(const std::vector<std::string>& names, const WellTargets& t);

  void write(const std::string& json_path) {
    js_.end_object();
    if (!json_path.empty()) write_file_atomic(json_path, js_.str() + "\n");
    if (!out_.empty()) {
      write_file_atomic(out_ / "summary.csv", csv_.str());
      write_file_atomic(out_ / "summary.json", js_.str() + "\n");
    }
  }

 private:
  void print_row(const ScenarioJob& job, const std::string& name, const Kpis& k, double flag_frac);
  void csv_row(const ScenarioJob& job, const std::string& name, const Kpis& k, double flag_frac);
  void json_run(const ScenarioJob& job, const std::string& name, const Kpis& k, double flag_frac);
  void phase_row(const std::string& name, const std::vector<double>& v);

  std::filesystem::path out_;
  JsonWriter js_;
  std::ostringstream csv_;
  std::map<std::string, std::vector<double>> phase_settle_;
};

void Summary::print_row(const ScenarioJob& job, const std::string& name, const Kpis& k, double flag_frac) {
  char over[16];
  if (k.overshoot_percent < 0)
    std::snprintf(over, sizeof over, "-");
  else
    std::snprintf(over, sizeof over, "%.1f", k.overshoot_percent);
  std::printf("%-22s %5.1f %-11s %8s %7.2f %6.3f %7s %5ld %5ld %6.1f %7.3f %8.3f%s\n",
              job.spec.name.c_str(), job.spec.slew, name.c_str(), format_settle(k.settle).c_str(),
              k.sse_percent, k.ssi, over, k.violations, k.guard_trips, flag_frac, k.est_rms,
              1e3 * k.step_p99, k.failed ? "  PLANT FAILED" : "");
  std::fflush(stdout);
}

void Summary::csv_row(const ScenarioJob& job, const std::string& name, const Kpis& k, double flag_frac) {
  char line[512];
  std::snprintf(line, sizeof line, "%s,%s,%g,%s,%.4f,%.4f,%.4f,%.3f,%ld,%ld,%.3f,%.4f,%.4f,%.4f,%.4f,%.1f\n",
                job.set.c_str(), job.spec.name.c_str(), job.spec.slew, name.c_str(), k.settle,
                k.sse_percent, k.ssi, k.overshoot_percent, k.violations, k.guard_trips, flag_frac, k.est_rms,
                1e3 * k.step_p50, 1e3 * k.step_p99, 1e3 * k.step_max, k.max_torque);
  csv_ << line;
}

void Summary::json_run(const ScenarioJob& job, const std::string& name, const Kpis& k, double flag_frac) {
  js_.begin_object()
      .field("set", job.set)
      .field("scenario", job.spec.name)
      .field("slew", job.spec.slew)
      .field("controller", name);
  write_kpi_fields(js_, k);
  js_.field("flagged_fraction_percent", flag_frac)
      .field("est_rms", k.est_rms)
      .field("step_p50_s", k.step_p50)
      .field("step_p99_s", k.step_p99)
      .field("step_max_s", k.step_max)
      .field("max_torque", k.max_torque)
      .field("plant_failed", k.failed)
      .end_object();
}

void Summary::phases(const std::vector<std::string>& names, const WellTargets& t) {
  js_.end_array();
  if (phase_settle_.empty()) return;
  std::printf("\ncure at 10 rad/s^2 over %d switch-on times (%.2f to %.2f s): settle time\n",
              kPhases, t.t_on, t.t_on + t.phase_step * (kPhases - 1));
  std::printf("%-11s %7s %7s %7s %6s\n", "controller", "mean_s", "min_s", "max_s", "never");
  js_.key("phases").begin_array();
  for (const auto& name : names) phase_row(name, phase_settle_[name]);
  js_.end_array();
}

void Summary::phase_row(const std::string& name, const std::vector<double>& v) {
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
  js_.begin_object().field("controller", name).field("mean_settle_s", mean);
  js_.field("min_settle_s", n ? lo : -1.0).field("max_settle_s", n ? hi : -1.0);
  js_.field("never", never).field("runs", static_cast<long>(v.size())).end_object();
}

}  // namespace

std::string timing_mode(const EvalOptions& o, double compensated) {
  char s[160];
  const double ms = 1e3;
  if (o.sensor_delay + o.actuation_delay <= 0)
    std::snprintf(s, sizeof s, "in-process, no delay");
  else
    std::snprintf(s, sizeof s, "in-process, delay %g ms (sensor %g + actuation %g)",
                  ms * (o.sensor_delay + o.actuation_delay), ms * o.sensor_delay,
                  ms * o.actuation_delay);
  std::string r = s;
  if (compensated > 0) {
    std::snprintf(s, sizeof s, ", MPCs compensate %g ms", ms * compensated);
    r += s;
  } else if (o.sensor_delay + o.actuation_delay > 0) {
    r += ", no compensation";
  }
  if (o.solve_time > 0) {
    std::snprintf(s, sizeof s, ", MPC solve budget %g ms", ms * o.solve_time);
    r += s;
  }
  return r;
}

void evaluate(const EvalOptions& o) {
  const Bench b(o);
  SetOptions sets = o.scenarios;
  sets.targets = b.targets;
  std::vector<ScenarioJob> jobs = scenario_jobs(sets);
  std::printf("scenarios from the well: %s\n", b.targets.rule.c_str());
  for (auto& job : jobs) {
    job.spec.sensor_delay = o.sensor_delay;
    job.spec.actuation_delay = o.actuation_delay;
  }
  Summary summary(o, b.pm.name, timing_mode(o, b.cs.delay));
  for (const auto& job : jobs)
    for (const auto& name : b.names) {
      auto factory = [&](const control::Limits& lim) -> std::unique_ptr<control::Controller> {
        auto c = control::make_controller(name, b.cs, b.pm, b.im, lim);
        if (!o.guarded || name.find("mpc") == std::string::npos) return c;
        return std::make_unique<Guarded>(std::move(c), control::make_controller(o.guard_baseline, b.cs, b.pm, b.im, lim));
      };
      summary.add(job, name, run_scenario(b.pm, b.so, job.spec, factory, b.cs.omega_max));
    }
  summary.phases(b.names, b.targets);
  summary.write(o.json);
}

}  // namespace stickslip::eval
