#pragma once
// The well's goal for a cure on the bus, the one bound `stickslip up` and `stickslip soak` judge
// by: max(2 T1, 1.5 x the in-process cure commissioning measured for the well's default law) --
// 2 T1 (a wave's round trips; generous, as a soak bound must be on any well), raised where the
// well's own proven cure is slower; 2 T1 alone without a closed-loop record
// (commissioned with --no-closed-loop).
#include <filesystem>
#include <string>

namespace stickslip::hil {

struct WellGoal {
  double seconds = 0;
  std::string why;                // the formula with the well's figures
  std::string law = "nmpc";       // the artifact's default law
  std::string law_why;            // why (its closed-loop record), or that there is none
};

// artifact_dir "": no artifact (a well run without a model): 2 T1.
WellGoal well_goal(const std::filesystem::path& artifact_dir, double t1);

}  // namespace stickslip::hil
