#pragma once
// Plots are drawn by Python/matplotlib scripts after the numbers are written; a missing
// matplotlib gives a warning, never a failed run.
#include <string>

namespace stickslip::cli {

// Runs tools/plot/<script> with the given arguments (shell-quoted here). Returns success.
bool run_plot_script(const std::string& script, const std::string& args);
std::string shell_quote(const std::string& s);

}  // namespace stickslip::cli
