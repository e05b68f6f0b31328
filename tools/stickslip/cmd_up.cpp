// `stickslip up WELL`: from a well file to a running rig in one command. Commissions the well if
// its artifact is missing or stale, then runs plant_sim (the full plant, in real time) and
// stickslipd (the well's controller, its settings derived for the well) on vcan0, the string in
// stick-slip at the well's cure target until the well's switch-on, and shows their status live:
// mode, controller, bit speed, misses. It is up when stickslipd is ACTIVE on the well's default
// law and the bit has been cured within the well's goal; it runs until --duration or Ctrl-C,
// then stops both daemons so their logs are complete (tools/vcan/uml-run's stop file: nothing is
// left running, the guest's vcan0 goes with it).
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>

#include "command.hpp"
#include "machine.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/well_inputs.hpp"
#include "stickslip/eval/well_targets.hpp"
#include "stickslip/hil/process.hpp"
#include "stickslip/hil/rig_processes.hpp"
#include "stickslip/hil/rig_well.hpp"
#include "stickslip/hil/vcan.hpp"
#include "stickslip/hil/well_goal.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/well_figures.hpp"
#include "stickslip/proto/controller_names.hpp"

namespace stickslip::cli {
namespace {

namespace fs = std::filesystem;

struct Args {
  std::string well, artifact, out, bin_dir;
  std::string daemon_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/stickslipd.toml";
  std::string plant_config = std::string(STICKSLIP_SOURCE_DIR) + "/config/plant_sim.toml";
  double duration = 0;  // after the switch-on [s]; 0: until Ctrl-C
  double goal = 0;      // cure within this [s] after the switch-on; 0: from the artifact
  bool no_closed_loop = false;
};

// What the well gives the run (host side, written into the guest's command line).
struct Plan {
  double cure = 7, t_on = 10, goal = 0;
  std::string law, law_why, goal_why, target_why;
};

// A path as the user would write it: relative to the working directory when under it.
std::string shown(const fs::path& p) {
  const fs::path r = fs::relative(p);
  const std::string s = r.string();
  return r.empty() || s.rfind("..", 0) == 0 ? p.string() : s;
}

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

bool stop_asked() {
  if (g_stop) return true;
  const char* f = std::getenv("VCAN_RUN_STOP_FILE");
  return f && fs::exists(f);
}

// Commissioning when the artifact is missing or does not match the well; the artifact checked.
// A well the config reader accepts but commissioning refuses (no stable steady state to reduce
// the model at, docs/commissioning.md) has no model: the rig then runs without one (no_model),
// on the law stickslipd ships for it.
hil::RigWell ready_artifact(const Args& a) {
  hil::RigWell w{a.well, a.artifact, ""};
  if (w.artifact.empty()) w.artifact = hil::default_artifact(w.well).string();
  try {
    return hil::resolve_rig_well(w);
  } catch (const InputError& e) {
    std::printf("up: the artifact %s cannot be used (%s): commissioning the well\n", shown(w.artifact).c_str(), e.what());
  }
  std::fflush(stdout);
  std::vector<std::string> argv{fs::read_symlink("/proc/self/exe").string(), "commission", a.well, "--out", w.artifact};
  if (a.no_closed_loop) argv.push_back("--no-closed-loop");
  const pid_t pid = hil::spawn(argv, "");
  const int rc = hil::wait_for(pid, 1e9);
  if (rc == 0) return hil::resolve_rig_well(w);
  if (rc != kRefusedWellStatus)  // a mistake in the well file, or a failure: nothing to run
    throw InputError(a.well, "commissioning stopped (status " + std::to_string(rc) + "); its output above says why");
  std::printf("up: commissioning refused the well (its reason above), so there is no reduced model for the NMPC "
              "or the linear MPC: running without one (stickslipd --no-model), on the law it ships for such a well\n");
  return hil::RigWell{a.well, "", "", true};
}

// Without a commissioned model eval's targets may not exist (no stable speed up to the drive's
// top): the string is then in stick-slip at every target, and the run uses the range's top.
eval::WellTargets targets_or_top(const plant::CheckedWell& cw, const plant::SimOptions& so, bool no_model,
                                 std::string& why) {
  try {
    eval::WellTargets t = eval::well_targets(cw, so);
    why = "eval's cure target for the well";
    return t;
  } catch (const InputError& e) {
    if (!no_model) throw;
    eval::WellTargets t;
    t.cure = cw.figures.drilling_hi;
    t.t_on = std::max(10.0, std::ceil(5.0 * cw.figures.t1));
    why = std::string("the drilling range's top (") + e.what() + ")";
    return t;
  }
}

Plan make_plan(const Args& a, const hil::RigWell& w) {
  const ConfigDoc doc = ConfigDoc::load(a.well);
  const plant::CheckedWell cw = plant::load_checked_well(doc.root());
  Plan p;
  const eval::WellTargets t = targets_or_top(cw, plant::load_sim_options(doc.root()), w.no_model, p.target_why);
  p.cure = t.cure;
  p.t_on = t.t_on;
  // No model, no artifact: the goal has no closed-loop cure to scale (hil::well_goal says so).
  const hil::WellGoal g = hil::well_goal(w.no_model ? fs::path() : fs::path(w.artifact), cw.figures.t1);
  p.law = g.law;
  p.law_why = g.law_why;
  if (w.no_model) {  // what stickslipd runs with --no-model, and why (its own loader decides)
    daemon::DaemonConfig dc = daemon::load_daemon_config(a.daemon_config, w.inputs());
    daemon::apply_no_model(dc);
    p.law = proto::controller_name(dc.controller);
    p.law_why = dc.controller_from;
  }
  p.goal = g.seconds;
  p.goal_why = g.why;
  if (a.goal > 0) {
    p.goal = a.goal;
    p.goal_why = "--goal";
  }
  return p;
}

std::string scenario_text(const Plan& p, double duration) {
  char b[512];
  std::snprintf(b, sizeof b,
                "# written by `stickslip up`: stick-slip at the cure target from rest, the law on at the switch-on\n"
                "name = \"up\"\nduration = %.3f\nstart = \"rest\"\nstart_speed = %.6g\n\n"
                "[[event]]\nt = 0.0\nenable = false\ncontroller = \"%s\"\ntarget = %.6g\ntop_drive = %.6g\n\n"
                "[[event]]\nt = %.3f\nenable = true\n",
                duration, p.cure, p.law.c_str(), p.cure, p.cure, p.t_on);
  return b;
}

// The last complete line of a CSV written as it runs, split; empty if none yet.
std::vector<std::string> last_row(const fs::path& f, std::vector<std::string>& header) {
  std::ifstream in(f);
  std::string line, last;
  if (header.empty() && std::getline(in, line)) {
    std::string cell;
    for (std::istringstream s(line); std::getline(s, cell, ',');) header.push_back(cell);
  }
  in.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(std::max<std::streamoff>(0, size - 4096));
  while (std::getline(in, line))
    if (!in.eof()) last = line;  // a line cut off by the writer has no newline yet
  std::vector<std::string> row;
  std::string cell;
  for (std::istringstream s(last); std::getline(s, cell, ',');) row.push_back(cell);
  if (row.size() != header.size()) row.clear();
  return row;
}

std::string cell(const std::vector<std::string>& h, const std::vector<std::string>& r, const char* name) {
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i] == name) return r[i];
  return "";
}

