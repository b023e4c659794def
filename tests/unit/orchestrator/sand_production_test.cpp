// kind: sand_production, the parts that need no process: the sanding type of
// a stage from its constant-pressure segments, the ramps of its loads, and the lattice around a ring
// (DESIGN.md section 7: the outer frame outside R + 2 mm, the inner square of
// half-width 0.9 r_c / sqrt(2)).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/sand_production.hpp"

namespace bdl::orchestrator {
namespace {

TEST(SandProduction, SandingTypeFollowsTheSegmentsWithProduction) {
  EXPECT_EQ(sanding_type({0, 0, 0, 0, 0}), "none");
  EXPECT_EQ(sanding_type({0, 0, 7, 0, 0}), "transient");
  EXPECT_EQ(sanding_type({1, 0, 2, 0, 0}), "semi-continuous");
  EXPECT_EQ(sanding_type({1, 3, 2, 1, 4}), "continuous");
  EXPECT_EQ(sanding_type({}), "none");
}

// The run asks for max_chunk() cycles at a time (fewer near an erosion check
// or a row) and applies what advance() returns.
TEST(SandProduction, ALoadRampReachesItsTargetInTenEqualIncrements) {
  LoadRamp r(6000.0, 0.0, 10000);
  std::vector<double> applied;
  while (r.active()) {
    const auto chunk = r.max_chunk();
    EXPECT_EQ(chunk, 1000u);
    applied.push_back(r.advance(chunk));
  }
  ASSERT_EQ(applied.size(), 10u);
  for (std::size_t k = 0; k < applied.size(); ++k) EXPECT_DOUBLE_EQ(applied[k], 6000.0 - 600.0 * static_cast<double>(k + 1)) << k;
  EXPECT_EQ(applied.back(), 0.0);
  EXPECT_EQ(r.max_chunk(), std::numeric_limits<std::uint64_t>::max());

  // Shorter chunks follow the same line; the last one is cut to what is left.
  LoadRamp s(0.0, 1500.0, 1000);
  EXPECT_DOUBLE_EQ(s.advance(250), 375.0);
  EXPECT_EQ(s.left(), 750u);
  EXPECT_EQ(s.max_chunk(), 100u);
  EXPECT_DOUBLE_EQ(s.advance(700), 1425.0);
  EXPECT_EQ(s.max_chunk(), 50u);
  EXPECT_DOUBLE_EQ(s.advance(50), 1500.0);
  EXPECT_FALSE(s.active());

  // No ramp: the target at once. Resumed: where the checkpoint left it.
  LoadRamp none(1500.0, 1500.0, 0);
  EXPECT_FALSE(none.active());
  EXPECT_EQ(none.advance(500), 1500.0);
  LoadRamp back = LoadRamp::resumed(50e3, 100e3, 10000, 4000);
  EXPECT_EQ(back.left(), 4000u);
  EXPECT_DOUBLE_EQ(back.advance(1000), 50e3 + 0.7 * 50e3);
}

TEST(SandProduction, RingLatticeHasTheTwoPressureRegionsOfTheDesign) {
  const Case c = parse_case("name: r\nkind: sand_production\n", "t");
  const double R = 0.0601, rc = 0.010, h = c.lbm.spacing_m;
  const auto cfg = ring_lbm_config(c, R, rc);
  ASSERT_EQ(cfg.pressure_regions_size(), 2);
  const auto& outer = cfg.pressure_regions(0);
  EXPECT_EQ(outer.name(), "outer");
  EXPECT_EQ(outer.kind(), v1::PressureRegion::KIND_FRAME);
  EXPECT_DOUBLE_EQ(outer.box().x_max(), R + 2e-3);
  EXPECT_DOUBLE_EQ(outer.box().y_min(), -(R + 2e-3));
  const auto& inner = cfg.pressure_regions(1);
  EXPECT_EQ(inner.name(), "inner");
  EXPECT_EQ(inner.kind(), v1::PressureRegion::KIND_RECT);
  EXPECT_DOUBLE_EQ(inner.box().x_max(), 0.9 * rc / std::sqrt(2.0));
  // Whole cells, centred on the ring, reaching past the frame's inner edge.
  const double w = cfg.domain().x_max() - cfg.domain().x_min();
  EXPECT_NEAR(std::remainder(w, h), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(cfg.domain().x_min(), -cfg.domain().x_max());
  EXPECT_GT(cfg.domain().x_max(), R + 2e-3 + 2e-3);
  EXPECT_EQ(cfg.walls_size(), 0);
  EXPECT_FALSE(cfg.periodic_x());
}

}  // namespace
}  // namespace bdl::orchestrator
