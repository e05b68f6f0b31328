// The soak's cycle (tools/hil/src/soak_cycle.hpp): the schedule it writes for a duration, the
// scenario plant_sim reads from it, and the episodes' KPIs from a truth CSV; and the fault
// suite's run-wide safety-guarantee check (tools/hil/src/faults/checks.hpp).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "faults/checks.hpp"
#include "soak_cycle.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/rig/scenario.hpp"

using namespace stickslip;
using namespace stickslip::hil;

namespace {

constexpr double kWob = 163333.3333;

// A truth CSV of plant_sim's columns, 100 Hz, with the bit speed bit(t).
template <class F>
Csv truth(double until, F bit) {
  Csv c;
  c.header = {"t", "bit_speed", "top_drive_speed", "surface_torque", "command"};
  c.cols.resize(c.header.size());
  c.text.resize(c.header.size());
  for (long k = 0; static_cast<double>(k) * 0.01 <= until + 1e-9; ++k) {
    const double t = static_cast<double>(k) * 0.01;
    const double v[] = {t, bit(t), bit(t), 1000.0, bit(t)};
    for (std::size_t i = 0; i < c.header.size(); ++i) {
      c.cols[i].push_back(v[i]);
      c.text[i].emplace_back();
    }
  }
  return c;
}

}  // namespace

TEST_CASE("soak cycle: the episodes of two minutes, in order, and a scenario plant_sim accepts") {
  const soak::Schedule s = soak::make_schedule(120, "nmpc", kWob);
  const char* labels[] = {"cure at 7", "7 -> 10", "10 -> 15", "15 -> 5", "5 -> 7", "WOB +30 % at 7"};
  REQUIRE(s.episodes.size() == 12);
  for (std::size_t i = 0; i < s.episodes.size(); ++i) {
    const soak::Episode& e = s.episodes[i];
    CAPTURE(i, e.label);
    CHECK(e.label == labels[i % 6]);
    CHECK(e.cycle == static_cast<int>(i / 6));
    const double t = 60.0 * static_cast<double>(i / 6) + soak::kBuild + soak::Cycle{}.hold * static_cast<double>(i % 6);
    CHECK(e.t == Approx(t));
    // Each ends at the next event: the next episode, or the next cycle's disable.
    CHECK(e.end == Approx(i == 11 ? 123.0 : t + soak::Cycle{}.hold));
  }
  CHECK(s.episodes[3].r0 == 15.0);
  CHECK(s.episodes[3].r == 5.0);
  CHECK(s.episodes[0].kind == soak::Kind::Cure);
  CHECK(s.episodes[5].kind == soak::Kind::Wob);

  const ConfigDoc doc = ConfigDoc::parse(s.scenario, "soak_scenario.toml");
  const rig::Scenario sc = rig::parse_scenario(doc.root());
  CHECK(sc.duration == Approx(123.0));
  CHECK_FALSE(sc.start_rest);
  // Per cycle: disable (driller at 3 rad/s), back to 7, enable, 4 targets, WOB.
  REQUIRE(sc.events.size() == 16);
  CHECK(sc.events[0].enable == false);
  CHECK(*sc.events[0].top_drive == 3.0);
  CHECK(*sc.events[0].weight_on_bit == Approx(kWob));
  CHECK(*sc.events[1].top_drive == 7.0);
  CHECK(*sc.events[2].enable == true);
  CHECK(*sc.events[7].weight_on_bit == Approx(1.3 * kWob));
  CHECK(sc.events[8].t == Approx(60.0));
  CHECK(sc.events[8].enable == false);
}

TEST_CASE("soak cycle: drilling, the cycle's disabled phase stops the top drive as a connection") {
  const soak::Schedule s = soak::make_schedule(120, "nmpc", kWob, soak::Cycle{}, 30, 12);
  REQUIRE(s.episodes.size() == 12);  // the same episodes
  const rig::Scenario sc = rig::parse_scenario(ConfigDoc::parse(s.scenario, "soak_scenario.toml").root());
  CHECK(sc.drilling.on());
  CHECK(sc.drilling.from == 0);
  CHECK(sc.drilling.rate() == Approx(0.1));  // 30 m/h x 12 = 360 m/h
  CHECK(sc.drilling.connection_every == 0);  // the cycle's own stops are the connections
  CHECK(*sc.events[0].top_drive == 0.0);
  CHECK(sc.events[0].enable == false);
  CHECK(*sc.events[8].top_drive == 0.0);
  CHECK(rig::drilling_depth(sc.drilling, 1204, 3600) == Approx(1204 + 360));
  // without drilling: no [drilling] table, the dip to kKickSpeed
  CHECK(soak::make_schedule(120, "nmpc", kWob).scenario.find("[drilling]") == std::string::npos);
}

