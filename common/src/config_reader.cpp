#include "stickslip/common/config_reader.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <toml++/toml.h>

#include "stickslip/common/error.hpp"
#include "stickslip/common/toml_float.hpp"

namespace stickslip {

namespace {
std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// A TOML integer or float as a double; nothing for any other kind of node.
std::optional<double> as_number(const toml::node& n) {
  if (auto f = n.as_floating_point()) return f->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

// An array element that must be a finite number; `what` prefixes the complaint ("entry 2 ").
double finite_element(const ConfigTable& t, const toml::node& n, const std::string& at,
                      const std::string& what) {
  auto v = as_number(n);
  if (!v) t.fail(at, what + "must be a number");
  if (!std::isfinite(*v)) t.fail(at, what + "must be finite");
  return *v;
}
thread_local ConfigReadLog* t_read_log = nullptr;
thread_local int t_read_depth = 0;  // > 0 inside an accessor: its own inner calls are not noted

// Marks an accessor's extent: what it calls (positive_or -> positive -> number) is its own.
struct ReadScope {
  ReadScope() { ++t_read_depth; }
  ~ReadScope() { --t_read_depth; }
  ReadScope(const ReadScope&) = delete;
  ReadScope& operator=(const ReadScope&) = delete;
};

// string.section[2].length -> string.section[].length: one entry for every row of an array.
std::string without_indices(const std::string& key) {
  std::string out;
  for (size_t i = 0; i < key.size(); ++i) {
    if (key[i] == '[') {
      size_t j = i + 1;
      while (j < key.size() && key[j] >= '0' && key[j] <= '9') ++j;
      if (j < key.size() && key[j] == ']' && j > i + 1) {
        out += "[]";
        i = j;
        continue;
      }
    }
    out += key[i];
  }
  return out;
}

std::string quoted(std::string s) { return "\"" + s + "\""; }
}  // namespace

ConfigReadLog::ConfigReadLog() : outer_(t_read_log) { t_read_log = this; }
ConfigReadLog::~ConfigReadLog() { t_read_log = outer_; }

void ConfigReadLog::note(ConfigKeyRead r) {
  for (ConfigKeyRead& have : reads_)
    if (have.key == r.key && have.file == r.file) {
      if (have.probe && !r.probe) {  // tested for first: the loader reads it only when given
        r.required = false;
        have = std::move(r);
      } else if (!r.probe) {
        have.type_varies |= r.type != have.type;
        have.default_varies |= r.fallback != have.fallback;
      }
      return;
    }
  reads_.push_back(std::move(r));
}

void ConfigTable::note(std::string_view key, const std::string& type, std::string fallback,
                       bool required) const {
  if (!t_read_log || t_read_depth > 0) return;  // callers test t_read_log first: no strings built
  t_read_log->note({source_, without_indices(key_path(key)), type, std::move(fallback), required, false});
}

ConfigTable::ConfigTable(const toml::table* t, std::string path, bool layered, std::string source)
    : t_(t), path_(std::move(path)), layered_(layered), source_(std::move(source)) {}

std::string ConfigTable::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void ConfigTable::fail(std::string_view key, const std::string& why) const {
  if (layered_ && t_ && t_->contains(key)) {  // which of the files set it
    const toml::source_region& at = t_->get(key)->source();
    if (at.path)
      throw InputError(key_path(key), why + " (set in " + *at.path + ":" +
                                          std::to_string(at.begin.line) + ")");
  }
  throw InputError(key_path(key), why);
}

bool ConfigTable::has(std::string_view key) const {
  if (t_read_log && t_read_depth == 0) t_read_log->note({source_, without_indices(key_path(key)), "", "", false, true});
  return t_ && t_->contains(key);
}

double ConfigTable::number(std::string_view key) const {
  if (t_read_log) note(key, "number", "", true);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) fail(key, "missing (a number is required)");
  auto v = as_number(*t_->get(key));
  if (!v) fail(key, "must be a number");
  if (!std::isfinite(*v)) fail(key, "must be finite, got " + fmt(*v));
  return *v;
}

double ConfigTable::number_or(std::string_view key, double fallback) const {
  if (t_read_log) note(key, "number", toml_float(fallback), false);
  const ReadScope scope;
  seen_.emplace(key);
  return has(key) ? number(key) : fallback;
}

double ConfigTable::positive(std::string_view key) const {
  if (t_read_log) note(key, "number > 0", "", true);
  const ReadScope scope;
  double v = number(key);
  if (!(v > 0)) fail(key, "must be > 0, got " + fmt(v));
  return v;
}

double ConfigTable::positive_or(std::string_view key, double fallback) const {
  if (t_read_log) note(key, "number > 0", toml_float(fallback), false);
  const ReadScope scope;
  seen_.emplace(key);
  return has(key) ? positive(key) : fallback;
}

double ConfigTable::nonnegative_or(std::string_view key, double fallback) const {
  if (t_read_log) note(key, "number >= 0", toml_float(fallback), false);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) return fallback;
  double v = number(key);
  if (v < 0) fail(key, "must be >= 0, got " + fmt(v));
  return v;
}

