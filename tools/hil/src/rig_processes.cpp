#include "stickslip/hil/rig_processes.hpp"

#include "stickslip/hil/process.hpp"

namespace stickslip::hil {

RigProcesses::RigProcesses(RigSetup setup)
    : s_(std::move(setup)), daemon_(find_program("stickslipd", s_.bin_dir)),
      plant_(find_program("plant_sim", s_.bin_dir)) {
  fs::create_directories(s_.dir);
}

fs::path RigProcesses::file(const std::string& stem, const std::string& ext, int run) const {
  return s_.dir / (s_.numbered ? stem + "." + std::to_string(run) + ext : stem + ext);
}

void RigProcesses::start_candump() {
  if (!s_.restartable_candump) {
    dump_ = spawn({"candump", "-L", "-r", "8388608", "vcan0"}, bus_log().string());
    return;
  }
  // candump exits when the interface goes down ("read: Network is down"): its errors go to
  // candump.err, and it is started again (appending to bus.log) after the link is back.
  std::error_code ec;
  if (!dump_started_) fs::remove(bus_log(), ec);
  dump_started_ = true;
  const std::string cmd = "exec candump -L -r 8388608 vcan0 >>'" + bus_log().string() + "' 2>>'" +
                          (s_.dir / "candump.err").string() + "'";
  dump_ = spawn({"sh", "-c", cmd}, (s_.dir / "candump.out").string());
  sleep_s(0.3);
}

void RigProcesses::restart_candump() {
  if (dump_ > 0 && wait_for(dump_, 0.0) == -1) terminate(dump_, 1.0);
  start_candump();
}

void RigProcesses::stop_candump() { terminate(dump_, 2.0); }

std::vector<std::string> RigProcesses::daemon_argv(const fs::path& tele, const fs::path& own) const {
  std::vector<std::string> argv = s_.daemon_wrapper;
  argv.insert(argv.end(), {daemon_, "--config", s_.daemon_config, "--well", s_.well.well,
                           "--telemetry", tele.string()});
  if (s_.well.no_model) argv.push_back("--no-model");
  else argv.insert(argv.end(), {"--artifact", s_.well.artifact});
  if (!s_.well.controllers.empty()) argv.insert(argv.end(), {"--controllers", s_.well.controllers});
  if (s_.daemon_bus_log) argv.insert(argv.end(), {"--bus-log", own.string()});
  if (s_.lockstep) argv.push_back("--lockstep");
  argv.insert(argv.end(), s_.daemon_extra.begin(), s_.daemon_extra.end());
  return argv;
}

bool RigProcesses::start_daemon() {
  ++d_runs_;
  const fs::path tele = file("telemetry", ".csv", d_runs_);
  const fs::path own = file("stickslipd", ".bus.log", d_runs_);
  std::error_code ec;
  fs::remove(tele, ec);
  telemetry_.push_back(tele);
  daemon_logs_.push_back(file("stickslipd", ".log", d_runs_));
  daemon_bus_logs_.push_back(own);
  d_ = spawn(daemon_argv(tele, own), daemon_log().string());
  for (int i = 0; i < s_.start_polls && !fs::exists(tele); ++i)
    if (wait_for(d_, s_.poll_s) != -1) return false;
  return true;
}

void RigProcesses::start_plant(const fs::path& scenario, const std::vector<std::string>& extra) {
  ++p_runs_;
  truths_.push_back(file("truth", ".csv", p_runs_));
  plant_logs_.push_back(file("plant_sim", ".log", p_runs_));
  std::vector<std::string> argv{plant_, "--config", s_.plant_config, "--well", s_.well.well,
                                "--scenario", scenario.string(), "--csv", truth().string()};
  if (s_.plant_bus_log) argv.insert(argv.end(), {"--bus-log", file("plant_sim", ".bus.log", p_runs_).string()});
  argv.insert(argv.end(), extra.begin(), extra.end());
  if (s_.lockstep) argv.push_back("--lockstep");
  p_ = spawn(argv, plant_log().string());
}

int RigProcesses::wait_daemon(double timeout_s) const { return d_ > 0 ? wait_for(d_, timeout_s) : 0; }
int RigProcesses::wait_plant(double timeout_s) const { return p_ > 0 ? wait_for(p_, timeout_s) : 0; }
int RigProcesses::stop_daemon(double grace_s) { return d_ > 0 ? terminate(d_, grace_s) : 0; }
int RigProcesses::stop_plant(double grace_s) { return p_ > 0 ? terminate(p_, grace_s) : 0; }

void RigProcesses::kill_daemon() {
  kill_now(d_);
  d_ = -1;
}
void RigProcesses::kill_plant() {
  kill_now(p_);
  p_ = -1;
}

}  // namespace stickslip::hil
