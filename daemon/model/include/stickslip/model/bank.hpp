#pragma once
// A model bank over bit depth: one commissioning artifact per depth in one directory, indexed by
// DIR/bank.toml (`stickslip commission CONFIG --depths FROM:TO:STEP`). Each member is an
// ordinary artifact (DIR/<dir>/reduced_model.toml) whose config hash is that of the well config's
// string moved to the member's depth (plant::well_at_depth), so a member cannot be used with
// another well or at another depth. The member at the config's own depth is DIR itself (dir
// "."), so DIR/reduced_model.toml loads exactly as a single-depth artifact.
#include <filesystem>
#include <string>
#include <vector>

#include "stickslip/model/artifact.hpp"

namespace stickslip::model {

inline constexpr const char* kBankFileName = "bank.toml";
inline constexpr int kBankFormat = 1;

struct BankEntry {
  double depth = 0;         // bit depth modelled [m] (whole elements: plant::Model::string_length)
  std::string dir;          // member directory, relative to the bank's
  std::string config_hash;  // of the string at that depth
  int order = 0;            // nonlinear reduced order
  double period = 0;        // first fixed-top mode period of the full string [s]
  double fit = 0;           // mean validation fit of the bit speed [%]
};

struct Bank {
  int format = kBankFormat;
  std::string config_name;
  std::string config_hash;       // of the well config's own string
  double own_depth = 0;          // the config's own bit depth [m]
  std::vector<BankEntry> models; // ascending depth
};

bool has_bank(const std::filesystem::path& dir);
std::string bank_text(const Bank& b);
// Throws InputError naming the file and key: missing fields, unsorted or duplicate depths, a
// config hash other than expected_config_hash ("" skips that check).
Bank parse_bank(const std::string& text, const std::string& source_name,
                const std::string& expected_config_hash);
Bank load_bank(const std::filesystem::path& dir, const std::string& expected_config_hash);
// The artifact file of member i.
std::filesystem::path member_path(const std::filesystem::path& dir, const BankEntry& e);

}  // namespace stickslip::model
