// Soft-string torque and drag (torque_drag.hpp) against hand calculations, the [well] config,
// and the bit-depth cut/extension. Every expected number is worked out in the comments.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "helpers.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/hash.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/plant/torque_drag.hpp"

using namespace stickslip;
using namespace stickslip::plant;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Survey survey(std::initializer_list<std::array<double, 3>> rows) {
  Survey s;
  for (const auto& r : rows) s.stations.push_back({r[0], r[1] * kDeg, r[2] * kDeg});
  return s;
}

std::vector<StringElement> elements(double md0, double len, int n, double wb, double r) {
  std::vector<StringElement> e;
  for (int i = 0; i < n; ++i) e.push_back({md0 + i * len, md0 + (i + 1) * len, wb, r});
  return e;
}
}  // namespace

TEST_CASE("T&D, straight inclined section: N = w L sin(inc), T = mu N r, hook = w L cos(inc) - WOB",
          "[plant][torque_drag]") {
  // A slant hole at 40 deg from the surface, 1000 m of pipe in 4 elements of 250 m,
  // w_b = 300 N/m, contact radius 0.08 m, mu = 0.25, 50 kN on the bit, bit torque 1000 N m.
  // No curvature, so per element N = w_b L sin(40) = 300 * 250 * 0.6427876 = 48209.07 N;
  // wall torque = 0.25 * 0.08 * 4 * 48209.07 = 3856.726 N m, surface torque 4856.726 N m;
  // hook load = w_b 1000 cos(40) - 50000 = 229813.33 - 50000 = 179813.33 N.
  const Survey s = survey({{0, 40, 30}, {2000, 40, 30}});
  const TorqueDrag td = soft_string(s, elements(0, 250, 4, 300, 0.08), -50000, 0.25, 1000);
  for (double n : td.normal) CHECK(n == Approx(48209.07).epsilon(1e-6));
  CHECK(td.wall_torque == Approx(3856.726).epsilon(1e-6));
  CHECK(td.surface_torque == Approx(4856.726).epsilon(1e-6));
  CHECK(td.hook_load == Approx(179813.33).epsilon(1e-6));
  // Tension at the top of the bottom element: -50000 + 75000 cos(40) = 7453.33 N.
  CHECK(td.tension[3] == Approx(7453.33).epsilon(1e-6));
}

TEST_CASE("T&D, constant-curvature build: the normal force depends on the tension",
          "[plant][torque_drag]") {
  // A build of 3 deg/30 m from 30 to 60 deg over 300 m (one minimum-curvature course), three
  // 100 m elements of 10 deg each, w_b = 300 N/m (W = 30000 N per element), r = 0.1, mu = 0.2.
  // Per element, from the bottom: N = |2 F sin(5 deg) - W sin(inc_mid)|, F_top = F + W cos(inc_mid).
  // With 200 kN tension below the string (2 sin 5deg = 0.1743115):
  //   50-60 deg (mid 55): |0.1743115*200000    - 30000*0.8191520| = |34862.30 - 24574.56| = 10287.74
  //                        F = 200000 + 30000*0.5735764 = 217207.29
  //   40-50 deg (mid 45): |0.1743115*217207.29 - 30000*0.7071068| = |37861.73 - 21213.20| = 16648.52
  //                        F = 217207.29 + 21213.20 = 238420.50
  //   30-40 deg (mid 35): |0.1743115*238420.50 - 30000*0.5735764| = |41559.43 - 17207.29| = 24352.14
  //                        hook load F = 238420.50 + 30000*0.8191520 = 262995.06
  // Tension pulls the pipe to the high side, its weight to the low side: they subtract.
  const Survey s = survey({{0, 30, 0}, {300, 60, 0}});
  const TorqueDrag t1 = soft_string(s, elements(0, 100, 3, 300, 0.1), 200000, 0.2, 0);
  CHECK(t1.normal[2] == Approx(10287.74).epsilon(1e-6));
  CHECK(t1.normal[1] == Approx(16648.52).epsilon(1e-6));
  CHECK(t1.normal[0] == Approx(24352.14).epsilon(1e-6));
  CHECK(t1.hook_load == Approx(262995.06).epsilon(1e-6));
  // wall torque = 0.2 * 0.1 * (10287.74 + 16648.52 + 24352.14) = 0.02 * 51288.40 = 1025.77
  CHECK(t1.wall_torque == Approx(1025.77).epsilon(1e-5));
  // No tension below the string: the weight dominates all the way up.
  //   50-60: |0 - 24574.56| = 24574.56, F = 17207.29
  //   40-50: |0.1743115*17207.29 - 21213.20| = |2999.43 - 21213.20| = 18213.77, F = 38420.50
  //   30-40: |0.1743115*38420.50 - 17207.29| = |6697.13 - 17207.29| = 10510.16, hook 62995.06
  const TorqueDrag t0 = soft_string(s, elements(0, 100, 3, 300, 0.1), 0, 0.2, 0);
  CHECK(t0.normal[2] == Approx(24574.56).epsilon(1e-6));
  CHECK(t0.normal[1] == Approx(18213.77).epsilon(1e-6));
  CHECK(t0.normal[0] == Approx(10510.16).epsilon(1e-6));
  CHECK(t0.hook_load == Approx(62995.06).epsilon(1e-6));
}

