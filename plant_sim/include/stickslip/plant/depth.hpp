#pragma once
// The string at another bit depth, for the model bank over depth (`stickslip commission
// --depths`, stickslipd's model choice). A well drilled deeper is the same well with more pipe
// at the top: the bottom-hole assembly and the bit stay, the string is cut or extended at the
// top. The interface is small so that a survey-based well (which follows the trajectory and
// recomputes wall contact) can replace the vertical one behind well_at_depth().
#include <memory>
#include <vector>

#include "stickslip/plant/config.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::plant {

class WellAtDepth {
 public:
  virtual ~WellAtDepth() = default;
  // The model with the bit at `bit_depth` [m] (measured depth). Throws InputError naming
  // `bit_depth` when the well cannot be cut that short or extended that long.
  virtual Model at(double bit_depth) const = 0;
  // The bit depth of the config's own string [m].
  virtual double own_depth() const = 0;
};

// Vertical strings (the presets): the top section's element count changes, element by element
// of its own length and properties; the other sections stay. The depth reached is a whole
// number of elements: Model::string_length of the result is the depth actually modelled.
class VerticalWell final : public WellAtDepth {
 public:
  explicit VerticalWell(Model base);
  Model at(double bit_depth) const override;
  double own_depth() const override { return base_.string_length; }

 private:
  Model base_;
  int top_elements_ = 0;       // of section 0 in the base
  double top_element_length_ = 0;  // [m]
};

// Wells from a config whose top section is given by geometry (a [well] survey, or pipe by OD/ID):
// at_bit_depth() changes the top section's length exactly, follows the survey and recomputes the
// wall normal forces (config.hpp); the model is build_model() of the result.
class SurveyWell final : public WellAtDepth {
 public:
  explicit SurveyWell(WellConfig w) : w_(std::move(w)) {}
  Model at(double bit_depth) const override { return build_model(at_bit_depth(w_, bit_depth)); }
  double own_depth() const override { return w_.string_length(); }

 private:
  WellConfig w_;
};

// The depth function of a well config: SurveyWell when its top section is geometric, else
// VerticalWell of its model (lumped sections have no length of their own to change).
std::unique_ptr<WellAtDepth> well_at_depth(const WellConfig& w);
// VerticalWell of a model (lumped presets, tests).
std::unique_ptr<WellAtDepth> well_at_depth(const Model& base);

// A running string's state (Layout order, as Simulator::state()) on the same well at another
// depth (`to`, from the same WellAtDepth): the elements below keep theirs; elements added at the
// top take the old top element's speed and twist (the same torque through them), elements cut
// at the top are dropped. Drive states are kept. Allocates.
std::vector<double> state_at_depth(const Model& from, const double* x_from, const Model& to);

}  // namespace stickslip::plant
