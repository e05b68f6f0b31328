#pragma once
// Subcommands register themselves here; main() builds the CLI11 app from the registry, so a new
// subcommand is one new file in this folder.
#include <CLI/CLI.hpp>
#include <functional>

namespace stickslip::cli {

using Setup = void (*)(CLI::App& parent);
int register_command(Setup setup);
void setup_all(CLI::App& app);

// Shared options: an existing config file.
inline CLI::Option* add_config(CLI::App& sub, std::string& path) {
  return sub.add_option("CONFIG", path, "well config (TOML), e.g. config/thesis-1200m.toml")
      ->required()
      ->check(CLI::ExistingFile);
}

// A subcommand group (e.g. `bench`) shared by several files: the existing one, or a new one.
inline CLI::App* group(CLI::App& app, const std::string& name, const std::string& about) {
  for (CLI::App* s : app.get_subcommands({}))
    if (s->get_name() == name) return s;
  auto* g = app.add_subcommand(name, about);
  g->require_subcommand(1);
  return g;
}

}  // namespace stickslip::cli

#define STICKSLIP_COMMAND(fn) \
  [[maybe_unused]] static const int fn##_registered = ::stickslip::cli::register_command(fn)
