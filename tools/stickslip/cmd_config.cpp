// `stickslip config controllers FILE`: the effective controller settings of a controllers file,
// its base chain resolved (`base = "..."`, docs/controllers.md "Settings") and every default
// filled in, as one TOML file that loads to the same settings.
#include <cstdio>

#include "command.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/factory.hpp"

namespace stickslip::cli {
namespace {

void run(const std::string& file) {
  const ConfigDoc doc = ConfigDoc::load_layered(file);
  const control::ControllerSettings s = control::load_controller_settings(doc.root());
  std::printf("# effective controller settings of %s\n# layers:", file.c_str());
  for (std::size_t i = 0; i < doc.layers().size(); ++i)
    std::printf("%s %s", i ? " over" : "", doc.layers()[i].c_str());
  std::printf("\n%s", control::controller_settings_toml(s).c_str());
}

void setup(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto* sub = group(app, "config", "configuration files: their effective settings")
                  ->add_subcommand("controllers", "print a controllers file's effective settings (bases resolved, defaults filled in)");
  sub->add_option("FILE", *file, "controller settings (TOML), e.g. config/controllers-deviated-3000m.toml")
      ->required()
      ->check(CLI::ExistingFile);
  sub->footer(
      "Examples:\n"
      "  stickslip config controllers config/controllers-deviated-3000m.toml\n"
      "  diff <(stickslip config controllers config/controllers.toml) "
      "<(stickslip config controllers config/controllers-tuned-thesis-1200m.toml)");
  sub->callback([file] { run(*file); });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
