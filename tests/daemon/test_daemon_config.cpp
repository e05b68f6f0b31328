// stickslipd's config: config/stickslipd.toml (the rig and daemon settings) and what is derived
// for the well given on the command line (daemon/well_inputs.hpp). The shipped file loads for
// every preset well, every bad value is refused with the key's name, the keys that moved to the
// command line are refused naming what replaced them, the controllers, the default law and the
// guard's baseline come from the artifact where commissioning wrote them, and a missing or
// stale artifact is refused naming the command that makes it.
#include <catch2/catch.hpp>
#include <algorithm>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/well_inputs.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/proto/controller_names.hpp"
#include "stickslip/proto/rig_messages.hpp"

using namespace stickslip;
namespace fs = std::filesystem;

namespace {
const fs::path kConfigDir = STICKSLIP_CONFIG_DIR;
const fs::path kShipped = kConfigDir / "stickslipd.toml";

// A directory for one test case's files, empty at the start.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("stickslip_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The well alone: an artifact directory without controllers.toml or closed_loop.json (what
// load_daemon_config reads of it; the reduced model is load_well_artifact's).
daemon::WellInputs well_only(const std::string& well) {
  return {kConfigDir / (well + ".toml"), fresh_dir("artifact_" + well), {}};
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The shipped file with `from` replaced by `to`, in the temp dir (with config/controllers.toml
// given, as it is no longer beside it).
fs::path variant(const std::string& from, const std::string& to) {
  std::string text = read(kShipped);
  if (!from.empty()) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  }
  const auto p = fs::temp_directory_path() / "stickslip_test_stickslipd.toml";
  write_file_atomic(p, text);
  return p;
}

daemon::WellInputs thesis_with_controllers() {
  daemon::WellInputs w = well_only("thesis-1200m");
  w.controllers = kConfigDir / "controllers.toml";
  return w;
}

daemon::DaemonConfig load_variant(const std::string& from, const std::string& to) {
  return daemon::load_daemon_config(variant(from, to), thesis_with_controllers());
}

std::string error_of(const std::string& from, const std::string& to) {
  try {
    load_variant(from, to);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("controller names: the factory builds exactly the controllers the bus can name",
          "[config]") {
  std::vector<std::string> made = control::controller_names(), bus = proto::controller_names();
  std::sort(made.begin(), made.end());
  std::sort(bus.begin(), bus.end());
  CHECK(made == bus);
}

TEST_CASE("daemon config: the shipped file loads with its documented values", "[config]") {
  const daemon::DaemonConfig c = daemon::load_daemon_config(kShipped, well_only("thesis-1200m"));
  CHECK(c.interface_name == "vcan0");
  CHECK(c.budget == Approx(0.010));
  CHECK(c.period() == Approx(0.020));
  CHECK(c.phase_lock);
  CHECK(c.phase.margin_ns == 2500000);
  CHECK(c.max_bit_variance_growth == 25.0);
  CHECK_FALSE(load_variant("phase_lock = true", "phase_lock = false").phase_lock);
  // The speed guard: issue 31's rule.
  CHECK(c.guard.min_target == 2.0);
  CHECK(c.guard.low_fraction == 0.2);
  CHECK(c.guard.high_margin == 5.0);
  CHECK(c.guard.high_fraction == 0.5);
  CHECK(c.guard.hold == 1.0);
  // Without the artifact's controllers: config/controllers.toml beside it, derived for the well;
  // its default law (the NMPC) and, without a tuned baseline, the one default baseline.
  CHECK(c.controllers == kConfigDir / "controllers.toml");
  CHECK_THAT(c.controllers_why, Catch::Contains("derived for the well"));
  CHECK(c.controller == static_cast<int>(proto::ControllerKind::Nmpc));
  CHECK(c.baseline == proto::controller_kind(daemon::kDefaultBaseline));
  CHECK(c.baseline == static_cast<int>(proto::ControllerKind::Impedance));
  CHECK_THAT(c.baseline_from, Catch::Contains("default"));
  // stickslipd.toml may set both.
  const daemon::DaemonConfig set =
      load_variant("[controller]\n", "[controller]\nbaseline = \"stiff-pi\"\ndefault = \"softspeed\"\n");
  CHECK(set.baseline == static_cast<int>(proto::ControllerKind::StiffPi));
  CHECK(set.controller == static_cast<int>(proto::ControllerKind::Softspeed));
  CHECK_THAT(set.baseline_from, Catch::Contains("controller.baseline"));
  CHECK_THAT(set.controller_from, Catch::Contains("controller.default"));
}

TEST_CASE("daemon config: bad values are refused naming the key", "[config]") {
  const std::string margin = error_of("phase_margin_ms = 2.5", "phase_margin_ms = 12.0");  // beyond the budget
  CHECK_THAT(margin, Catch::Contains("daemon.phase_margin_ms"));
  CHECK_THAT(error_of("phase_margin_ms = 2.5", "phase_margin_ms = -1"), Catch::Contains("daemon.phase_margin_ms"));
  CHECK_THAT(error_of("phase_lock = true", "phase_lock = 3"), Catch::Contains("daemon.phase_lock"));
  CHECK_THAT(error_of("budget_ms = 10.0", "budget_ms = 25.0"), Catch::Contains("daemon.budget_ms"));
  CHECK_THAT(error_of("[daemon]", "[daemon]\nbudget_msec = 3"), Catch::Contains("daemon.budget_msec"));
  CHECK_THAT(error_of("slew = 10.0", "slew = 0"), Catch::Contains("limits.slew"));
  CHECK_THAT(error_of("max_bit_variance_growth = 25.0", "max_bit_variance_growth = 0.5"),
             Catch::Contains("controller.max_bit_variance_growth"));
  // The speed guard's settings, and its baseline: a law, never the optimizer it leaves.
  CHECK_THAT(error_of("[controller]\n", "[controller]\nbaseline = \"nmpc\"\n"), Catch::Contains("controller.baseline"));
  CHECK_THAT(error_of("[controller]\n", "[controller]\ndefault = \"pid\"\n"), Catch::Contains("controller.default"));
  CHECK_THAT(error_of("low_fraction = 0.2", "low_fraction = 1.5"), Catch::Contains("guard.low_fraction"));
  CHECK_THAT(error_of("\nhold_s = 1.0", "\nhold_s = 0.01"), Catch::Contains("guard.hold_s"));
  CHECK_THAT(error_of("min_target = 2.0", "min_target = 0"), Catch::Contains("guard.min_target"));
  CHECK_THAT(error_of("high_margin = 5.0", "high_margin = -5"), Catch::Contains("guard.high_margin"));
  CHECK_THAT(error_of("[guard]", "[guard]\nhold = 1"), Catch::Contains("guard.hold"));
  // The old absolute bound is refused with what replaced it, not silently ignored.
  const std::string old = error_of("max_bit_variance_growth = 25.0", "max_bit_variance = 25.0");
  CHECK_THAT(old, Catch::Contains("controller.max_bit_variance") && Catch::Contains("max_bit_variance_growth"));
}

// A stickslipd.toml of before (one per well) is refused, each key naming what replaced it.
TEST_CASE("daemon config: the well's keys of an old file are refused naming the command line", "[config]") {
  const std::string well = error_of("[bus]", "well = \"thesis-1200m.toml\"\n[bus]");
  CHECK_THAT(well, Catch::Contains("well") && Catch::Contains("stickslipd --well WELL") &&
                       Catch::Contains("Bring up a well"));
  CHECK_THAT(error_of("[bus]", "artifact = \"../out/commission/thesis-1200m\"\n[bus]"),
             Catch::Contains("artifact") && Catch::Contains("stickslipd --artifact DIR"));
  CHECK_THAT(error_of("[bus]", "controllers = \"controllers.toml\"\n[bus]"),
             Catch::Contains("controllers") && Catch::Contains("the artifact's controllers.toml"));
}

// The controllers' settings are derived for the well given (control/well_settings.hpp) from the
// well file alone: the field well (PI drive, T1 3.78 s) gets torque_pause and a longer horizon
// than the thesis well, the deviated well (T1 4.74 s) a longer one still, from the same
// controllers.toml and the same stickslipd.toml.
TEST_CASE("daemon config: the controllers' settings are derived for the well given", "[config]") {
  const daemon::DaemonConfig field = daemon::load_daemon_config(kShipped, well_only("field-1200m"));
  const daemon::DaemonConfig thesis = daemon::load_daemon_config(kShipped, well_only("thesis-1200m"));
  const daemon::DaemonConfig deviated = daemon::load_daemon_config(kShipped, well_only("deviated-3000m"));
  CHECK(field.well == kConfigDir / "field-1200m.toml");
  CHECK(field.artifact.filename() == "reduced_model.toml");
  CHECK(field.controllers == kConfigDir / "controllers.toml");
  CHECK(field.settings.nmpc.torque_pause);
  CHECK_FALSE(thesis.settings.nmpc.torque_pause);
  CHECK(field.settings.nmpc.blocks.back() > 2.0 * thesis.settings.nmpc.blocks.back());
  CHECK(field.limits.torque_max == field.settings.torque_max);
  CHECK(thesis.settings.nmpc.blocks == std::vector<double>{0.1, 0.1, 0.2, 0.6, 1.4});  // the reference well's
  // The deviated well (T1 4.735 s) the longest horizon: the reference's 1.4 s scaled by T1.
  CHECK(deviated.settings.nmpc.blocks.back() == Approx(1.4 * 4.735 / 1.789).epsilon(1e-3));
  CHECK(deviated.settings.nmpc.blocks.back() > field.settings.nmpc.blocks.back());
  // The same as `stickslip eval` derives for each well from config/controllers.toml.
  for (const auto* c : {&field, &deviated}) {
    const ConfigDoc wdoc = ConfigDoc::load(c->well);
    const control::ControllerSettings eval = control::load_well_settings(
        kConfigDir / "controllers.toml", plant::load_checked_well(wdoc.root()).figures).settings;
    CHECK(control::controller_settings_toml(c->settings) == control::controller_settings_toml(eval));
  }
}

// A torque limit below the well's steady torque is refused when stickslipd loads it, naming both.
TEST_CASE("daemon config: a torque limit below the well's steady torque is refused", "[config]") {
  const fs::path dir = fresh_dir("torque_limit");
  write_file_atomic(dir / "controllers.toml",
                    "base = \"" + (kConfigDir / "controllers.toml").string() + "\"\n[controller]\ntorque_max = 6000.0\n");
  daemon::WellInputs w = well_only("deviated-3000m");
  w.controllers = dir / "controllers.toml";
  std::string e;
  try {
    daemon::load_daemon_config(kShipped, w);
  } catch (const InputError& x) {
    e = x.what();
  }
  CHECK_THAT(e, Catch::Contains("controller.torque_max") && Catch::Contains("6000") &&
                    Catch::Contains("steady torque 15.") && Catch::Contains("deviated-3000m"));
  fs::remove_all(dir);
}

// What `stickslip commission` writes beside the reduced model decides the controllers, the default
// law and the guard's baseline: the artifact's controllers.toml (here the deviated well's derived
// settings with a tuned impedance law and default_law = impedance, as when a tuned baseline beat
// the NMPC) and closed_loop.json's best tuned guard law (linear-mpc's lower objective is not one:
// the guard hands over to a law of the tick). stickslipd.toml and --controllers override them.
TEST_CASE("daemon config: the controllers, default law and guard baseline come from the artifact", "[config]") {
  daemon::WellInputs w = well_only("deviated-3000m");
  const ConfigDoc wdoc = ConfigDoc::load(w.well);
  control::ControllerSettings tuned = control::load_well_settings(
      kConfigDir / "controllers.toml", plant::load_checked_well(wdoc.root()).figures).settings;
  tuned.impedance.alpha = 0.62;
  tuned.default_law = "impedance";
  write_file_atomic(w.artifact / daemon::kArtifactControllers, control::controller_settings_toml(tuned));
  write_file_atomic(w.artifact / daemon::kClosedLoopJson,
                    R"({"well": "deviated-3000m", "default_law": "impedance", "searches": [
                      {"controller": "nmpc", "evaluations": 85, "objective_shipped": 3.0, "objective_tuned": 2.5},
                      {"controller": "softspeed", "evaluations": 85, "objective_shipped": 4.0, "objective_tuned": 1.9},
                      {"controller": "impedance", "evaluations": 85, "objective_shipped": 2.0, "objective_tuned": 1.7},
                      {"controller": "linear-mpc", "evaluations": 85, "objective_shipped": 2.2, "objective_tuned": 1.2}],
                      "runs": []})");
  const daemon::DaemonConfig c = daemon::load_daemon_config(kShipped, w);
  CHECK(c.controllers == w.artifact / "controllers.toml");
  CHECK_THAT(c.controllers_why, Catch::Contains("the artifact's"));
  CHECK(c.settings.impedance.alpha == 0.62);
  CHECK(c.controller == static_cast<int>(proto::ControllerKind::Impedance));
  CHECK_THAT(c.controller_from, Catch::Contains("default_law") && Catch::Contains("controllers.toml"));
  CHECK(c.baseline == static_cast<int>(proto::ControllerKind::Impedance));
  CHECK_THAT(c.baseline_from, Catch::Contains("closed_loop.json") && Catch::Contains("1.7"));
  // softspeed tuned better: it is the guard's baseline.
  write_file_atomic(w.artifact / daemon::kClosedLoopJson,
                    R"({"searches": [{"controller": "impedance", "objective_tuned": 1.7},
                                     {"controller": "softspeed", "objective_tuned": 1.5}]})");
  CHECK(daemon::load_daemon_config(kShipped, w).baseline == static_cast<int>(proto::ControllerKind::Softspeed));
  // --controllers: that file, derived for the well; the artifact's baseline all the same.
  daemon::WellInputs given = w;
  given.controllers = kConfigDir / "controllers.toml";
  const daemon::DaemonConfig g = daemon::load_daemon_config(kShipped, given);
  CHECK(g.controllers == kConfigDir / "controllers.toml");
  CHECK(g.controller == static_cast<int>(proto::ControllerKind::Nmpc));
  CHECK(g.settings.impedance.alpha != 0.62);
  // A closed_loop.json that does not parse is refused, naming it.
  write_file_atomic(w.artifact / daemon::kClosedLoopJson, "{\"searches\": [");
  CHECK_THROWS_WITH(daemon::load_daemon_config(kShipped, w), Catch::Contains("closed_loop.json"));
  fs::remove_all(w.artifact);
}

