// plant_sim's rig drills: a scenario's bit_depth event moves the simulated bit (the string cut or
// extended at the top, plant::state_at_depth), the speeds running on without a jump; given no
// well, the string keeps its length and only the panel reports the depth.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/depth.hpp"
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
