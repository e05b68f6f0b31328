// `stickslip config controllers [FILE] [--well W]`: the effective controller settings of a
// controllers file, its base chain resolved (`base = "..."`, docs/controllers.md "Settings") and
// every default filled in, as one TOML file that loads to the same settings. With --well, the
// settings for that well: every key the file leaves out derived from the well's figures, each
// with its formula and source, and the whole checked against the well
// (control/well_settings.hpp).
#include <cstdio>

#include "command.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/control/factory.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/plant/well_figures.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  std::string file = std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml";
  std::string well;
};

void run(const Args& a) {
  // Everything is loaded and checked before the first line is printed: a refused file prints
  // its error only.
  const ConfigDoc doc = ConfigDoc::load_layered(a.file);
  std::string layers;
  for (std::size_t i = 0; i < doc.layers().size(); ++i) layers += (i ? " over " : " ") + doc.layers()[i];
  if (a.well.empty()) {
    const std::string text = control::controller_settings_toml(control::load_controller_settings(doc.root()));
    std::printf("# effective controller settings of %s\n# layers:%s\n%s", a.file.c_str(), layers.c_str(), text.c_str());
    return;
  }
  const ConfigDoc wdoc = ConfigDoc::load(a.well);
  const plant::CheckedWell w = plant::load_checked_well(wdoc.root());
  const control::WellSettings ws = control::load_well_settings(doc.root(), w.figures);
  std::printf("# effective controller settings of %s\n# layers:%s\n", a.file.c_str(), layers.c_str());
  std::printf("# for the well %s\n# derived from the well (a key the file gives overrides its formula):\n",
              a.well.c_str());
  std::string text = control::derivations_text(ws, w.figures);
  for (std::size_t p = 0, q; p < text.size(); p = q + 1) {
    q = text.find('\n', p);
    std::printf("# %s\n", text.substr(p, q - p).c_str());
  }
  std::printf("\n%s", control::controller_settings_toml(ws.settings).c_str());
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = group(app, "config", "configuration files: their effective settings")
                  ->add_subcommand("controllers", "print a controllers file's effective settings (bases resolved, defaults filled in, derived for a well)");
  sub->add_option("FILE", a->file, "controller settings (TOML); default config/controllers.toml")
      ->check(CLI::ExistingFile);
  sub->add_option("--well", a->well, "the well (TOML): derive the keys the file leaves out, check the rest")
      ->check(CLI::ExistingFile);
  sub->footer(
      "Examples:\n"
      "  stickslip config controllers --well config/deviated-3000m.toml\n"
      "  stickslip config controllers config/controllers-tuned-thesis-1200m.toml --well config/thesis-1200m.toml\n"
      "  diff <(stickslip config controllers --well config/thesis-1200m.toml) "
      "<(stickslip config controllers --well config/field-1200m.toml)");
  sub->callback([a] { run(*a); });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