// plant_sim's truth: the time of the last sample from t_on on whose bit speed is outside +-5 % of
// r (t_on if none).
double last_out_of_band(const fs::path& truth, double t_on, double r) {
  std::ifstream in(truth);
  std::string line;
  std::getline(in, line);  // t,setpoint,command,top_drive_speed,motor_torque,surface_torque,bit_speed,...
  double last = t_on;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // the writer's unfinished line
    double v[7];
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6]) != 7)
      continue;
    if (v[0] >= t_on && std::abs(v[6] - r) > 0.05 * r) last = v[0];
  }
  return last;
}

// Inside vcan: the two daemons, the live status, the verdict.
int run_rig(const Args& a, const Plan& p) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (const char* f = std::getenv("VCAN_RUN_STOP_FILE")) std::ofstream(std::string(f) + ".watched");
  fs::create_directories(a.out);
  const fs::path scenario = fs::path(a.out) / "up_scenario.toml";
  std::ofstream(scenario) << scenario_text(p, a.duration > 0 ? p.t_on + a.duration : 1e6);
  hil::RigWell w{a.well, a.artifact, ""};
  w.no_model = a.artifact.empty();
  hil::RigSetup s = hil::rig_setup(a.out, w, a.daemon_config, a.plant_config, a.bin_dir);
  hil::RigProcesses rig(s);
  if (!rig.start_daemon()) {
    std::printf("up: stickslipd exited at start-up (see %s)\n", shown(rig.daemon_log()).c_str());
    return 1;
  }
  rig.start_plant(scenario);
  std::printf("up: plant_sim and stickslipd running on vcan0 (real time); the law %s switches on at %.1f s\n",
              p.law.c_str(), p.t_on);
  std::fflush(stdout);
  std::vector<std::string> th, ph;
  double up_at = -1, last_print = -1;
  int rc = 0;
  std::string why_end = "Ctrl-C";
  for (;;) {
    if (stop_asked()) break;
    if (rig.wait_plant(0.0) != -1) { why_end = "the run's duration"; break; }
    if (const int d = rig.wait_daemon(0.0); d != -1) {
      why_end = "stickslipd exited (" + std::to_string(d) + ")";
      rc = 1;
      break;
    }
    hil::sleep_s(0.25);
    const auto tr = last_row(rig.telemetry(), th);
    const auto pr = last_row(rig.truth(), ph);
    if (tr.empty() || pr.empty()) continue;
    const double t = std::atof(cell(ph, pr, "t").c_str());
    const double bit = std::atof(cell(ph, pr, "bit_speed").c_str());
    const std::string mode = cell(th, tr, "mode"), ctl = cell(th, tr, "controller");
    // Up: ACTIVE on the well's law, and the bit (plant_sim's truth) within +-5 % of the target
    // for the last 5 s (eval's settle): the settle is the last sample outside the band after the
    // switch-on.
    if (mode == "ACTIVE" && ctl == p.law && t >= p.t_on + 5.0 && up_at < 0) {
      const double last_out = last_out_of_band(rig.truth(), p.t_on, p.cure);
      if (t - last_out >= 5.0) {
        up_at = t;
        const double settle = last_out - p.t_on;
        const bool ok = settle <= p.goal + 1e-9;
        std::printf("up: %s at %.1f s: stickslipd ACTIVE on %s, the stick-slip cured %.2f s after the "
                    "switch-on (goal %.2f s: %s)\n",
                    ok ? "UP" : "NOT UP", t, p.law.c_str(), settle, p.goal, p.goal_why.c_str());
        if (!ok) rc = 1;
      }
    }
    if (t - last_print >= 1.0) {
      last_print = t;
      std::printf("up: t %7.1f s  %-8s %-10s bit %6.2f rad/s  target %s  top drive %s rad/s  misses %s\n", t,
                  mode.c_str(), ctl.c_str(), bit, cell(th, tr, "target").c_str(),
                  cell(th, tr, "top_drive_speed").c_str(), cell(th, tr, "misses").c_str());
    }
    std::fflush(stdout);
  }
  const int drc = rig.stop_daemon(3.0);
  rig.stop_plant(3.0);
  std::printf("up: stopped (%s); stickslipd exit %d; telemetry %s, truth %s\n", why_end.c_str(), drc,
              shown(rig.telemetry()).c_str(), shown(rig.truth()).c_str());
  if (up_at < 0) {
    std::printf("up: never up: not ACTIVE on %s with the bit cured for 5 s\n", p.law.c_str());
    rc = 1;
  }
  return rc;
}

