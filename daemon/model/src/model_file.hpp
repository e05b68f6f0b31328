#pragma once
// What the model layer's two files (the artifact, reduced_model.toml, and the bank's index,
// bank.toml) read the same way: the whole file, and the head that ties it to a plant (format
// version, config name and hash), through ConfigTable so a bad field is named with its key.
#include <filesystem>
#include <string>

#include "stickslip/common/config_reader.hpp"

namespace stickslip::model::detail {

// The file's bytes; InputError naming the file and `why_missing` if it cannot be opened.
std::string read_model_file(const std::filesystem::path& path, const std::string& why_missing);

struct Head {
  int format = 0;
  std::string config_name, config_hash;
};

// What is read and how a failure is mended: `what` the file ("artifact", "bank"), `remedy` the
// command that writes it anew ("stickslip commission").
struct HeadCheck {
  int format = 0;                    // the version this program reads
  std::string expected_config_hash;  // "" skips the plant check
  std::string what, remedy;
};

// Reads format, config_name and config_hash of `root`; InputError naming the key if the format
// is not c.format or the hash is not c.expected_config_hash.
Head read_head(const ConfigTable& root, const HeadCheck& c);

}  // namespace stickslip::model::detail
