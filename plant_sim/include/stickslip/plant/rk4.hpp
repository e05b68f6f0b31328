#pragma once
// An independent fixed-step RK4 integrator of the same model, for code-to-code verification of
// the CVODE simulator (the thesis's verification method). Same input ramp and slew limiting.
#include <vector>

#include "stickslip/plant/dynamics.hpp"

namespace stickslip::plant {

class Rk4Simulator {
 public:
  Rk4Simulator(const Model& m, double h);
  void reset(const std::vector<double>& x0, double command);
  void step(double dt, double setpoint);  // dt must be a multiple of h
  const std::vector<double>& state() const { return x_; }
  Outputs outputs() const;

 private:
  const Model& m_;
  double h_, t_ = 0, cmd_ = 0, slope_ = 0;
  std::vector<double> x_, k1_, k2_, k3_, k4_, tmp_;
};

}  // namespace stickslip::plant
