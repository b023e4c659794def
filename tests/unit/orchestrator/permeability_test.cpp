// kind: permeability, the parts that need no process: Gebart's and
// Kozeny-Carman's relations as written in the references, and the periodic
// cell of a regular array.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bdl/orchestrator/permeability.hpp"

namespace bdl::orchestrator {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Permeability, GebartAndKozenyCarmanAsPublished) {
  // Hexagonal, Vf = 0.5, R = 1: C1 (sqrt(Vmax / Vf) - 1)^2.5 by hand:
  // C1 = 16 / (9 pi sqrt 6) = 0.2310213, sqrt(0.9068997 / 0.5) - 1 = 0.3467737.
  EXPECT_NEAR(gebart_permeability(LayoutArray::hex, 0.5, 1.0), 0.2310213 * std::pow(0.3467737, 2.5), 1e-6);
  // Square, Vf = 0.5: C1 = 16 / (9 pi sqrt 2) = 0.4001406, sqrt(0.7853982 / 0.5) - 1 = 0.2533141.
  EXPECT_NEAR(gebart_permeability(LayoutArray::square, 0.5, 1.0), 0.4001406 * std::pow(0.2533141, 2.5), 1e-6);
  // Scales with R^2 and closes at the closest packing.
  EXPECT_NEAR(gebart_permeability(LayoutArray::hex, 0.5, 2e-3) / gebart_permeability(LayoutArray::hex, 0.5, 1e-3),
              4.0, 1e-12);
  EXPECT_LT(gebart_permeability(LayoutArray::hex, 0.9068, 1.0), 1e-10);
  EXPECT_THROW(gebart_permeability(LayoutArray::square, 0.8, 1.0), std::invalid_argument);
  // n^3 d^2 / (80 (1 - n)^2).
  EXPECT_DOUBLE_EQ(kozeny_carman_permeability(0.5, 1.0), 0.125 / (80 * 0.25));
  EXPECT_THROW(kozeny_carman_permeability(1.0, 1.0), std::invalid_argument);
}

TEST(Permeability, ArrayCellsHaveWholeCellSidesAndTheRequestedPorosity) {
  const double h = 5e-5, d = 2e-3;
  for (auto array : {LayoutArray::hex, LayoutArray::square}) {
    for (double n : {0.4, 0.5, 0.6}) {
      const ArrayLayout l = array_layout(array, n, d, h);
      EXPECT_NEAR(std::remainder(l.width, h), 0.0, 1e-12);
      EXPECT_NEAR(std::remainder(l.height, h), 0.0, 1e-12);
      const double solid = static_cast<double>(l.x.size()) * kPi * l.radius * l.radius;
      EXPECT_DOUBLE_EQ(l.porosity, 1 - solid / (l.width * l.height));
      // Rounding to whole cells moves the porosity by about a cell's share.
      EXPECT_NEAR(l.porosity, n, 4 * h / l.width) << to_string(array) << " " << n;
    }
  }
  const ArrayLayout hex = array_layout(LayoutArray::hex, 0.5, d, h);
  ASSERT_EQ(hex.x.size(), 2u);
  EXPECT_NEAR(hex.height / hex.width, std::sqrt(3.0), 0.05);
  EXPECT_THROW(array_layout(LayoutArray::square, 0.2, d, h), std::invalid_argument);  // below pi/4 packing
}

}  // namespace
}  // namespace bdl::orchestrator
