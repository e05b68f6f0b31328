// Layered config files: `base = "OTHER.toml"` and the file's keys over it
// (ConfigDoc::load_layered, config_reader.hpp).
#include <algorithm>
#include <toml++/toml.h>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"

namespace stickslip {

namespace {

namespace fs = std::filesystem;

constexpr const char* kBaseKey = "base";

// `over`'s keys into `base`: tables merged key by key, anything else replaced. Moving the nodes
// keeps their source (file and line), which ConfigTable names when a value is refused.
void merge_into(toml::table& base, toml::table& over) {
  for (auto&& [key, node] : over) {
    toml::table* into = base.get_as<toml::table>(key);
    if (into && node.is_table())
      merge_into(*into, *node.as_table());
    else
      base.insert_or_assign(key, std::move(node));
  }
}

std::string chain_text(const std::vector<std::string>& chain, const std::string& last) {
  std::string s;
  for (const auto& f : chain) s += f + " -> ";
  return s + last;
}

}  // namespace

ConfigDoc ConfigDoc::load_layered(const std::filesystem::path& file) {
  ConfigDoc top = load(file);
  std::vector<fs::path> seen{fs::weakly_canonical(file)};
  // Down the chain: the file, its base, its base's base, ...
  std::vector<std::unique_ptr<toml::table>> tables;
  tables.push_back(std::move(top.doc_));
  fs::path at = file;
  while (const toml::node* b = tables.back()->get(kBaseKey)) {
    const std::string where = at.string() + ": " + kBaseKey;
    const auto* name = b->as_string();
    if (!name)
      throw InputError(where, "must be a string: the file this one overrides, relative to its folder");
    fs::path next = name->get();
    if (next.is_relative()) next = (at.parent_path() / next).lexically_normal();
    if (!fs::is_regular_file(next))
      throw InputError(where, "\"" + name->get() + "\" (" + next.string() +
                                  "): no such file; the file this one overrides");
    const fs::path canon = fs::weakly_canonical(next);
    if (std::find(seen.begin(), seen.end(), canon) != seen.end())
      throw InputError(where, "\"" + name->get() + "\" makes a cycle: " +
                                  chain_text(top.layers_, next.string()));
    seen.push_back(canon);
    tables.back()->erase(kBaseKey);
    ConfigDoc d = load(next);
    top.layers_.push_back(next.string());
    tables.push_back(std::move(d.doc_));
    at = next;
  }
  // the deepest base first, each file over what lies below it
  for (std::size_t i = tables.size() - 1; i-- > 0;) merge_into(*tables.back(), *tables[i]);
  top.doc_ = std::move(tables.back());
  return top;
}

}  // namespace stickslip
