// kind: sedimentation, the parts that need no process: the settling result
// of a trajectory, the drag-balance speed estimate for the Mach check and
// the lbm_server configuration of the container.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/sedimentation.hpp"

namespace bdl::orchestrator {
namespace {

TEST(Sedimentation, TerminalVelocityIsTheLargestSettlingSpeed) {
  // Accelerates to 0.05 m/s, holds, then brakes near the bottom.
  std::vector<TrajectorySample> s;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    const double v = k < 50 ? -0.05 * (1 - std::exp(-t / 0.08)) : -0.05 * (1 - std::exp(-0.5 / 0.08)) * (k < 90 ? 1 : 0.5);
    s.push_back({t, 0.01, 0.04 + v * t, 0, v, 0});
  }
  const auto r = settling_of(s);
  const double u = 0.05 * (1 - std::exp(-0.5 / 0.08));
  EXPECT_DOUBLE_EQ(r.terminal_velocity, u);
  // First sample at 99 % of it: 1 - exp(-t/0.08) >= 0.99 (1 - exp(-6.25)).
  double t99 = 0;
  for (const auto& q : s)
    if (std::fabs(q.vy) >= 0.99 * u) {
      t99 = q.time;
      break;
    }
  EXPECT_DOUBLE_EQ(r.time_to_terminal, t99);
  EXPECT_GT(r.time_to_terminal, 0.3);
  EXPECT_THROW(settling_of({}), std::invalid_argument);
}

TEST(Sedimentation, TerminalVelocityIsTheSpeedUnderObliqueGravity) {
  // Gravity at 3:4 to the axes: vx = 0.6 v, vy = -0.8 v, speed v.
  std::vector<TrajectorySample> s;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k, v = 0.05 * (1 - std::exp(-t / 0.08));
    s.push_back({t, 0.01 + 0.6 * v * t, 0.04 - 0.8 * v * t, 0.6 * v, -0.8 * v, 0});
  }
  const auto r = settling_of(s);
  EXPECT_NEAR(r.terminal_velocity, 0.05 * (1 - std::exp(-1.0 / 0.08)), 1e-15);
  EXPECT_EQ(r.index, 100u);
  // 99 % of 0.05 (1 - exp(-12.5)) is first reached where 1 - exp(-t / 0.08) >= 0.99 (1 - exp(-12.5)).
  EXPECT_NEAR(r.time_to_terminal, std::ceil(-0.08 * std::log(1 - 0.99 * (1 - std::exp(-12.5))) / 0.01) * 0.01, 1e-12);
}

Case glowinski() {
  return parse_case(
      "name: s\nkind: sedimentation\ndem: {density: 1250, particles: {shape: {circle: true}, diameter: {min: 2.5e-3, "
      "max: 2.5e-3}, count: 1}}\nlbm: {spacing: 1e-4, tau: 0.65, density: 1000, viscosity: 1e-5}\n"
      "sedimentation: {duration: 0.1}\n",
      "t");
}

TEST(Sedimentation, SpeedEstimateBalancesBuoyantWeightAgainstADragCoefficientOfTwo) {
  const Case c = glowinski();
  const double u = expected_settling_speed(c);
  const double d = 2.5e-3;
  const double weight = (1250 - 1000) * 9.81 * std::numbers::pi * d * d / 4;  // per depth
  EXPECT_NEAR(0.5 * 1000 * u * u * d * 2.0, weight, 1e-12 * weight);
}

TEST(Sedimentation, TheContainerIsClosedOnItsFourSides) {
  const auto cfg = sedimentation_lbm_config(glowinski());
  EXPECT_EQ(cfg.walls_size(), 4);
  EXPECT_FALSE(cfg.periodic_x());
  EXPECT_FALSE(cfg.periodic_y());
  EXPECT_EQ(cfg.pressure_regions_size(), 0);
  EXPECT_DOUBLE_EQ(cfg.domain().x_max(), 0.02);
  EXPECT_DOUBLE_EQ(cfg.domain().y_max(), 0.06);
  EXPECT_DOUBLE_EQ(cfg.characteristic_length_m(), 2.5e-3);
  EXPECT_DOUBLE_EQ(cfg.tau(), 0.65);
}

}  // namespace
}  // namespace bdl::orchestrator
