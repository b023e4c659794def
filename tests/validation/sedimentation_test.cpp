// Single-grain sedimentation through the whole coupled system: orchestrator,
// lbm_server and dem_adapter as three processes (cases/ci/sedimentation.yaml).
//
// Reference: a disc of d = 2.5 mm, rho_p = 1250 kg/m3, settling from (1, 4) cm
// in a 2 x 6 cm box of fluid (rho_f = 1000 kg/m3, nu = 1e-5 m2/s): published
// terminal velocities 5.5-5.6 cm/s, Re_max = rho_p U d / mu = 17.15-17.45
// (Glowinski et al. 2001: 17.27; Wan & Turek 2006: 17.31; Wu & Shu 2010:
// 17.42), reached from about 0.4 s (the study, Fig. 6).
//
// Tolerance: the 3 % outside the published band, held here on a
// lattice twice as coarse as the study's (12.5 cells per diameter, tau = 0.6)
// so that the suite runs it in seconds. At this resolution the measured
// terminal velocity lies inside the band (5.563 cm/s; 5.574 cm/s at the
// study's h = 0.1 mm, tau = 0.65), so 3 % is a margin for the coarseness, not
// for a bias: a lost buoyancy term (five times the effective weight) or a
// drag of the wrong sign fails it by far. The 20-gon inscribed in the
// same circle must settle within 3 % of the disc (the criterion).
// The same disc as a LIGGGHTS sphere (dem.backend liggghts, the 2D and 3D
// monolayer scripts of cases/liggghts/) must settle within 3 % of the
// native disc and of the band: the sphere's force scaling is exact, so the
// margin is for LIGGGHTS's integrator (velocity Verlet against the native
// central difference), not for the scaling.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "bdl/test/run_case.hpp"

namespace {

namespace fs = std::filesystem;

constexpr double kBandLow = 0.055, kBandHigh = 0.056;  // m/s
constexpr double kTolerance = 0.03;

nlohmann::json run_case(const std::string& tag, const std::string& extra) {
  return bdl::test::run_orchestrator_case(BDL_ORCHESTRATOR_EXE, BDL_SOURCE_DIR, "cases/ci/sedimentation.yaml",
                                          "sed-" + tag, extra);
}

TEST(Sedimentation, DiscSettlesAtThePublishedTerminalVelocity) {
  const auto s = run_case("disc", "");
  const double u = s.at("terminal_velocity").get<double>();
  const double re = s.at("reynolds_terminal").get<double>();
  std::printf("disc: terminal velocity %.5f m/s (published %.3f-%.3f), Re %.2f (17.15-17.45), reached at %.3f s, "
              "n_sub %d\n",
              u, kBandLow, kBandHigh, re, s.at("time_to_terminal").get<double>(),
              s.at("numerics").at("n_sub").get<int>());
  EXPECT_GT(u, kBandLow * (1 - kTolerance));
  EXPECT_LT(u, kBandHigh * (1 + kTolerance));
  EXPECT_GT(re, 17.15 * (1 - kTolerance));
  EXPECT_LT(re, 17.45 * (1 + kTolerance));
  // Terminal from about 0.4 s (the study's Fig. 6), well before the bottom.
  EXPECT_GT(s.at("time_to_terminal").get<double>(), 0.3);
  EXPECT_LT(s.at("time_to_terminal").get<double>(), 0.5);
  EXPECT_GT(s.at("final_position")[1].get<double>(), 0.005);
  // Fell straight down: the start is on the box's axis of symmetry.
  EXPECT_NEAR(s.at("final_position")[0].get<double>(), 0.01, 1e-9);
  EXPECT_LT(s.at("numerics").at("max_mach").get<double>(), 0.1);
}

TEST(Sedimentation, TwentyGonSettlesLikeTheDisc) {
  const auto disc = run_case("disc20ref", "");
  const auto gon = run_case("20gon", "--set 'dem.particles.shape={polygon: 20}'");
  const double ud = disc.at("terminal_velocity").get<double>();
  const double ug = gon.at("terminal_velocity").get<double>();
  std::printf("20-gon: %.5f m/s, disc %.5f m/s, ratio %.4f\n", ug, ud, ug / ud);
  EXPECT_NEAR(ug / ud, 1.0, kTolerance);
  // Inscribed in the disc's circle it is a little smaller and lighter: it
  // cannot settle faster by more than the discretisation noise.
  EXPECT_LT(ug, ud * 1.005);
}

TEST(Sedimentation, LiggghtsSphereSettlesLikeTheNativeDisc) {
  if (!BDL_HAVE_LIGGGHTS) GTEST_SKIP() << "built without libliggghts-dev";
  const auto disc = run_case("disc-lgref", "");
  const double ud = disc.at("terminal_velocity").get<double>();
  for (const char* script : {"monolayer_2d.in", "monolayer_3d.in"}) {
    const auto sphere = run_case(std::string("lg-") + script, std::string("--set dem.backend=liggghts --set "
                                                                          "dem.liggghts.script=") +
                                                                  BDL_SOURCE_DIR + "/cases/liggghts/" + script);
    const double us = sphere.at("terminal_velocity").get<double>();
    std::printf("LIGGGHTS sphere (%s): %.5f m/s, native disc %.5f m/s, ratio %.5f\n", script, us, ud, us / ud);
    EXPECT_NEAR(us / ud, 1.0, kTolerance) << script;
    EXPECT_GT(us, kBandLow * (1 - kTolerance)) << script;
    EXPECT_LT(us, kBandHigh * (1 + kTolerance)) << script;
  }
}

}  // namespace
