// The simulator allocates nothing per step (only in its constructor and reset).
#include <catch2/catch.hpp>

#include "alloc_guard.hpp"
#include "helpers.hpp"

using namespace stickslip;

TEST_CASE("Simulator::step allocates nothing, ideal and PI drive", "[plant][realtime]") {
  for (bool drive : {false, true}) {
    plant::Model m = test::preset("thesis-1200m");
    if (drive) m.drive.kind = plant::DriveKind::PI;
    plant::Simulator sim(m, test::preset_options("thesis-1200m"));
    sim.reset(std::vector<double>(sim.size(), 0.0), 7.0);
    REQUIRE(sim.step(0.01, 7.0) == plant::SimStatus::Ok);  // warm up
    std::size_t n;
    {
      test::AllocGuard g;
      for (int k = 0; k < 300; ++k) REQUIRE(sim.step(0.01, k < 150 ? 7.0 : 12.0) == plant::SimStatus::Ok);
      n = g.count();
    }
    INFO("drive " << drive);
    CHECK(n == 0);
  }
}

TEST_CASE("the allocation guard sees allocations", "[plant][realtime]") {
  std::size_t n;
  {
    test::AllocGuard g;
    auto* v = new std::vector<double>(100);
    delete v;
    n = g.count();
  }
  CHECK(n >= 2);
}
