// stickslip: offline tools for the stick-slip controller (simulation, linearization,
// commissioning, evaluation, benchmarks). `stickslip --help` lists the subcommands.
#include <cstdio>
#include <vector>

#include "command.hpp"
#include "stickslip/common/error.hpp"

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
  stickslip::cli::setup_all(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const stickslip::InputError& e) {
    std::fprintf(stderr, "stickslip: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stickslip: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
