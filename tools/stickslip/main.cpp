// stickslip: offline tools for the stick-slip controller (simulation, linearization,
// commissioning, evaluation, benchmarks). `stickslip --help` lists the subcommands.
#include <cstdio>
#include <vector>

#include "command.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::cli {
namespace {
std::vector<Setup>& registry() {
  static std::vector<Setup> r;
  return r;
}
}  // namespace
int register_command(Setup setup) {
  registry().push_back(setup);
  return 0;
}
void setup_all(CLI::App& app) {
  for (Setup s : registry()) s(app);
}
}  // namespace stickslip::cli

int main(int argc, char** argv) {
  CLI::App app{"stickslip " STICKSLIP_VERSION
               ": drill-string stick-slip plant, commissioning and controllers"};
  app.require_subcommand(1);
  app.set_version_flag("--version", STICKSLIP_VERSION);
  app.footer(
      "`stickslip COMMAND --help` has each command's options and examples. From the repository root:\n"
      "  build/tools/stickslip sim config/thesis-1200m.toml --top-drive-speed 7 --duration 60 --csv out.csv\n"
      "  build/tools/stickslip commission config/thesis-1200m.toml --out out/commission/thesis-1200m\n"
      "  build/tools/stickslip eval config/thesis-1200m.toml --artifact out/commission/thesis-1200m\n"
      "  build/tools/stickslip hil config/scenarios/step-7-10.toml --controller nmpc --bin-dir build/bin");
  stickslip::cli::setup_all(app);
  int rc = 0;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const stickslip::RefusedWell& e) {
    std::fprintf(stderr, "stickslip: error: %s\n", e.what());
    rc = stickslip::kRefusedWellStatus;
  } catch (const stickslip::InputError& e) {
    std::fprintf(stderr, "stickslip: error: %s\n", e.what());
    rc = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stickslip: error: %s\n", e.what());
    rc = 1;
  }
  // CVODE's messages, caught by the plant library, once at the end.
  if (const std::string note = stickslip::plant::integrator_note(); !note.empty())
    std::fprintf(stderr, "stickslip: note: %s\n", note.c_str());
  return rc;
}
