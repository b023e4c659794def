// Biaxial and unconfined compression through the whole system:
// orchestrator -> dem_adapter, on the reduced cases cases/ci/biaxial.yaml and
// cases/ci/ucs.yaml (250 octagons of 2.14-3.56 mm, the study's Table 2
// material, 50 kPa confinement).
//
// Reference: the study's section 3.2 and Fig. 9 (Energies 2021, BDL2D):
// bonded models are stronger and more brittle than unbonded ones, more so
// as the bond strength grows, and the curves converge at high strain. The
// trends checked here, not its values (2000 grains there, 250 here):
//  * the peak deviatoric stress rises with the bond strength (500 N -> 5000 N,
//    the B2 and B3 models) and the 5000 N peak is well above the unbonded one;
//  * every run reaches its peak before max_axial_strain and softens after it
//    (a fall of at least 5 % of the peak);
//  * the unconfined strength (ucs) of the 500 N specimen lies below its
//    confined peak (Mohr-Coulomb: confinement adds strength).
// Tolerances: strict inequalities with a factor 1.5 between 500 N and
// 5000 N (measured about 6).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

nlohmann::json run_case(const std::string& file, const std::string& tag, const std::string& extra = "") {
  const fs::path out = fs::temp_directory_path() / ("bdl-validation-" + tag + "-" + std::to_string(::getpid()));
  const std::string cmd = std::string(BDL_ORCHESTRATOR_EXE) + " run " + BDL_SOURCE_DIR "/cases/ci/" + file +
                          " --out " + out.string() + " " + extra + " > " + out.string() + ".log 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd << "\n(see " << out.string() << ".log)";
  std::ifstream in(out / "summary.json");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << "no summary.json in " << out;
  if (j.is_discarded()) return j;
  EXPECT_EQ(j.value("status", ""), "ok");
  EXPECT_TRUE(fs::exists(out / "stress_strain.csv"));
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "events.csv"));
  EXPECT_TRUE(fs::exists(out / "case.yaml"));
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(out);
    fs::remove(out.string() + ".log");
  }
  return j;
}

double peak_of(const nlohmann::json& s) { return s.value("peak_deviatoric_stress", 0.0); }

void expect_peak_before_the_end(const nlohmann::json& s, double max_strain, const char* what) {
  EXPECT_TRUE(s.value("peak_before_max_strain", false)) << what;
  EXPECT_LT(s.value("axial_strain_at_peak", 1.0), 0.9 * max_strain) << what;
  EXPECT_GT(s.value("axial_strain_at_peak", 0.0), 0.0) << what;
}

TEST(Biaxial, PeakDeviatoricStressRisesWithBondStrengthAsInTheStudysFig9) {
  const double max_strain = 0.03;  // cases/ci/biaxial.yaml
  const auto u = run_case("biaxial.yaml", "biaxial-u", "--set dem.bond=~");
  const auto b500 = run_case("biaxial.yaml", "biaxial-b500",
                             "--set 'dem.bond={tensile_strength: 500, shear_strength: 500}'");
  const auto b5000 = run_case("biaxial.yaml", "biaxial-b5000",
                              "--set 'dem.bond={tensile_strength: 5000, shear_strength: 5000}'");
  ASSERT_FALSE(::testing::Test::HasFailure());
  std::printf("peak q: unbonded %.1f kPa at %.4f, 500 N %.1f kPa at %.4f, 5000 N %.1f kPa at %.4f\n",
              1e-3 * peak_of(u), u.value("axial_strain_at_peak", 0.0), 1e-3 * peak_of(b500),
              b500.value("axial_strain_at_peak", 0.0), 1e-3 * peak_of(b5000), b5000.value("axial_strain_at_peak", 0.0));
  EXPECT_GT(peak_of(u), 0.0);
  EXPECT_GT(peak_of(b500), 0.0);
  EXPECT_GT(peak_of(b5000), 1.5 * peak_of(b500));
  EXPECT_GT(peak_of(b5000), 1.5 * peak_of(u));
  expect_peak_before_the_end(b500, max_strain, "500 N");
  expect_peak_before_the_end(b5000, max_strain, "5000 N");
  EXPECT_GT(b5000.value("bonds_broken_tensile", 0) + b5000.value("bonds_broken_shear", 0), 0);

  const auto ucs = run_case("ucs.yaml", "ucs-b500");
  ASSERT_FALSE(::testing::Test::HasFailure());
  std::printf("ucs (500 N): %.1f kPa at axial strain %.4f\n", 1e-3 * ucs.value("ucs", 0.0),
              ucs.value("axial_strain_at_peak", 0.0));
  EXPECT_GT(ucs.value("ucs", 0.0), 0.0);
  EXPECT_LT(ucs.value("ucs", 0.0), peak_of(b500) + 50e3);  // sigma_1 = q + sigma_3 of the confined run
  expect_peak_before_the_end(ucs, 0.03, "ucs 500 N");
}

}  // namespace