double ConfigTable::number_in(std::string_view key, double lo, double hi) const {
  if (t_read_log) note(key, "number in [" + fmt(lo) + ", " + fmt(hi) + "]", "", true);
  const ReadScope scope;
  double v = number(key);
  if (v < lo || v > hi) fail(key, "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(v));
  return v;
}

double ConfigTable::number_in_or(std::string_view key, double lo, double hi,
                                 double fallback) const {
  if (t_read_log) note(key, "number in [" + fmt(lo) + ", " + fmt(hi) + "]", toml_float(fallback), false);
  const ReadScope scope;
  seen_.emplace(key);
  return has(key) ? number_in(key, lo, hi) : fallback;
}

double ConfigTable::positive_or_inf(std::string_view key, double fallback) const {
  if (t_read_log) note(key, "number > 0, or inf", toml_float(fallback), false);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) return fallback;
  const toml::node* n = t_->get(key);
  if (auto f = n->as_floating_point(); f && std::isinf(f->get()) && f->get() > 0) return f->get();
  return positive(key);
}

long ConfigTable::integer_in(std::string_view key, long lo, long hi) const {
  if (t_read_log) note(key, "integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", "", true);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) fail(key, "missing (an integer is required)");
  auto i = t_->get(key)->as_integer();
  if (!i) fail(key, "must be an integer");
  long v = static_cast<long>(i->get());
  if (v < lo || v > hi)
    fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  std::to_string(v));
  return v;
}

long ConfigTable::integer_in_or(std::string_view key, long lo, long hi, long fallback) const {
  if (t_read_log) note(key, "integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
       std::to_string(fallback), false);
  const ReadScope scope;
  seen_.emplace(key);
  return has(key) ? integer_in(key, lo, hi) : fallback;
}

std::string ConfigTable::string(std::string_view key) const {
  if (t_read_log) note(key, "string", "", true);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) fail(key, "missing (a string is required)");
  auto s = t_->get(key)->as_string();
  if (!s) fail(key, "must be a string");
  return s->get();
}

std::string ConfigTable::string_or(std::string_view key, std::string fallback) const {
  if (t_read_log) note(key, "string", quoted(fallback), false);
  const ReadScope scope;
  seen_.emplace(key);
  return has(key) ? string(key) : fallback;
}

std::string ConfigTable::choice(std::string_view key, const std::vector<std::string>& allowed,
                                std::string fallback) const {
  std::string names;
  for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + quoted(a);
  if (t_read_log) note(key, "one of " + names, quoted(fallback), false);
  const ReadScope scope;
  std::string v = string_or(key, std::move(fallback));
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "must be one of " + list + ", got \"" + v + "\"");
}

bool ConfigTable::boolean_or(std::string_view key, bool fallback) const {
  if (t_read_log) note(key, "boolean", fallback ? "true" : "false", false);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) return fallback;
  auto b = t_->get(key)->as_boolean();
  if (!b) fail(key, "must be true or false");
  return b->get();
}

std::vector<double> ConfigTable::numbers(std::string_view key) const {
  if (t_read_log) note(key, "array of numbers", "", true);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) fail(key, "missing (an array of numbers is required)");
  auto a = t_->get(key)->as_array();
  if (!a) fail(key, "must be an array of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < a->size(); ++i)
    out.push_back(
        finite_element(*this, *a->get(i), std::string(key) + "[" + std::to_string(i) + "]", ""));
  return out;
}