int run(Args a) {
  if (a.out.empty()) a.out = "out/up/" + fs::path(a.well).stem().string();
  a.well = fs::absolute(a.well).string();
  a.out = fs::absolute(a.out).string();
  if (!hil::inside_vcan()) {
    const hil::RigWell w = ready_artifact(a);
    a.artifact = w.no_model ? "" : fs::absolute(w.artifact).string();
    const Plan p = make_plan(a, w);
    std::printf("up: well %s, %s\nup: law %s (%s)\nup: cure target %.3g rad/s (%s), switch-on at %.1f s\n",
                shown(a.well).c_str(), w.no_model ? "no model" : ("artifact " + shown(a.artifact)).c_str(),
                p.law.c_str(), p.law_why.c_str(), p.cure, p.target_why.c_str(), p.t_on);
    std::fflush(stdout);
    // The guest gets the plan on its command line (reexec_in_vcan passes this argv on).
    setenv("STICKSLIP_UP_PLAN", (std::to_string(p.cure) + " " + std::to_string(p.t_on) + " " +
                                 std::to_string(p.goal) + " " + p.law + " " + p.goal_why).c_str(), 1);
    setenv("STICKSLIP_UP_ARTIFACT", a.artifact.c_str(), 1);
    const double timeout = a.duration > 0 ? p.t_on + a.duration + 120 : 1e8;
    return hil::reexec_in_vcan(timeout, describe_host());
  }
  Plan p;
  std::istringstream plan(std::getenv("STICKSLIP_UP_PLAN") ? std::getenv("STICKSLIP_UP_PLAN") : "");
  plan >> p.cure >> p.t_on >> p.goal >> p.law;
  std::getline(plan >> std::ws, p.goal_why);
  if (p.law.empty()) throw InputError("up", "run inside vcan without its plan (STICKSLIP_UP_PLAN)");
  a.artifact = std::getenv("STICKSLIP_UP_ARTIFACT") ? std::getenv("STICKSLIP_UP_ARTIFACT") : a.artifact;
  return run_rig(a, p);
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("up", "from a well file to a running rig: commission if needed, then plant_sim and stickslipd on vcan with live status");
  sub->add_option("WELL", a->well, "the well file (TOML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--artifact", a->artifact, "its commissioning directory (default out/commission/NAME; made if missing or stale)");
  sub->add_option("--out", a->out, "run directory: telemetry, truth, logs (default out/up/NAME)");
  sub->add_option("--duration", a->duration, "stop this long after the switch-on [s] (default: run until Ctrl-C)");
  sub->add_option("--goal", a->goal, "the cure must settle within this after the switch-on [s] (default: the well's goal, max(2 T1, 1.5 x commissioning's in-process cure))");
  sub->add_flag("--no-closed-loop", a->no_closed_loop, "commission the model only if commissioning is needed (seconds instead of minutes)");
  sub->add_option("--daemon-config", a->daemon_config, "stickslipd's rig and daemon settings")->check(CLI::ExistingFile);
  sub->add_option("--plant-config", a->plant_config, "plant_sim's rig settings")->check(CLI::ExistingFile);
  sub->add_option("--bin-dir", a->bin_dir, "where stickslipd and plant_sim are (default: beside this program's build)");
  sub->footer(
      "Exit status 0 once up (ACTIVE on the well's law, the stick-slip cured within the goal) and\n"
      "stopped cleanly; 1 if it never came up, the cure missed its goal or a daemon failed.\n"
      "A well commissioning refuses (no stable steady state below the drive's top speed) runs\n"
      "without a model: stickslipd --no-model, the guard's baseline law, at the range's top.\n"
      "Examples (from the repository root):\n"
      "  build/tools/stickslip up config/thesis-1200m.toml                 # Ctrl-C to stop\n"
      "  build/tools/stickslip up my-well.toml --no-closed-loop --duration 30\n"
      "  build/tools/stickslip up config/deviated-3000m.toml --artifact out/commission/deviated-3000m --out out/up-dev");
  sub->callback([a] {
    const int rc = run(*a);
    if (rc) throw CLI::RuntimeError(rc);
  });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
