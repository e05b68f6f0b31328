#include "stickslip/model/bank.hpp"

#include <cstdio>
#include <sstream>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"

#include "model_file.hpp"

namespace stickslip::model {

namespace fs = std::filesystem;

bool has_bank(const fs::path& dir) { return fs::is_regular_file(dir / kBankFileName); }

std::string bank_text(const Bank& b) {
  std::ostringstream o;
  o.precision(17);
  o << "# stickslip model bank over bit depth, written by `stickslip commission --depths`.\n"
       "# One artifact per depth; each is tied to the well config at its depth by its hash.\n";
  o << "format = " << b.format << "\nconfig_name = \"" << b.config_name << "\"\nconfig_hash = \""
    << b.config_hash << "\"\nown_depth = " << b.own_depth << "\n";
  for (const BankEntry& e : b.models) {
    o << "\n[[model]]\ndepth = " << e.depth << "\ndir = \"" << e.dir << "\"\nconfig_hash = \""
      << e.config_hash << "\"\norder = " << e.order << "\nperiod = " << e.period
      << "\nfit = " << e.fit << "\n";
  }
  return o.str();
}

Bank parse_bank(const std::string& text, const std::string& src, const std::string& expected) {
  const ConfigDoc doc = ConfigDoc::parse(text, src);
  const ConfigTable root = doc.root();
  Bank b;
  const detail::Head head =
      detail::read_head(root, {kBankFormat, expected, "bank", "stickslip commission --depths"});
  b.format = head.format;
  b.config_name = head.config_name;
  b.config_hash = head.config_hash;
  b.own_depth = root.positive("own_depth");
  const auto ms = root.tables("model");
  if (ms.empty()) root.fail("model", "missing: a bank has at least one [[model]]");
  for (const ConfigTable& t : ms) {
    BankEntry e;
    e.depth = t.number_in("depth", 1.0, 1e5);
    e.dir = t.string("dir");
    if (e.dir.empty() || fs::path(e.dir).is_absolute() || e.dir.find("..") != std::string::npos)
      t.fail("dir", "'" + e.dir + "' must be a directory inside the bank's");
    e.config_hash = t.string("config_hash");
    e.order = static_cast<int>(t.integer_in("order", 1, 200));
    e.period = t.positive("period");
    e.fit = t.number("fit");
    t.reject_unknown();
    if (!b.models.empty() && !(e.depth > b.models.back().depth))
      t.fail("depth", "depths must ascend without repeats (" + std::to_string(e.depth) + " after " +
                          std::to_string(b.models.back().depth) + ")");
    b.models.push_back(e);
  }
  root.reject_unknown();
  return b;
}

Bank load_bank(const fs::path& dir, const std::string& expected) {
  const fs::path p = dir / kBankFileName;
  return parse_bank(detail::read_model_file(p, "cannot open the model bank's index"), p.string(),
                    expected);
}

fs::path member_path(const fs::path& dir, const BankEntry& e) {
  return dir / e.dir / kArtifactFileName;
}

}  // namespace stickslip::model