TEST_CASE("T&D, horizontal turn: tension and weight at right angles (the azimuth term)",
          "[plant][torque_drag]") {
  // Horizontal (inc 90), azimuth turning 0 -> 30 deg over 300 m, three 100 m elements of 10 deg.
  // The weight (30000 N per element) is vertical, the tension's pull 2 F sin(5 deg) horizontal:
  // N = sqrt((0.1743115*100000)^2 + 30000^2) = sqrt(17431.15^2 + 30000^2) = 34696.47 N,
  // Johancsik's (F da sin(inc))^2 + (W sin(inc))^2; horizontal, so the tension stays 100 kN.
  const Survey s = survey({{0, 90, 0}, {300, 90, 30}});
  const TorqueDrag td = soft_string(s, elements(0, 100, 3, 300, 0.1), 100000, 0.2, 0);
  for (double n : td.normal) CHECK(n == Approx(34696.47).epsilon(1e-6));
  CHECK(td.hook_load == Approx(100000).epsilon(1e-9));
}

namespace {
const std::string kWell = R"(
name = "slant"
[well]
mud_density = 1200.0
survey = [[0, 0, 0], [200, 0, 0], [500, 30, 90], [1500, 30, 90]]
[string]
element_length = 100.0
[[string.section]]
length = 1000.0
od = 0.127
id = 0.1086
shear_modulus = 79.3e9
density = 7850.0
mass_per_length = 30.0
contact_od = 0.16
[bit]
mu = 0.1
weight_on_bit = 50000.0
radius = 0.1
omega0 = 0.55
p = 1.5
[wall]
mu = 0.25
omega0 = 0.55
[top_drive]
model = "ideal"
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

std::string error_of(const std::string& text) {
  try {
    test::model_from_text(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

WellConfig well_of(const std::string& text) {
  const ConfigDoc doc = ConfigDoc::parse(text, "test.toml");
  return load_well_config(doc.root());
}
}  // namespace

TEST_CASE("a [well] config: buoyed weight and wall forces per element from the survey",
          "[plant][torque_drag][config]") {
  // Buoyed weight: 30 kg/m * 9.80665 * (1 - 1200/7850) = 294.1995 * 0.8471338 = 249.2263 N/m.
  // Vertical to 200 m: no contact (elements 0, 1). Elements 5..9 (500..1000 m) lie on the
  // 30 deg straight part: N = 249.2263 * 100 * sin(30) = 12461.32 N each.
  const WellConfig w = well_of(kWell);
  const Model m = build_model(w);
  REQUIRE(m.elements() == 10);
  REQUIRE(m.nominal.wall_normal.size() == 10);
  CHECK(m.nominal.wall_normal[0] == Approx(0).margin(1e-9));
  CHECK(m.nominal.wall_normal[1] == Approx(0).margin(1e-9));
  for (int i = 5; i < 10; ++i) CHECK(m.nominal.wall_normal[i] == Approx(12461.32).epsilon(1e-6));
  for (double r : m.nominal.wall_radius) CHECK(r == Approx(0.08));
  // Hook load: 249.2263 * (200 + the build's vertical rise + 500 cos 30) - 50000. The build
  // (200..500 m, 0 -> 30 deg) rises 300 * sin(30)/(30 deg in rad) = 300 * 0.5 / 0.5235988 =
  // 286.4789 m if each element's mean direction were exact; the elements' chords give
  // sum 100 cos(5, 15, 25 deg) = 99.6195 + 96.5926 + 90.6308 = 286.8429 m (the soft-string's sum).
  // So 249.2263 * (200 + 286.8429 + 433.0127) - 50000 = 249.2263 * 919.8556 - 50000 = 179252.2.
  const TorqueDrag td = torque_and_drag(w);
  CHECK(td.hook_load == Approx(179252.2).epsilon(1e-5));
  // The bit's Coulomb torque mu N r = 0.1 * 50000 * 0.1 = 500 N m is in the surface torque.
  CHECK(td.surface_torque - td.wall_torque == Approx(500));
}

TEST_CASE("the presets without a [well] build the same model as before (config hash)",
          "[plant][torque_drag][preset]") {
  // The hashes of docs/reports/*/reduced_model.toml, committed before the [well] existed.
  CHECK(hex64(fnv1a64(canonical_model_text(test::preset("thesis-1200m")))) == "7c2c80e42bbb6caa");
  CHECK(hex64(fnv1a64(canonical_model_text(test::preset("field-1200m")))) == "bac3fe65824dd503");
}

TEST_CASE("bad [well] values are refused naming the key", "[plant][torque_drag][config]") {
  CHECK(error_of(kWell).empty());
  struct Case {
    std::string from, to, key, why;
  };
  const std::vector<Case> cases = {
      {"[[0, 0, 0], [200", "[[10, 0, 0], [200", "well.survey[0]", "md 0"},
      {"[500, 30, 90]", "[150, 30, 90]", "well.survey[2]", "not below"},
      {"[500, 30, 90]", "[500, 190, 90]", "well.survey[2]", "inclination 190"},
      {"[500, 30, 90]", "[500, 30, -5]", "well.survey[2]", "azimuth -5"},
      {"[500, 30, 90]", "[500, 30]", "well.survey[2]", "row of 3"},
      {"[1500, 30, 90]", "[900, 30, 90]", "well.survey", "above the bit"},
      {"mud_density = 1200.0", "mud_density = 9000.0", "well.mud_density", "float"},
      {"mud_density = 1200.0", "mud_density = -1", "well.mud_density", ">= 0"},
      {"mud_density = 1200.0", "mud_densty = 1200.0", "well.mud_densty", "unknown key"},
      {"[wall]\nmu = 0.25\nomega0 = 0.55\n", "", "wall", "missing"},
      {"contact_od = 0.16", "contact_od = 0.1", "string.section[0].contact_od", ">= od"},
      {"mass_per_length = 30.0", "mass_per_length = 0", "string.section[0].mass_per_length", "> 0"},
      {"contact_od = 0.16", "contact_od = 0.16\nwall_normal_force = 10", "string.section[0].wall_normal_force", "not with a [well]"},
      {"length = 1000.0\nod = 0.127\nid = 0.1086\nshear_modulus = 79.3e9\ndensity = 7850.0\nmass_per_length = 30.0\ncontact_od = 0.16",
       "elements = 10\nstiffness = 1e5\ninertia = 3.0", "string.section[0].length", "needs every section's geometry"},
      {"shear_modulus = 79.3e9", "shear_modulus = 79.3e9\nyoungs_modulus = 206e9", "string.section[0].youngs_modulus", "not both"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(replace(kWell, c.from, c.to));
    INFO("case: '" << c.from << "' -> '" << c.to << "': " << msg);
    CHECK(msg.find(c.key) != std::string::npos);
    CHECK(msg.find(c.why) != std::string::npos);
  }
  // E and Poisson's ratio give G = E / (2 (1 + nu)) = 206e9 / 2.6 = 79.23e9 Pa.
  const Model m = test::model_from_text(replace(kWell, "shear_modulus = 79.3e9", "youngs_modulus = 206e9"));
  const double ip = std::numbers::pi / 32 * (std::pow(0.127, 4) - std::pow(0.1086, 4));
  CHECK(m.k[0] == Approx(206e9 / 2.6 * ip / 100.0));
}

TEST_CASE("at_bit_depth cuts or extends the string at the top, following the survey",
          "[plant][torque_drag]") {
  const WellConfig w = well_of(kWell);
  // Deeper: 1400 m of string, the top section 1400 m, 14 elements of 100 m.
  const WellConfig deep = at_bit_depth(w, 1400);
  CHECK(deep.string_length() == Approx(1400));
  const Model md = build_model(deep);
  CHECK(md.elements() == 14);
  CHECK(md.k[0] == Approx(build_model(w).k[0]));  // same element length, same stiffness
  CHECK(md.c[0] == Approx(build_model(w).c[0]));
  // The bottom elements now lie on the tangent down to 1400 m: same N as above per element.
  CHECK(md.nominal.wall_normal[13] == Approx(12461.32).epsilon(1e-6));
  // Shallower: 620 m, 6 elements of 103.3 m; the bit at 620 m is on the tangent (500+).
  const Model ms = build_model(at_bit_depth(w, 620));
  CHECK(ms.elements() == 6);
  CHECK(ms.string_length == Approx(620));
  CHECK(ms.nominal.wall_normal[5] == Approx(249.2263 * 620.0 / 6 * 0.5).epsilon(1e-6));
  // Past the survey, or nothing left: refused, naming what.
  try {
    at_bit_depth(w, 1600);
    FAIL("no error past the survey");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("well.survey") != std::string::npos);
  }
  CHECK_THROWS_AS(at_bit_depth(w, 0), InputError);
}

TEST_CASE("well_at_depth: a geometric top section follows at_bit_depth, a lumped one whole elements",
          "[plant][torque_drag][depth]") {
  // The model bank's depth function (depth.hpp) on a survey well: the exact depth, the survey
  // followed (the same model as build_model(at_bit_depth(..))).
  const WellConfig w = well_of(kWell);
  const auto at = well_at_depth(w);
  CHECK(at->own_depth() == Approx(w.string_length()));
  const Model m = at->at(1400);
  CHECK(m.string_length == Approx(1400));
  CHECK(m.elements() == build_model(at_bit_depth(w, 1400)).elements());
  CHECK(m.nominal.wall_normal[13] == Approx(12461.32).epsilon(1e-6));
  // The thesis preset (lumped): the drill pipe's 28 m elements, whole.
  const ConfigDoc doc =
      ConfigDoc::load(std::string(STICKSLIP_SOURCE_DIR) + "/config/thesis-1200m.toml");
  const auto v = well_at_depth(load_well_config(doc.root()));
  CHECK(v->own_depth() == Approx(1204));
  CHECK(v->at(1400).string_length == Approx(1204 + 7 * 28.0));
}
