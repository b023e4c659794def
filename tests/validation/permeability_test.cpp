// Permeability of regular disc arrays through the whole coupled system
// (orchestrator, lbm_server, dem_adapter with the grains held still).
//
// Reference: Gebart (1992), transverse flow through hexagonal and square
// arrays of cylinders, k = C1 (sqrt(Vmax / Vf) - 1)^(5/2) R^2 with
// C1 = 16 / (9 pi sqrt 6), Vmax = pi / (2 sqrt 3) (hexagonal) and
// C1 = 16 / (9 pi sqrt 2), Vmax = pi / 4 (square).
//
// Tolerance: 10 % of Gebart. His relation is a lubrication-theory closed form,
// exact in the limit of narrow gaps and approximate at the solid fractions
// 0.4-0.6 used here, so the tolerance is what the closed form can be held to,
// not the lattice's error: at 40 cells per diameter (tau = 1) this build
// measures 1.054, 1.024 and 1.025 of it for hexagonal arrays at porosity
// 0.4, 0.5, 0.6 and 0.951 for the square array at 0.5. Two sharper checks
// come with it: the lattice's solid fraction sums to the discs' area exactly
// (exact coverage, discs folded across the periodic edges), and in creeping
// flow the superficial velocity is proportional to the driving gradient
// (Darcy), to 1e-3.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "bdl/test/run_case.hpp"

namespace {

namespace fs = std::filesystem;

nlohmann::json run_case(const std::string& file, const std::string& tag, const std::string& extra = "") {
  return bdl::test::run_orchestrator_case(BDL_ORCHESTRATOR_EXE, BDL_SOURCE_DIR, file, "perm-" + tag, extra);
}

void expect_gebart(const nlohmann::json& s, const char* what) {
  const double ratio = s.at("ratio_to_reference").get<double>();
  std::printf("%s: porosity %.4f, k = %.4e m2, Gebart %.4e m2, ratio %.4f, Kozeny-Carman %.4e m2\n", what,
              s.at("porosity").get<double>(), s.at("permeability").get<double>(), s.at("gebart").get<double>(), ratio,
              s.at("kozeny_carman").get<double>());
  EXPECT_EQ(s.at("reference"), "Gebart (1992)");
  EXPECT_NEAR(ratio, 1.0, 0.10) << what;
  EXPECT_NEAR(s.at("lattice_porosity").get<double>(), s.at("porosity").get<double>(), 1e-9) << what;
  EXPECT_LT(s.at("reynolds_pore").get<double>(), 0.1) << what << ": not creeping flow";
}

TEST(Permeability, SquareArrayMatchesGebartAndDarcy) {
  const auto s = run_case("cases/ci/permeability.yaml", "square");
  expect_gebart(s, "square array");
  const auto twice = run_case("cases/ci/permeability.yaml", "square2", "--set permeability.pressure_gradient=2");
  const double q1 = s.at("superficial_velocity_m_s").get<double>();
  const double q2 = twice.at("superficial_velocity_m_s").get<double>();
  EXPECT_NEAR(q2 / q1, 2.0, 2e-3);
  EXPECT_NEAR(twice.at("permeability").get<double>() / s.at("permeability").get<double>(), 1.0, 1e-3);
}

TEST(Permeability, HexagonalArrayMatchesGebart) {
  expect_gebart(run_case("cases/permeability/hex_n50.yaml", "hex50"), "hexagonal array, porosity 0.5");
}

}  // namespace
