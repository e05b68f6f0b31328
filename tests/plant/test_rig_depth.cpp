// plant_sim's rig drills: a scenario's bit_depth event moves the simulated bit (the string cut or
// extended at the top, plant::state_at_depth), the speeds running on without a jump; given no
// well, the string keeps its length and only the panel reports the depth.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/rig/rig.hpp"

using namespace stickslip;

namespace {
rig::Scenario drilling(double depth) {
  rig::Scenario sc;
  sc.duration = 6;
  sc.start_speed = 10;  // steady rotation
  rig::Event e;
  e.t = 2.0;
  e.bit_depth = depth;
  sc.events.push_back(e);
  return sc;
}

struct Run {
  double length_before = 0, length_after = 0, max_bit_step = 0, bit_end = 0;
  double bit_min = 1e9, bit_max = -1e9;  // after the event
};

Run run(const std::string& preset, double depth, bool with_well) {
  const ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/" + preset + ".toml");
  const plant::WellConfig wc = plant::load_well_config(doc.root());
  const plant::Model m = plant::build_model(wc);
  rig::Rig r(m, plant::load_sim_options(doc.root()), rig::RigConfig{}, drilling(depth),
             with_well ? std::shared_ptr<const plant::WellAtDepth>(plant::well_at_depth(wc)) : nullptr);
  Run out;
  out.length_before = r.model().string_length;
  double prev = r.sample().bit_speed;
  while (!r.finished()) {
    REQUIRE(r.advance(0.01));
    out.max_bit_step = std::max(out.max_bit_step, std::abs(r.sample().bit_speed - prev));
    if (r.time() > 2.0) {
      out.bit_min = std::min(out.bit_min, r.sample().bit_speed);
      out.bit_max = std::max(out.bit_max, r.sample().bit_speed);
    }
    prev = r.sample().bit_speed;
  }
  out.length_after = r.model().string_length;
  out.bit_end = prev;
  return out;
}
}  // namespace

TEST_CASE("rig: a bit_depth event drills the string (lumped and survey wells)", "[rig][depth]") {
  for (const char* preset : {"thesis-1200m", "deviated-3000m"}) {
    INFO(preset);
    const Run base = run(preset, 0, false);  // the length the preset has
    // Deeper on the vertical well; shallower on the deviated one (its survey ends at 3000 m).
    const double dz = std::string(preset) == "thesis-1200m" ? 196 : -196;  // 7 elements of 28 m
    const double to = base.length_before + dz;
    const Run r = run(preset, to, true);
    CHECK(r.length_before == Approx(base.length_before));
    CHECK(r.length_after == Approx(to).margin(15));  // whole elements
    CHECK(std::abs(r.length_after - r.length_before) > 150);
    // Rotation at 10 rad/s goes on through the change without a jump: the string's states map
    // element by element. The new string's steady twists differ (its wall forces change with
    // the tension), so the deviated well's barely damped first mode swings after the change
    // (measured 7.9-12.6 rad/s after a 196 m cut; 0.06 rad/s the largest 10 ms step).
    INFO("bit after the event " << r.bit_min << " .. " << r.bit_max << " rad/s, largest 10 ms step " << r.max_bit_step);
    CHECK(r.max_bit_step < 0.2);
    CHECK(r.bit_min > 5.0);   // no stick-slip set off
    CHECK(r.bit_max < 15.0);
  }
  const Run kept = run("thesis-1200m", 1400, false);
  CHECK(kept.length_after == kept.length_before);
}

TEST_CASE("rig: a bit_depth the well cannot give is refused before the run, naming it", "[rig][depth]") {
  const ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/deviated-3000m.toml");
  const plant::WellConfig wc = plant::load_well_config(doc.root());
  const plant::Model m = plant::build_model(wc);
  const auto well = std::shared_ptr<const plant::WellAtDepth>(plant::well_at_depth(wc));
  CHECK_THROWS_WITH(rig::Rig(m, plant::load_sim_options(doc.root()), rig::RigConfig{}, drilling(3500), well),
                    Catch::Contains("bit_depth") && Catch::Contains("t = 2"));
}