std::vector<std::vector<double>> ConfigTable::rows(std::string_view key, size_t width) const {
  if (t_read_log) note(key, "array of rows of " + std::to_string(width) + " numbers", "", true);
  const ReadScope scope;
  seen_.emplace(key);
  const std::string w = std::to_string(width);
  if (!has(key)) fail(key, "missing (an array of rows of " + w + " numbers is required)");
  auto a = t_->get(key)->as_array();
  if (!a) fail(key, "must be an array of rows of " + w + " numbers");
  std::vector<std::vector<double>> out;
  for (size_t i = 0; i < a->size(); ++i) {
    const std::string at = std::string(key) + "[" + std::to_string(i) + "]";
    auto row = a->get(i)->as_array();
    if (!row || row->size() != width) fail(at, "must be a row of " + w + " numbers");
    std::vector<double> r;
    for (size_t c = 0; c < width; ++c)
      r.push_back(finite_element(*this, *row->get(c), at, "entry " + std::to_string(c) + " "));
    out.push_back(std::move(r));
  }
  return out;
}

std::optional<ConfigTable> ConfigTable::table(std::string_view key) const {
  if (t_read_log) note(key, "table", "", false);
  const ReadScope scope;
  seen_.emplace(key);
  if (!has(key)) return std::nullopt;
  auto t = t_->get(key)->as_table();
  if (!t) fail(key, "must be a table");
  return ConfigTable(t, key_path(key), layered_, source_);
}

ConfigTable ConfigTable::required_table(std::string_view key) const {
  if (t_read_log) note(key, "table", "", true);
  const ReadScope scope;
  auto t = table(key);
  if (!t) fail(key, "missing (a table [" + key_path(key) + "] is required)");
  return *t;
}

std::vector<ConfigTable> ConfigTable::tables(std::string_view key) const {
  if (t_read_log) note(key, "array of tables", "", false);
  const ReadScope scope;
  seen_.emplace(key);
  std::vector<ConfigTable> out;
  if (!has(key)) return out;
  auto a = t_->get(key)->as_array();
  if (!a) fail(key, "must be an array of tables ([[" + key_path(key) + "]])");
  for (size_t i = 0; i < a->size(); ++i) {
    auto t = a->get(i)->as_table();
    if (!t) fail(std::string(key) + "[" + std::to_string(i) + "]", "must be a table");
    out.emplace_back(t, key_path(key) + "[" + std::to_string(i) + "]", layered_, source_);
  }
  return out;
}

std::string toml_float(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  std::string s(b, r.ptr);
  return s.find_first_of(".e") == std::string::npos ? s + ".0" : s;  // a float, not an integer
}

namespace {
// A value as TOML, floats in their shortest form (toml++ prints 17 digits).
std::string toml_text(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return toml_float(f->get());
  if (const auto* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + toml_text(*a->get(i));
    return s + "]";
  }
  std::ostringstream o;
  n.visit([&o](const auto& v) { o << v; });
  return o.str();
}
}  // namespace

std::optional<std::string> ConfigTable::value_text(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return toml_text(*t_->get(key));
}

void ConfigTable::reject_unknown() const {
  if (!t_) return;
  for (const auto& [k, v] : *t_) {
    if (!seen_.count(k.str())) fail(k.str(), "unknown key (misspelt, or in the wrong table?)");
  }
}

ConfigDoc::ConfigDoc() = default;
ConfigDoc::ConfigDoc(ConfigDoc&&) noexcept = default;
ConfigDoc& ConfigDoc::operator=(ConfigDoc&&) noexcept = default;
ConfigDoc::~ConfigDoc() = default;

ConfigDoc ConfigDoc::parse(std::string_view text, std::string source_name) {
  ConfigDoc d;
  d.source_ = std::move(source_name);
  d.text_ = std::string(text);
  d.layers_ = {d.source_};
  try {
    d.doc_ = std::make_unique<toml::table>(toml::parse(d.text_, d.source_));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(d.source_ + ":" + std::to_string(b.line) + ":" + std::to_string(b.column),
                     std::string("TOML syntax: ") + std::string(e.description()));
  }
  return d;
}

ConfigDoc ConfigDoc::load(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "cannot open config file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), file.string());
}

// Every document's failures name the file and line a value was set in (a merged one's: the
// file among its layers; a single file's: itself).
ConfigTable ConfigDoc::root() const { return ConfigTable(doc_.get(), "", true, source_); }

}  // namespace stickslip
