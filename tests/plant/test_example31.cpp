// Thesis Example 3.1: the 3-element linear string gives exactly the printed A, B, C.
#include <catch2/catch.hpp>

#include "helpers.hpp"
#include "stickslip/plant/linearize.hpp"

using namespace stickslip;

namespace {
const char* kExample31 = R"(
name = "example-3.1"
[string]
[[string.section]]
name = "pipe"
elements = 2
stiffness = 1.0
inertia = 5.0
damping = 0.5
viscous_friction = 0.5
[[string.section]]
name = "BHA"
elements = 1
stiffness = 10.0
inertia = 10.0
damping = 1.0
viscous_friction = 0.5
[bit]
D = 10.0       # linear bit friction mu_b = 10 (mu = 0, omega1 = inf)
[top_drive]
model = "ideal"
)";
}

TEST_CASE("Example 3.1 linear model matches the printed A, B, C", "[plant][thesis]") {
  const plant::Model m = test::model_from_text(kExample31);
  const plant::LinearModel lm = plant::linearize(m, m.nominal, 1.0);
  Eigen::MatrixXd A(6, 6);
  A << -0.3, 0.1, 0, 0.2, -0.2, 0,  //
      0.1, -0.4, 0.2, 0, 0.2, -2,   //
      0, 0.1, -1.15, 0, 0, 1,       //
      -1, 0, 0, 0, 0, 0,            //
      1, -1, 0, 0, 0, 0,            //
      0, 1, -1, 0, 0, 0;
  Eigen::VectorXd B(6);
  B << 0.1, 0, 0, 1, 0, 0;
  Eigen::RowVectorXd C(6);
  C << 0, 0, 1, 0, 0, 0;
  CHECK((lm.A - A).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((lm.B.col(0) - B).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((lm.C.row(0) - C).cwiseAbs().maxCoeff() < 1e-12);
}