TEST_CASE("soak cycle: a short soak has only the episodes that start before its end") {
  const soak::Schedule s = soak::make_schedule(16, "softspeed", kWob);
  REQUIRE(s.episodes.size() == 2);
  CHECK(s.episodes[0].end == Approx(15.0));
  CHECK(s.scenario.find("controller = \"softspeed\"") != std::string::npos);
}

TEST_CASE("soak cycle: episode KPIs from the truth, and incomplete episodes") {
  const soak::Schedule s = soak::make_schedule(60, "nmpc", kWob);
  // Stick-slip until 1.2 s after the enable, then at each episode's target from 0.5 s after
  // its event on; the 15 -> 5 step never settles (oscillates around 5).
  const Csv tr = truth(55.0, [&](double t) {
    if (t < soak::kBuild + 1.2) return 7.0 + 6.0 * std::sin(6.0 * t);
    for (auto it = s.episodes.rbegin(); it != s.episodes.rend(); ++it)
      if (t >= it->t) {
        if (it->label == "15 -> 5") return 5.0 + std::sin(6.0 * t);
        return t < it->t + 0.5 ? it->r0 : it->r;
      }
    return 7.0;
  });
  const auto r = soak::episode_kpis(s, tr);
  REQUIRE(r.size() == 6);
  CHECK(r[0].complete);
  CHECK(r[0].kpi.settle == Approx(1.2).margin(0.011));
  CHECK(r[0].cured(4.0));
  CHECK_FALSE(r[0].cured(1.0));
  CHECK(r[1].kpi.settle == Approx(0.5).margin(0.011));
  CHECK(r[3].kpi.settle < 0);
  CHECK_FALSE(r[3].cured(4.0));
  CHECK(r[4].complete);
  // The truth ends at 55 s, inside the WOB episode (51-60 s): not complete, not judged.
  CHECK_FALSE(r[5].complete);
  CHECK_FALSE(r[5].judged());
}

TEST_CASE("fault suite: the safety guarantees over every tick of a run") {
  const auto dir = std::filesystem::temp_directory_path() / ("stickslip-guarantee-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const char* name, const std::string& rows) {
    const auto p = dir / name;
    std::ofstream(p) << "tick,mode,sent,unix_time\n" << rows;
    return p;
  };
  // A SIGKILL may cut the last row short: it is not counted.
  const auto good = write("good.csv", "0,STANDBY,0,1\n1,ACTIVE,1,2\n2,FALLBACK,1,3\n3,FAULT,0,4\n4,ACTIVE");
  faults::Verdict v = faults::judge_run_guarantees({good}, "test");
  CHECK(v.ok);
  CHECK_FALSE(v.guarantee_broken);
  CHECK(v.reaction == "2/2 engaged ticks with a setpoint, 0/2 STANDBY/FAULT ticks with one");

  const auto gap = write("gap.csv", "0,ACTIVE,1,1\n1,ACTIVE,0,2\n");
  v = faults::judge_run_guarantees({good, gap}, "test");
  CHECK_FALSE(v.ok);
  CHECK(v.guarantee_broken);
  CHECK(v.why == "1 engaged ticks without a setpoint");

  const auto in_fault = write("fault.csv", "0,ACTIVE,1,1\n1,FAULT,1,2\n");
  v = faults::judge_run_guarantees({in_fault}, "test");
  CHECK(v.guarantee_broken);
  CHECK(v.why == "1 setpoints sent in STANDBY or FAULT");
  std::filesystem::remove_all(dir);
}

TEST_CASE("soak cycle: at the well's speeds, each episode the bound plus the band's tail") {
  eval::WellTargets t;
  t.cure = 6;
  t.second_from = 9;
  t.top = 15;
  t.low = 5;
  const soak::Cycle c = soak::well_cycle(t, 8.4);
  CHECK(c.cure == 6.0);
  CHECK(c.steps[0] == 9.0);
  CHECK(c.steps[1] == 15.0);
  CHECK(c.steps[2] == 5.0);
  CHECK(c.steps[3] == 6.0);
  CHECK(c.hold == Approx(8.4 + soak::kBandTail));
  const soak::Schedule s = soak::make_schedule(200, "nmpc", kWob, c);
  REQUIRE(s.episodes.size() >= 6);
  CHECK(s.episodes[0].label == "cure at 6");
  CHECK(s.episodes[0].t == Approx(soak::kBuild));
  CHECK(s.episodes[1].label == "6 -> 9");
  CHECK(s.episodes[1].t == Approx(soak::kBuild + c.hold));
  CHECK(s.episodes[4].label == "5 -> 6");
  CHECK(s.episodes[5].label == "WOB +30 % at 6");
  CHECK(s.cycle.hold == Approx(c.hold));
  // The thesis well's targets with the 4 s bound: the cycle of 60 s it always had.
  CHECK(soak::well_cycle(eval::WellTargets{}, 4.0).seconds() == Approx(60.0));
}
