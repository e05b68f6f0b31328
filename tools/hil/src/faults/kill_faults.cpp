// Real time: plant_sim and then stickslipd killed with SIGKILL and restarted.
#include <cstdio>

#include "faults/checks.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::hil::faults {
namespace {

// plant_sim is killed kKillPlantAt after stickslipd went ACTIVE, stickslipd kKillDaemonAfter
// after it was ACTIVE again on the restarted plant_sim (wait_until_active: start-up takes up to
// 5 s on a loaded machine), each restarted after its pause.
constexpr double kKillPlantAt = 2.4, kRestartPlantAfter = 1.0;
constexpr double kKillDaemonAfter = 2.6, kRestartDaemonAfter = 1.5;
constexpr double kRtKillDuration = 12.0;  // the first plant_sim run
constexpr double kRtKillRestartDuration = 11.0;  // the restarted plant_sim's

struct Kills {
  double plant_killed = 0, plant_restarted = 0, daemon_killed = 0, daemon_restarted = 0;  // unix time
};

Kills kill_and_restart(RigProcesses& rig, const fs::path& sc, double t0) {
  Kills k;
  const double on = wait_until_active(rig, t0, 6.0, t0 + 0.6);
  sleep_until_unix(on + kKillPlantAt);
  k.plant_killed = unix_now();
  rig.kill_plant();
  sleep_until_unix(k.plant_killed + kRestartPlantAfter);
  k.plant_restarted = unix_now();
  start_plant(rig, sc, kRtKillRestartDuration);
  const double again = wait_until_active(rig, k.plant_restarted, 6.0, k.plant_restarted + 0.6);
  sleep_until_unix(again + kKillDaemonAfter);
  k.daemon_killed = unix_now();
  rig.kill_daemon();
  sleep_until_unix(k.daemon_killed + kRestartDaemonAfter);
  k.daemon_restarted = unix_now();
  start_daemon(rig);
  return k;
}

Verdict judge_plant_kill(const Kills& k, const Bus& b, const Csv& tele) {
  const auto& ut = tele.col("unix_time");
  const auto& mode = tele.txt("mode");
  const double rp = k.plant_restarted;
  Verdict r;
  r.fault = "plant_sim SIGKILL, restarted after 1 s";
  r.expect = "FAULT (status timeout), setpoints stop; ACTIVE again on its frames";
  const double on = last_before(b, proto::TopDriveStatus::kId, k.plant_killed + 0.001);
  const double trip = first_row(ut, mode, on, rp, is_fault);
  precondition_if(r, mode_before(ut, mode, on) != "ACTIVE", "not ACTIVE when plant_sim was killed");
  guarantee_if(r, sent_in_fault(tele, ut, on, rp) > 0, "setpoints sent in FAULT");
  auto bus_not_active = [](int m) { return m != static_cast<int>(proto::ControllerMode::Active); };
  const double wall = first_status(b, on, rp, bus_not_active);
  const double first_new = first_after(b, proto::TopDriveStatus::kId, rp);
  const double back = first_row(ut, mode, first_new, first_new + 2.0, is_active);
  r.bound_ms = 60;
  r.detect_ms = 1e3 * (trip - on);
  r.recover_ms = 1e3 * (back - first_new);
  r.reaction = std::string(std::isfinite(trip) ? "FAULT" : "no trip") + " (on the bus after " +
               std::to_string(static_cast<int>(std::lround(1e3 * (wall - on)))) + " ms)";
  fail_if(r, !std::isfinite(trip), "never left ACTIVE");
  fail_if(r, std::isfinite(trip) && r.detect_ms > r.bound_ms + 1.0, "detected too late");
  fail_if(r, !std::isfinite(back), "not ACTIVE again within 2 s of its first frame");
  return r;
}

// The drive's reaction at the due time of plant_sim's step that held (its truth CSV's
// unix_time), so a stall of the machine is not counted; the bus shows it later.
double drive_hold_time(const Csv& truth, double from) {
  const auto& ut_p = truth.col("unix_time");
  const auto& sw = truth.col("status_word");
  for (std::size_t i = 0; i < ut_p.size(); ++i)
    if (ut_p[i] >= from && (static_cast<unsigned>(sw[i]) & proto::TopDriveStatus::kStatusWordSetpointTimeout))
      return ut_p[i];
  return std::nan("");
}

Verdict judge_daemon_kill(const Kills& k, const Bus& b, const Csv& truth) {
  const double rd = k.daemon_restarted;
  Verdict r;
  r.fault = "stickslipd SIGKILL, restarted after 1.5 s";
  r.expect = "drive holds, ramps after 1 s; setpoints again after the restart";
  const double on = last_before(b, proto::SpeedSetpoint::kId, k.daemon_killed + 0.001);
  const double hold_bus = first_drive_bit(b, on, proto::TopDriveStatus::kStatusWordSetpointTimeout);
  const double ramp = first_drive_bit(b, on, proto::TopDriveStatus::kStatusWordRampToSafe);
  const double hold = drive_hold_time(truth, on);
  const double sp_again = first_after(b, proto::SpeedSetpoint::kId, rd);
  r.bound_ms = 60 + 20;  // the drive's 60 ms setpoint timeout, then up to 2 of its 10 ms steps
  r.detect_ms = 1e3 * (hold - on);
  r.recover_ms = 1e3 * (sp_again - rd);
  r.reaction = "hold (on the bus after " + std::to_string(static_cast<int>(std::lround(1e3 * (hold_bus - on)))) + " ms)";
  if (std::isfinite(ramp) && ramp < rd) r.reaction += ", ramp after " + std::to_string(static_cast<int>(std::lround(1e3 * (ramp - hold)))) + " ms";
  r.reaction += "; first setpoint " + std::to_string(static_cast<int>(std::lround(r.recover_ms))) + " ms after the restart";
  fail_if(r, !std::isfinite(hold), "drive did not hold");
  fail_if(r, std::isfinite(hold) && r.detect_ms > r.bound_ms + 1.0, "hold later than the bound");
  fail_if(r, !(ramp < rd), "no ramp to the safe speed");
  fail_if(r, !std::isfinite(sp_again), "no setpoint after the restart");
  return r;
}

}  // namespace

std::vector<Verdict> kill_faults(Suite& s, const fs::path& dir) {
  RigProcesses rig(fault_rig(s.opts, dir, false));
  const SteadyRun run = start_steady_run(rig, s.opts.controller, kRtKillDuration,
                                         "SIGKILL and restart of plant_sim, then stickslipd");
  const Kills k = kill_and_restart(rig, run.scenario, run.t0);
  s.run_errors += finish(rig, kRtKillDuration + 30);
  s.add_logs(rig);
  const Bus b = read_bus(rig.bus_log());
  return {judge_plant_kill(k, b, read_csv(rig.telemetries().at(0))), judge_daemon_kill(k, b, read_csv(rig.truth())),
          judge_run_guarantees(rig.telemetries(), "SIGKILL")};
}

}  // namespace stickslip::hil::faults
