// `stickslip config reference [--check FILE]`: the reference of every key of every config file,
// generated from the config reader's own calls. Each input file is loaded by each kind's real
// loader under a ConfigReadLog (common/config_reader.hpp); a file a loader accepts adds what
// that loader read of it: the key, the reader's type and range check, its default. The unit and
// meaning of each key come from config_keys.cpp, the formula of each key derived from the well
// from control::load_well_settings. A key read without a meaning, or a meaning no loader reads,
// fails the run: the reference cannot drift from the code (ctest `config_reference`).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "command.hpp"
#include "config_keys.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/control/well_settings.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/well_figures.hpp"
#include "stickslip/reduction/commission.hpp"
#include "stickslip/rig/rig.hpp"
#include "stickslip/rig/scenario.hpp"

namespace stickslip::cli {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = STICKSLIP_SOURCE_DIR;
const fs::path kReferenceWell = kSource / "config/thesis-1200m.toml";

// One kind of config file and its loaders, as the programs that read it call them.
struct Kind {
  std::string name, title, programs;
  std::function<void(const fs::path&)> load;
};

void load_well(const fs::path& f) {
  const ConfigDoc doc = ConfigDoc::load(f);
  plant::load_checked_well(doc.root());
  plant::load_sim_options(doc.root());
  reduction::read_commission_table(doc.root());
}

plant::WellFigures reference_figures() {
  const ConfigDoc doc = ConfigDoc::load(kReferenceWell);
  return plant::load_checked_well(doc.root()).figures;
}

void load_controllers(const fs::path& f) {
  const ConfigDoc doc = ConfigDoc::load_layered(f);
  control::load_well_settings(doc.root(), reference_figures());
}

void load_stickslipd(const fs::path& f) {
  // The well and controllers it is loaded for only complete the call; their reads are theirs
  // (collect keeps the reads of the file under test only).
  daemon::WellInputs w{kReferenceWell, kSource / "no-artifact", kSource / "config/controllers.toml"};
  daemon::load_daemon_config(f, w);
}

void load_plant_sim(const fs::path& f) { rig::load_plant_sim_config(ConfigDoc::load(f).root()); }
void load_scenario(const fs::path& f) { rig::load_scenario(f); }

std::vector<Kind> kinds() {
  return {
      {"well", "The well file (config/WELL.toml)",
       "plant_sim --well, stickslipd --well, every `stickslip` command's CONFIG", load_well},
      {"controllers", "The controllers file (config/controllers.toml, an artifact's controllers.toml)",
       "stickslipd, `stickslip eval/hil/tune --controllers`", load_controllers},
      {"stickslipd", "The daemon file (config/stickslipd.toml)", "stickslipd --config", load_stickslipd},
      {"plant_sim", "The plant simulator's file (config/plant_sim.toml)", "plant_sim --config", load_plant_sim},
      {"scenario", "A scenario (config/scenarios/*.toml)", "plant_sim --scenario, `stickslip hil`",
       load_scenario},
  };
}

std::vector<fs::path> default_inputs() {
  std::vector<fs::path> out;
  for (const char* dir : {"config", "config/scenarios", "tests/fuzz/corpus/config", "tests/control/data",
                          "tests/control/data/layering", "tests/system/data/every-key"})
    for (const auto& e : fs::directory_iterator(kSource / dir))
      if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

struct KindReads {
  std::vector<ConfigKeyRead> reads;
  std::vector<std::string> files;  // accepted
};

void merge(std::vector<ConfigKeyRead>& into, const std::vector<ConfigKeyRead>& add) {
  for (const ConfigKeyRead& r : add) {
    auto it = std::find_if(into.begin(), into.end(), [&](const auto& h) { return h.key == r.key; });
    if (it == into.end())
      into.push_back(r);
    else if (it->probe && !r.probe)
      *it = r;
    else if (!r.probe) {
      it->type_varies |= r.type_varies || r.type != it->type;
      it->default_varies |= r.default_varies || r.fallback != it->fallback;
    }
  }
}

// Each input through each kind's loaders; a file a loader refuses adds nothing to that kind.
std::map<std::string, KindReads> collect(const std::vector<Kind>& ks, const std::vector<fs::path>& files) {
  std::map<std::string, KindReads> out;
  for (const Kind& k : ks)
    for (const fs::path& f : files) {
      ConfigReadLog log;
      try {
        k.load(f);
      } catch (const std::exception&) {
        continue;
      }
      std::vector<ConfigKeyRead> own;  // this file's reads, not those of files it names
      for (const ConfigKeyRead& r : log.reads())
        if (r.file == f.string()) own.push_back(r);
      merge(out[k.name].reads, own);
      out[k.name].files.push_back(fs::relative(f, kSource).string());
    }
  return out;
}

// controllers key -> the formula that derives it from the well (on an empty controllers file).
std::map<std::string, std::string> derivation_formulas() {
  const ConfigDoc empty = ConfigDoc::parse("", "(empty controllers file)");
  std::map<std::string, std::string> out;
  for (const control::Derivation& d : control::load_well_settings(empty.root(), reference_figures()).derivations)
    out[d.key] = d.formula;
  return out;
}

std::string cell(std::string_view v) {
  std::string s(v);
  for (size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
  return s;
}

std::string default_text(const ConfigKeyRead& r, const std::string& formula) {
  if (!formula.empty()) return "derived: `" + formula + "`";
  if (r.required) return "required";
  if (r.default_varies) return "from other keys";
  if (!r.fallback.empty()) return "`" + r.fallback + "`";
  return "-";
}

struct Rendered {
  std::string text;
  std::vector<std::string> problems;
};

Rendered render(const std::vector<Kind>& ks, const std::map<std::string, KindReads>& reads) {
  const auto formulas = derivation_formulas();
  std::ostringstream o;
  std::vector<std::string> problems;
  o << "# Configuration reference\n\n"
       "Every key of every config file: generated by `stickslip config reference` from the config\n"
       "reader's own calls (each shipped and test config loaded by the loaders of the programs that\n"
       "read it), the units and meanings from tools/stickslip/config_keys.cpp. Do not edit by hand:\n"
       "`build/tools/stickslip config reference > docs/reference/config.md`; ctest `config_reference`\n"
       "fails when this file, the loaders or the meanings drift apart.\n\n"
       "Type is the check the reader applies (a value outside it is refused at load, naming the key\n"
       "and the file and line it was set in); unknown keys are refused as typos. Default \"derived\"\n"
       "is a formula of the well's figures (`stickslip config controllers --well W` prints each\n"
       "value with the figure it came from); \"-\" is a key read only when given, its meaning says\n"
       "what holds without it. Array rows are written `[]` (string.section[].length: every\n"
       "`[[string.section]]`).\n";
  for (const Kind& k : ks) {
    auto it = reads.find(k.name);
    o << "\n## " << k.title << "\n\nRead by: " << k.programs << ".";
    if (it == reads.end()) {
      problems.push_back(k.name + ": no input file was accepted by its loaders");
      continue;
    }
    o << " From " << it->second.files.size() << " files.\n\n"
      << "| key | type | default | unit | meaning |\n|---|---|---|---|---|\n";
    for (const ConfigKeyRead& r : it->second.reads) {
      const KeyMeaning* m = key_meaning(k.name, r.key);
      if (!m) problems.push_back(k.name + ": `" + r.key + "` is read but has no meaning in config_keys.cpp");
      auto f = k.name == "controllers" ? formulas.find(r.key) : formulas.end();
      const std::string type = r.probe         ? "(presence tested)"
                               : r.type_varies ? r.type + " (bounds follow other keys)"
                                               : r.type;
      o << "| `" << r.key << "` | " << cell(type) << " | "
        << cell(default_text(r, f == formulas.end() ? "" : f->second)) << " | "
        << (m ? cell(m->unit) : "") << " | " << (m ? cell(m->meaning) : "") << " |\n";
    }
    for (const KeyMeaning& m : key_meanings()) {
      if (m.kind != k.name) continue;
      const auto& rs = it->second.reads;
      if (std::none_of(rs.begin(), rs.end(), [&](const auto& r) { return r.key == m.key; }))
        problems.push_back(k.name + ": `" + std::string(m.key) +
                           "` has a meaning in config_keys.cpp but no loader reads it from the inputs");
    }
  }
  return {o.str(), problems};
}

struct Args {
  std::string check;
  std::vector<std::string> inputs;
};

int run(const Args& a) {
  std::vector<fs::path> files;
  for (const auto& f : a.inputs) files.emplace_back(fs::absolute(f));
  if (files.empty()) files = default_inputs();
  const auto ks = kinds();
  const Rendered r = render(ks, collect(ks, files));
  for (const auto& p : r.problems) std::fprintf(stderr, "config reference: %s\n", p.c_str());
  if (a.check.empty()) {
    std::fputs(r.text.c_str(), stdout);
    return r.problems.empty() ? 0 : 1;
  }
  std::ifstream in(a.check, std::ios::binary);
  if (!in) throw InputError(a.check, "cannot open the committed reference");
  std::ostringstream have;
  have << in.rdbuf();
  if (have.str() != r.text) {
    std::fprintf(stderr,
                 "config reference: %s differs from what the loaders read today; regenerate it:\n"
                 "  build/tools/stickslip config reference > %s\n",
                 a.check.c_str(), a.check.c_str());
    return 1;
  }
  if (!r.problems.empty()) return 1;
  std::printf("config reference: %s matches the loaders (%zu problems)\n", a.check.c_str(), r.problems.size());
  return 0;
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = group(app, "config", "configuration files: their effective settings")
                  ->add_subcommand("reference", "print the reference of every config file's keys (markdown), from the loaders' own reads");
  sub->add_option("--check", a->check, "compare with this committed reference instead of printing; exit 1 on any difference")
      ->check(CLI::ExistingFile);
  sub->add_option("--inputs", a->inputs, "config files to load (default: config/, config/scenarios/, the test configs)")
      ->check(CLI::ExistingFile);
  sub->footer(
      "Exit status 1 when a key read has no meaning in tools/stickslip/config_keys.cpp, a meaning\n"
      "names a key no loader reads, or (--check) the file differs.\n"
      "Examples:\n"
      "  stickslip config reference > docs/reference/config.md\n"
      "  stickslip config reference --check docs/reference/config.md\n"
      "  stickslip config reference --inputs config/thesis-1200m.toml my-well.toml | less");
  sub->callback([a] {
    const int rc = run(*a);
    if (rc) throw CLI::RuntimeError(rc);
  });
}

STICKSLIP_COMMAND(setup);
}  // namespace
}  // namespace stickslip::cli