// The artifact is checked against the well as it is now (config hash): missing or commissioned
// for another well, it is refused naming `stickslip commission WELL --out DIR`.
TEST_CASE("daemon config: a missing or stale artifact is refused naming the command to run", "[config]") {
  const fs::path field = kConfigDir / "field-1200m.toml";
  const ConfigDoc fdoc = ConfigDoc::load(field);
  const plant::Model field_model = plant::load_model(fdoc.root());
  const fs::path missing = fs::temp_directory_path() / "stickslip_test_no_such_artifact";
  fs::remove_all(missing);
  const std::string command = "stickslip commission " + field.string() + " --out ";
  CHECK_THROWS_WITH(daemon::load_well_artifact({field, missing, {}}, field_model),
                    Catch::Contains("no commissioning artifact") && Catch::Contains(command + missing.string()));
  // The thesis well's artifact (the fixture's) for the field well: stale.
  const fs::path thesis_artifact = DAEMON_TEST_ARTIFACT;
  CHECK_THROWS_WITH(daemon::load_well_artifact({field, thesis_artifact, {}}, field_model),
                    Catch::Contains("config_hash") && Catch::Contains(command + thesis_artifact.string()));
  // And for its own well it loads.
  const fs::path thesis = kConfigDir / "thesis-1200m.toml";
  const ConfigDoc tdoc = ConfigDoc::load(thesis);
  CHECK(daemon::load_well_artifact({thesis, thesis_artifact, {}}, plant::load_model(tdoc.root())).nonlinear.order() > 0);
}
