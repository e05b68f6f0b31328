#pragma once
// `stickslip commission CONFIG --depths FROM:TO:STEP`: a model bank over bit depth, one
// commission() per depth (the string moved there by plant::well_at_depth) plus the config's own
// depth, written into one directory with bank.toml (model/bank.hpp) and bank.md.
#include <string>
#include <vector>

#include "stickslip/model/bank.hpp"
#include "stickslip/reduction/commission.hpp"

namespace stickslip::reduction {

// "FROM:TO:STEP" (FROM, FROM+STEP, ... <= TO) or "D1,D2,..." [m]. Throws InputError naming
// --depths and the value.
std::vector<double> parse_depths(const std::string& spec);

struct BankMember {
  double requested = 0;   // [m], as asked (the config's own depth for the own member)
  double depth = 0;       // modelled (whole elements) [m]
  bool own = false;       // the config's own string: written into the bank's directory itself
  CommissionResult result;
};

struct BankResult {
  std::string config_path;
  std::vector<BankMember> members;  // ascending depth
  double total_seconds = 0;
};

// Checks every depth against the config before commissioning any (a depth the string cannot
// reach, two depths giving the same string), then commissions them in turn. Throws InputError.
BankResult commission_bank(const std::string& config_path, const std::vector<double>& depths,
                           const Progress& progress);

// Writes every member (write_outputs) and DIR/bank.toml, DIR/bank.md. The caller wraps it in an
// AtomicDir. Returns false if some plots could not be drawn.
bool write_bank_outputs(const BankResult& b, const std::string& dir, std::string* plot_warning,
                        bool plots = true);
model::Bank bank_index(const BankResult& b);
std::string bank_report(const BankResult& b);

}  // namespace stickslip::reduction
