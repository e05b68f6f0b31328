#pragma once
// Typed, validated access to a TOML config. Every failure names the full key
// (e.g. `string.section[1].id`) and why it is wrong; keys nobody read are refused as typos.
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace stickslip {

// What a loader reads of a key: for the generated reference of every config file (`stickslip
// config reference`), taken from the reader's own calls rather than a hand-kept list. `key` has
// array indices as `[]` (string.section[].length); `type` the reader's check ("number > 0",
// "one of a, b"); `fallback` the default as TOML text, empty when the key is required or has
// none; `probe` a presence test only (the type is known once a file sets the key).
struct ConfigKeyRead {
  std::string file;  // the document read (ConfigDoc::source), "" for a table made by hand
  std::string key, type, fallback;
  bool required = false, probe = false;
  // Read again with another default (or range): it follows other keys.
  bool default_varies = false, type_varies = false;
};

// Receives every key read on this thread while a ConfigReadLog is alive (nested: the innermost).
class ConfigReadLog {
 public:
  ConfigReadLog();
  ~ConfigReadLog();
  ConfigReadLog(const ConfigReadLog&) = delete;
  ConfigReadLog& operator=(const ConfigReadLog&) = delete;
  // Each file's key once, the first typed read winning over presence tests, in first-read order.
  const std::vector<ConfigKeyRead>& reads() const { return reads_; }
  void note(ConfigKeyRead r);

 private:
  std::vector<ConfigKeyRead> reads_;
  ConfigReadLog* outer_;
};

class ConfigTable {
 public:
  // `layered`: a failure names the file and line the value was set in (ConfigDoc::root sets it
  // for every document; a merged one's values come from several files, ConfigDoc::load_layered).
  // `source`: the document's name, for ConfigReadLog (ConfigDoc::root sets it).
  ConfigTable(const toml::table* t, std::string path, bool layered = false, std::string source = "");

  bool has(std::string_view key) const;
  const std::string& path() const { return path_; }
  std::string key_path(std::string_view key) const;

  // Numbers: integers are accepted where a float is asked for; NaN/inf are refused unless allowed.
  double number(std::string_view key) const;
  double number_or(std::string_view key, double fallback) const;
  double positive(std::string_view key) const;
  double positive_or(std::string_view key, double fallback) const;
  double nonnegative_or(std::string_view key, double fallback) const;
  double number_in(std::string_view key, double lo, double hi) const;
  double number_in_or(std::string_view key, double lo, double hi, double fallback) const;
  // Like number_or, but `inf` is allowed (for transition speeds meaning "never").
  double positive_or_inf(std::string_view key, double fallback) const;
  long integer_in(std::string_view key, long lo, long hi) const;
  long integer_in_or(std::string_view key, long lo, long hi, long fallback) const;
  std::string string(std::string_view key) const;
  std::string string_or(std::string_view key, std::string fallback) const;
  std::string choice(std::string_view key, const std::vector<std::string>& allowed,
                     std::string fallback) const;
  bool boolean_or(std::string_view key, bool fallback) const;
  std::vector<double> numbers(std::string_view key) const;
  // An array of rows of `width` finite numbers each (a survey listing: [[md, inc, azi], ...]).
  std::vector<std::vector<double>> rows(std::string_view key, size_t width) const;

  std::optional<ConfigTable> table(std::string_view key) const;
  ConfigTable required_table(std::string_view key) const;
  std::vector<ConfigTable> tables(std::string_view key) const;  // array of tables
  // The value of `key` as TOML text (e.g. "1.0", "[ 0.2 ]"), nullopt if it is absent; for a
  // tool that writes a value next to another. Does not count as reading the key.
  std::optional<std::string> value_text(std::string_view key) const;

  // Refuse any key in this table that was not read (typos, misplaced keys).
  void reject_unknown() const;

  [[noreturn]] void fail(std::string_view key, const std::string& why) const;

 private:
  // Tells the thread's ConfigReadLog, if any, what is read of `key` (before the read: the
  // outermost accessor's description is the one kept). Callers test for a log first, so no
  // description is built without one.
  void note(std::string_view key, const std::string& type, std::string fallback, bool required) const;
  const toml::table* t_;
  std::string path_;
  bool layered_ = false;
  std::string source_;
  mutable std::set<std::string, std::less<>> seen_;
};

// A parsed config file; keeps the document alive for the tables taken from it.
class ConfigDoc {
 public:
  static ConfigDoc load(const std::filesystem::path& file);
  static ConfigDoc parse(std::string_view text, std::string source_name);
  // A file whose top level says `base = "OTHER.toml"` is OTHER (a path relative to the file's
  // folder, or absolute) with the file's own keys laid over it: tables merged key by key, a
  // value (or array) of the file replacing the base's. OTHER may have a base of its own. The
  // `base` key is consumed here; the root holds the merged settings only, so a loader reads and
  // validates them once, unknown keys refused as in any file. A missing or unreadable base and a
  // cycle are InputErrors naming the file and its `base` key. Without `base`: as load().
  static ConfigDoc load_layered(const std::filesystem::path& file);
  ConfigDoc(ConfigDoc&&) noexcept;
  ConfigDoc& operator=(ConfigDoc&&) noexcept;
  ~ConfigDoc();
  ConfigTable root() const;
  const std::string& source() const { return source_; }
  const std::string& text() const { return text_; }  // of the file itself (not its bases)
  // The files merged, the file itself first, then its base, its base's base, ...
  const std::vector<std::string>& layers() const { return layers_; }

 private:
  ConfigDoc();
  std::unique_ptr<toml::table> doc_;
  std::string source_, text_;
  std::vector<std::string> layers_;
};

}  // namespace stickslip
