// Bad config: every missing, non-numeric or non-physical value is refused, naming the key.
#include <catch2/catch.hpp>

#include "helpers.hpp"
#include "stickslip/common/error.hpp"

using namespace stickslip;

namespace {
const std::string kBase = R"(
[string]
element_length = 28.0
[[string.section]]
length = 948.0
od = 0.127
id = 0.1086
shear_modulus = 79.3e9
density = 7850.0
[bit]
mu = 0.1
weight_on_bit = 150000.0
radius = 0.1
omega0 = 0.55
p = 1.5
[top_drive]
model = "ideal"
slew_limit = 10.0
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

// Returns the error message, or "" if the config loaded.
std::string error_of(const std::string& text) {
  try {
    test::model_from_text(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("the base config is valid", "[plant][config]") { CHECK(error_of(kBase).empty()); }

TEST_CASE("bad values are refused naming the key and why", "[plant][config]") {
  struct Case {
    std::string from, to, key, why;
  };
  const std::vector<Case> cases = {
      {"length = 948.0", "length = -948.0", "string.section[0].length", "> 0"},
      {"length = 948.0", "length = 10.0", "string.section[0].length", "no elements"},
      {"id = 0.1086", "id = 0.2", "string.section[0].id", "< od"},
      {"od = 0.127", "od = \"thick\"", "string.section[0].od", "number"},
      {"density = 7850.0\n", "", "string.section[0].density", "missing"},
      {"shear_modulus = 79.3e9", "shear_modulus = nan", "string.section[0].shear_modulus",
       "finite"},
      {"omega0 = 0.55", "omega0 = 0.0", "bit.omega0", "> 0"},
      {"omega0 = 0.55", "omega0 = inf", "bit.omega0", "finite"},
      {"mu = 0.1", "mu = -0.1", "bit.mu", ">= 0"},
      {"model = \"ideal\"", "model = \"magic\"", "top_drive.model", "one of"},
      {"slew_limit = 10.0", "slew_limit = 0", "top_drive.slew_limit", "> 0"},
      {"slew_limit = 10.0", "slew_lmit = 10.0", "top_drive.slew_lmit", "unknown key"},
      {"element_length = 28.0", "element_length = -1", "string.element_length", "> 0"},
      {"[top_drive]\nmodel = \"ideal\"\nslew_limit = 10.0\n", "", "top_drive", "missing"},
      {"[bit]", "[bit]\nradius2 = 1", "bit.radius2", "unknown key"},
      {"length = 948.0", "length = 948.0\nstiffness = 1.0", "string.section[0]", "not both"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(replace(kBase, c.from, c.to));
    INFO("case: '" << c.from << "' -> '" << c.to << "': " << msg);
    CHECK(msg.find(c.key) != std::string::npos);
    CHECK(msg.find(c.why) != std::string::npos);
  }
}

TEST_CASE("a config without sections or with a syntax error is refused", "[plant][config]") {
  CHECK(error_of("[string]\n[bit]\n[top_drive]\n").find("string.section") != std::string::npos);
  const std::string syntax = error_of("[string\n");
  CHECK(syntax.find("test.toml:") != std::string::npos);
  CHECK(syntax.find("TOML syntax") != std::string::npos);
}

TEST_CASE("a friction law that is not finite is refused", "[plant][config]") {
  // omega1 negative would be non-physical: refused as not > 0.
  const std::string msg = error_of(replace(kBase, "p = 1.5", "p = 1.5\nomega1 = -3"));
  CHECK(msg.find("bit.omega1") != std::string::npos);
}

TEST_CASE("derived values that overflow are refused (fuzz KI-6..8)", "[plant][config]") {
  // KI-6: default PI gains from a huge inertia
  CHECK(error_of(replace(kBase, "slew_limit = 10.0", "slew_limit = 10.0\ninertia = 1e308"))
            .find("top_drive.inertia") != std::string::npos);
  // KI-7: geometry whose stiffness overflows or underflows
  CHECK(error_of(replace(replace(kBase, "od = 0.127", "od = 1e100"), "shear_modulus = 79.3e9",
                         "shear_modulus = 1e300"))
            .find("string.section[0].od") != std::string::npos);
  CHECK(error_of(replace(replace(kBase, "od = 0.127", "od = 1e-90"), "id = 0.1086", "id = 0"))
            .find("string.section[0].od") != std::string::npos);
  // KI-8: an element count far past the limit is refused before anything is built
  CHECK(error_of(replace(kBase, "length = 948.0", "length = 1e9"))
            .find("more than 10000 elements") != std::string::npos);
}