// [drilling] (issue 32): the depth rises continuously at the rate of penetration, the panel
// reports it, the simulated string follows in whole elements, and each connection stops the
// top drive with the law disabled, then turns again and enables the law.
TEST_CASE("rig: drilling on at a rate of penetration, with connections", "[rig][depth][drilling]") {
  const ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml");
  const plant::WellConfig wc = plant::load_well_config(doc.root());
  const plant::Model m = plant::build_model(wc);
  rig::Scenario sc;
  sc.duration = 60;
  sc.start_speed = 10;
  rig::Event on;
  on.enable = true;
  on.top_drive = 10;
  sc.events.push_back(on);
  sc.drilling.from = 2;
  sc.drilling.rop = 30;
  sc.drilling.time_compression = 240;  // 2 m/s
  sc.drilling.connection_every = 30;
  sc.drilling.connection_time = 5;
  sc.drilling.restart_after = 2;
  const double d0 = m.string_length;  // 1204 m: connections at 1230, 1260, ...
  const std::vector<double> tc = rig::connection_times(sc.drilling, d0, sc.duration);
  REQUIRE(tc.size() >= 2);
  CHECK(tc[0] == Approx(2 + (1230 - d0) / 2.0));
  CHECK(tc[1] - tc[0] == Approx(30 / 2.0 + 5));
  CHECK(rig::drilling_depth(sc.drilling, d0, 1.0) == d0);
  CHECK(rig::drilling_depth(sc.drilling, d0, tc[0] + 2.5) == Approx(1230));  // held
  CHECK(rig::drilling_depth(sc.drilling, d0, tc[0] + 6) == Approx(1232));

  rig::Rig r(m, plant::load_sim_options(doc.root()), rig::RigConfig{}, sc,
             std::shared_ptr<const plant::WellAtDepth>(plant::well_at_depth(wc)));
  double prev_reported = 0, max_report_step = 0, min_top_drive_in_connection = 1e9;
  double length_max = 0;
  bool enabled_in_connection = false, enabled_after = false;
  while (r.time() < tc[1] - 0.01) {
    REQUIRE(r.advance(0.01));
    can_frame f;
    REQUIRE(r.driller_frame(f));
    proto::DrillerCommand d;
    REQUIRE(proto::decode(f, d) == proto::DecodeResult::Ok);
    if (prev_reported > 0) max_report_step = std::max(max_report_step, d.bit_depth - prev_reported);
    prev_reported = d.bit_depth;
    // the simulated string within an element of the reported depth, never ahead of it
    CHECK(r.model().string_length <= d.bit_depth + 1e-6);
    CHECK(d.bit_depth - r.model().string_length < r.model().element_length + 1e-6);
    length_max = std::max(length_max, r.model().string_length);
    const double t = r.time();
    if (t > tc[0] + 3 && t < tc[0] + 5) {  // the drive has ramped down (10 rad/s at its slew)
      min_top_drive_in_connection = std::min(min_top_drive_in_connection, r.sample().top_drive_speed);
      enabled_in_connection |= d.enable;
    }
    if (t > tc[0] + 5 + 2 + 0.05) enabled_after = d.enable;
  }
  INFO("largest step of the reported depth " << max_report_step << " m per 10 ms");
  CHECK(max_report_step <= 2.0 * 0.01 + 0.25);  // continuous: the frame's resolution is 0.25 m
  CHECK(length_max > d0 + 28 - 1e-6);           // the string did grow, in whole elements
  CHECK(std::abs(min_top_drive_in_connection) < 0.5);
  CHECK_FALSE(enabled_in_connection);
  CHECK(enabled_after);
}

TEST_CASE("rig: a [drilling] table is validated, naming the key", "[rig][depth][drilling]") {
  const auto refused = [](const std::string& toml, const std::string& says) {
    INFO(toml);
    try {
      rig::parse_scenario(ConfigDoc::parse(toml, "scenario.toml").root());
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains(says));
    }
  };
  refused("duration = 10\n[drilling]\nrop = 0\n", "rop");
  refused("duration = 10\n[drilling]\nrop = 30\nconnection_every = 0.5\n", "connection_every");
  refused("duration = 10\n[drilling]\nrop = 30\nrpo = 1\n", "rpo");
  refused("duration = 10\n[[event]]\nt = 1\nbit_depth = 1300\n[drilling]\nrop = 30\n", "give one or the other");
}
