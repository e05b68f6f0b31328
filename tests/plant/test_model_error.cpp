// A plant unlike its well (plant/model_error.hpp): what each key changes, the text form the
// command lines take (plant_sim, stickslip hil), and the rig's torque sensor.
#include <catch2/catch.hpp>

#include <cmath>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/linearize.hpp"
#include "stickslip/plant/model_error.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/rig/rig.hpp"
#include "stickslip/rig/scenario.hpp"

using namespace stickslip;

namespace {
plant::Model preset(const char* name) {
  return plant::load_model(
      ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/" + name + ".toml").root());
}
double t1(const plant::Model& m) { return 2.0 * M_PI / plant::fixed_top_frequencies(m).at(0); }
}  // namespace

TEST_CASE("model error: a longer string has a longer first period, a stiffer one a shorter",
          "[model-error]") {
  const plant::Model m = preset("deviated-3000m");
  plant::ModelError e;
  e.length = 1.2;
  const plant::Model longer = plant::apply_model_error(m, e);
  // a uniform string's T1 scales with its length; the lumped one within its discretisation
  CHECK(t1(longer) / t1(m) == Approx(1.2).epsilon(0.01));
  CHECK(longer.string_length == Approx(1.2 * m.string_length));
  CHECK(longer.elements() == m.elements());
  REQUIRE(!m.nominal.wall_normal.empty());
  CHECK(longer.nominal.wall_normal[3] == Approx(1.2 * m.nominal.wall_normal[3]));
  e = {};
  e.stiffness = 1.1;
  CHECK(t1(plant::apply_model_error(m, e)) / t1(m) == Approx(1.0 / std::sqrt(1.1)).epsilon(1e-6));
}

TEST_CASE("model error: friction, bit law, WOB and drive change as the case says", "[model-error]") {
  const plant::Model m = preset("deviated-3000m");
  plant::ModelError e;
  e.wall_friction = 1.3;
  e.bit_friction = 0.7;
  e.bit_p = 3.0;
  e.wob = 0.7;
  e.drive_gain = 0.5;
  e.drive_inertia = 1.5;
  REQUIRE(m.drive.kp > 0);  // a PI drive: its gains are there to halve
  const plant::Model p = plant::apply_model_error(m, e);
  CHECK(p.nominal.wall_normal[0] == Approx(1.3 * m.nominal.wall_normal[0]));
  CHECK(p.nominal.bit.mu == Approx(0.7 * m.nominal.bit.mu));
  CHECK(p.nominal.bit.p == 3.0);
  CHECK(p.nominal.bit.normal == Approx(0.7 * m.nominal.bit.normal));
  CHECK(p.drive.kp == Approx(0.5 * m.drive.kp));
  CHECK(p.drive.ki == Approx(0.5 * m.drive.ki));
  CHECK(p.drive.inertia == Approx(1.5 * m.drive.inertia));
  CHECK(p.k == m.k);
  const plant::Model same = plant::apply_model_error(m, plant::ModelError{});
  CHECK(same.k == m.k);
  CHECK(same.j == m.j);
  CHECK(same.nominal.bit.p == m.nominal.bit.p);
  CHECK(same.nominal.bit.mu == m.nominal.bit.mu);
}

TEST_CASE("model error: the command-line text reads back, and a bad one is refused naming it",
          "[model-error]") {
  const plant::ModelError e = plant::parse_model_error("length=1.3,sensor_bias=-0.05,bit_p=3", "--model-error");
  CHECK(e.length == 1.3);
  CHECK(e.sensor_bias == -0.05);
  CHECK(e.bit_p == 3);
  CHECK(e.stiffness == 1);
  CHECK(plant::format_model_error(e) == "length=1.3,bit_p=3,sensor_bias=-0.05");
  const plant::ModelError back = plant::parse_model_error(plant::format_model_error(e), "x");
  CHECK(plant::format_model_error(back) == plant::format_model_error(e));
  CHECK(plant::parse_model_error("", "x").none());
  CHECK_FALSE(e.none());
  const auto refused = [](const std::string& text, const std::string& says) {
    INFO(text);
    try {
      plant::parse_model_error(text, "--model-error");
      FAIL("accepted");
    } catch (const InputError& err) {
      CHECK(err.where() == "--model-error");
      CHECK_THAT(err.what(), Catch::Contains(says));
    }
  };
  refused("lenght=1.3", "unknown key 'lenght'");
  refused("length=1.3,length=1.2", "'length' given twice");
  refused("length", "'length' is not KEY=VALUE");
  refused("length=long", "length = 'long' is not a number");
  refused("length=1.3x", "is not a number");
  refused("wob=0", "wob = 0 is outside 0.2 to 5");
  refused("sensor_bias=0.9", "sensor_bias = 0.9 is outside -0.5 to 0.5");
  refused("bit_p=nan", "is not a number");
  refused("length=1.3,", "an empty item");
  CHECK(plant::parse_model_error(" length = 1.3 ", "x").length == 1.3);
}

TEST_CASE("model error: the rig's torque sensor reports gain x torque + bias", "[model-error][rig]") {
  const ConfigDoc doc = ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml");
  const plant::Model m = plant::load_model(doc.root());
  rig::Scenario sc;
  sc.duration = 1;
  sc.start_speed = 10;  // steady rotation: a torque to scale
  const auto torque_seen = [&](double gain, double bias) {
    rig::RigConfig rc;
    rc.torque_sensor_gain = gain;
    rc.torque_sensor_bias = bias;
    rig::Rig r(m, plant::load_sim_options(doc.root()), rc, sc);
    REQUIRE(r.advance(0.01));
    can_frame f[rig::Rig::kMaxStatusFrames];
    const int n = r.status_frames(f);
    for (int i = 0; i < n; ++i) {
      proto::TopDriveStatus s;
      if (proto::decode(f[i], s) == proto::DecodeResult::Ok) return s.motor_torque;
    }
    FAIL("no TopDriveStatus frame");
    return 0.0;
  };
  const double t = torque_seen(1, 0);
  REQUIRE(t > 1000);
  CHECK(torque_seen(1.03, 0) == Approx(1.03 * t).margin(1.0));  // the frame's resolution: 1 N m
  CHECK(torque_seen(1, -250) == Approx(t - 250).margin(1.0));
}

TEST_CASE("model error: a scenario it cannot mean is refused, naming the option", "[model-error][rig]") {
  const auto scenario = [](const std::string& toml) {
    return rig::parse_scenario(ConfigDoc::parse("duration = 10\n" + toml, "scenario.toml").root());
  };
  const plant::ModelError longer = plant::parse_model_error("length=1.3", "--model-error");
  const plant::ModelError heavier = plant::parse_model_error("wob=1.3", "--model-error");
  const plant::ModelError slippier = plant::parse_model_error("bit_mu=0.7", "--model-error");
  const auto refused = [](const plant::ModelError& e, const rig::Scenario& s, const std::string& says) {
    try {
      rig::check_model_error(e, s, "--model-error");
      FAIL("accepted");
    } catch (const InputError& err) {
      CHECK(err.where() == "--model-error");
      CHECK_THAT(err.what(), Catch::Contains(says));
    }
  };
  refused(longer, scenario("[drilling]\nrop = 30\n"), "drills");
  refused(longer, scenario("[[event]]\nt = 1\nbit_depth = 1300\n"), "moves the bit");
  refused(heavier, scenario("[[event]]\nt = 1\nweight_on_bit = 2e5\n"), "wob");
  refused(slippier, scenario("[[event]]\nt = 1\nmu = 0.1\n"), "bit_mu");
  // what the error does not scale the scenario may set; no error, anything goes
  CHECK_NOTHROW(rig::check_model_error(longer, scenario("[[event]]\nt = 1\nweight_on_bit = 2e5\nmu = 0.1\n"), "x"));
  CHECK_NOTHROW(rig::check_model_error(plant::ModelError{}, scenario("[drilling]\nrop = 30\n"), "x"));
}
