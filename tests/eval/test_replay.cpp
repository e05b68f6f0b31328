// A real-time run replayed in process (ScenarioSpec::replay_steps, what `stickslip hil
// --realtime --compare-lockstep` gives eval): the controller runs at the replayed ticks only, on
// the bus's rounding, predicting over each tick's delay.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/eval/closed_loop.hpp"
#include "stickslip/eval/scenario.hpp"

using namespace stickslip;

namespace {

struct Call {
  bool step;  // step (engaged) or track
  control::Measurement m;
  double in_force;
};

// Records every call; steps hold the setpoint in force, or ramp it by `ramp` a step.
class Recorder final : public control::Controller {
 public:
  Recorder(const control::Limits& lim, std::vector<Call>& calls, double ramp = 0)
      : Controller(0.02, lim), calls_(calls), ramp_(ramp) {}
  std::string_view name() const override { return "recorder"; }
  void reset(const control::Measurement&, double in_force, double) override {
    u_ = in_force;
    ++resets;
  }
  void track(const control::Measurement& m, double in_force, double) override {
    calls_.push_back({false, m, in_force});
  }
  control::Command step(const control::Measurement& m, double) override {
    calls_.push_back({true, m, u_});
    u_ += ramp_;
    return {u_, control::kOk};
  }
  static inline int resets = 0;

 private:
  std::vector<Call>& calls_;
  double ramp_;
  double u_ = 0;
};

plant::Model thesis() {
  return plant::load_model(
      ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml").root());
}

std::vector<Call> run(const eval::ScenarioSpec& spec) {
  std::vector<Call> calls;
  eval::run_scenario(thesis(), plant::SimOptions{}, spec, [&](const control::Limits& lim) {
    return std::make_unique<Recorder>(lim, calls);
  }, 25.0);
  return calls;
}

eval::ScenarioSpec short_cure() {
  eval::ScenarioSpec s;
  s.name = "cure";
  s.t_on = 0.5;
  s.t_end = 0.8;
  return s;
}

}  // namespace

TEST_CASE("replay: the controller runs at the replayed ticks only, each on its delay",
          "[eval][replay]") {
  eval::ScenarioSpec s = short_cure();
  const std::vector<Call> grid = run(s);
  REQUIRE(grid.size() == 41);  // t = 0, 0.02, ..., 0.8

  // A run that starts 30 ms in, stalls from 0.2 s (its tick after the stall reads the 0.27 s
  // frame) and misses the 0.44 s tick.
  std::vector<long> steps;
  for (long k = 3; k <= 80; k += 2) {
    if (k >= 21 && k < 27) continue;
    if (k == 45) continue;
    steps.push_back(k);
  }
  s.replay_steps = steps;
  for (std::size_t i = 0; i < steps.size(); ++i) s.replay_delay.push_back(0.010 + 1e-6 * static_cast<double>(i));
  const std::vector<Call> rep = run(s);
  REQUIRE(rep.size() == steps.size());
  for (std::size_t i = 0; i < rep.size(); ++i) {
    const double t = 0.01 * static_cast<double>(steps[i]);
    CHECK(rep[i].m.measured_delay == Approx(0.010 + 1e-6 * static_cast<double>(i)).margin(1e-12));
    CHECK(rep[i].step == (t >= 0.5 - 1e-9));
  }
  // The first replayed tick is the plant's 30 ms state: no tick on the 20 ms grid sees it.
  CHECK(rep[0].m.torque != grid[1].m.torque);
  CHECK(rep[0].m.torque != grid[2].m.torque);
}

TEST_CASE("replay: ticks out of order are dropped, not stalling the rest", "[eval][replay]") {
  eval::ScenarioSpec s = short_cure();
  s.replay_steps = {1, 3, 2, 5, 7};
  s.replay_delay = {0.01, 0.01, 0.01, 0.01, 0.01};
  CHECK(run(s).size() == 4);
}

TEST_CASE("replay: the bus's rounding, and the measured speed as the setpoint in force before"
          " the switch-on, as stickslipd takes them", "[eval][replay]") {
  eval::ScenarioSpec s = short_cure();
  const std::vector<Call> plain = run(s);
  s.bus_quantized = true;
  for (long k = 0; k <= 80; k += 2) s.replay_steps.push_back(k);
  const std::vector<Call> bus = run(s);
  REQUIRE(bus.size() == plain.size());
  int rounded = 0;
  for (std::size_t i = 0; i < bus.size(); ++i) {
    const double q = bus[i].m.top_drive_speed / 0.002;
    CHECK(std::abs(q - std::round(q)) < 1e-6);
    CHECK(bus[i].m.torque == std::round(bus[i].m.torque));
    CHECK(std::abs(bus[i].m.torque - plain[i].m.torque) <= 0.5 + 1e-9);
    CHECK(std::abs(bus[i].m.top_drive_speed - plain[i].m.top_drive_speed) <= 0.001 + 1e-9);
    if (bus[i].m.torque != plain[i].m.torque) ++rounded;
    if (!bus[i].step) CHECK(bus[i].in_force == bus[i].m.top_drive_speed);
  }
  CHECK(rounded > 30);
}

TEST_CASE("replay: a setpoint in force from the step the rig had it, a re-engagement resets",
          "[eval][replay]") {
  eval::ScenarioSpec s = short_cure();
  s.start_at_rest = false;  // steady at 7: the drive follows each setpoint at once
  s.actuation_delay = 0.01;
  for (long k = 0; k <= 80; k += 2) s.replay_steps.push_back(k);
  s.replay_apply.assign(s.replay_steps.size(), -1);
  s.replay_engaged.assign(s.replay_steps.size(), 1);
  auto run_ramp = [&](const eval::ScenarioSpec& spec) {
    std::vector<Call> calls;
    Recorder::resets = 0;
    return eval::run_scenario(thesis(), plant::SimOptions{}, spec, [&](const control::Limits& lim) {
      return std::make_unique<Recorder>(lim, calls, 0.1);
    }, 25.0);
  };
  const eval::RunResult median = run_ramp(s);
  CHECK(Recorder::resets == 1);  // the switch-on
  eval::ScenarioSpec late = s;
  late.replay_apply[30] = 63;  // the tick at step 60 woke late: its setpoint in force from 63, not 61
  late.replay_engaged[35] = 0;  // at step 70 STANDBY after a FAULT: tracks, sends nothing
  late.replay_engaged[36] = 0;  // ... and 72; engaged again at 74: a reset
  const eval::RunResult r = run_ramp(late);
  CHECK(Recorder::resets == 2);
  auto top_at = [](const eval::RunResult& x, double t) {
    for (std::size_t i = 0; i < x.trace.t.size(); ++i)
      if (std::abs(x.trace.t[i] - t) < 1e-9) return x.trace.top_speed[i];
    return std::nan("");
  };
  CHECK(top_at(r, 0.60) == top_at(median, 0.60));
  CHECK(top_at(r, 0.62) < top_at(median, 0.62) - 0.01);  // still on the step-58 setpoint at 0.61
  // The tick at 62 (-1: in force from 63) does not overtake the one at 60 (from 63 too): in order.
  CHECK(top_at(r, 0.66) == Approx(top_at(median, 0.66)).margin(1e-6));
  // Not engaged at 70 and 72: nothing sent, the drive holds (the median run ramped on).
  CHECK(top_at(r, 0.74) == Approx(top_at(r, 0.72)).margin(1e-9));
  CHECK(top_at(median, 0.74) > top_at(median, 0.72) + 0.05);
}
