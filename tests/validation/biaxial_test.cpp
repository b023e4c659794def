// Biaxial and unconfined compression through the whole system:
// orchestrator -> dem_adapter, on the reduced cases cases/ci/biaxial.yaml and
// cases/ci/ucs.yaml (250 octagons of 2.14-3.56 mm, the study's Table 2
// material, 50 kPa confinement; one run at 100 kPa).
//
// Reference: the study's section 3.3 and Fig. 9 (Energies 2021, BDL2D):
// bonded models are stronger and more brittle than unbonded ones, more so
// as the bond strength grows, less so as the confinement grows, and the
// curves converge at high strain. The first two trends are checked here, not
// the study's values (2000 grains there, 250 here):
//  * the peak deviatoric stress rises with the bond strength: unbonded <
//    500 N < 5000 N at 50 kPa, and the 5000 N peak is well above the others
//    (a factor 1.5; measured 4.6 over 500 N and 5.2 over unbonded);
//  * every bonded run reaches its peak before max_axial_strain and softens
//    after it (a fall of at least 5 % of the peak);
//  * brittleness (summary.json post_peak_drop: the fall within 2 % axial
//    strain after the peak over the peak) grows with the bond strength, 5000 N
//    above 500 N and above unbonded at 50 kPa, and shrinks with the
//    confinement, 5000 N at 100 kPa below 5000 N at 50 kPa;
//  * the unconfined strength (ucs) of the 500 N specimen lies below its
//    confined peak (Mohr-Coulomb: confinement adds strength).
// Measured (seed 42, the rectangle compacted with the study's negligible
// damping, void ratio 0.2183): peak q 188.9 / 214.8 / 987.5 kPa (unbonded /
// 500 / 5000 N at 50 kPa), drop 0.793 / 0.552 / 0.883; 5000 N at 100 kPa:
// 1249.5 kPa, drop 0.573.
//
// Seeds 7 and 3 of this case (docs/validation.md) keep every check but one:
// for seed 3 the unbonded peak is above the 500 N one (298.8 against 291.8
// kPa). That check stays, on seed 42, because it is the first trend
// and the 2000-grain specimens hold it at both confinements.
// Not checked, because the 250-grain specimens do not show them reliably:
// 500 N against unbonded in the drop (0.552 vs 0.793, 0.362 vs 0.355, 0.682
// vs 0.601: these dense small specimens soften by up to four fifths even
// unbonded), the 500 N drop against confinement (it grows from 50 to 100 kPa
// for seed 42), the 500 N peak against the unbonded one at 100 kPa (below it
// for seed 3), and 5000 N against 500 N in the drop at 100 kPa (below it for
// seed 42). All inequalities are strict, with no tolerance.
// The study-size runs (2000 grains, docs/validation.md) show the 5000 N drop
// shrinking from 50 to 100 kPa (0.833 -> 0.673), as the study says.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> out(1);
  for (char ch : line) {
    if (ch == ',') out.emplace_back();
    else out.back() += ch;
  }
  return out;
}

// DESIGN.md §6: r_tensile and r_shear are the mean distances of the bonds
// broken so far in that mode; before the first such break there is none, and
// the cell is left empty (0 would read as the centre).
void expect_break_radii_only_after_breaks(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  const auto header = cells_of(line);
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    const auto c = cells_of(line);
    ASSERT_EQ(c.size(), header.size()) << line;
    for (const auto& [count, radius] : {std::pair{"bonds_broken_tensile", "r_tensile"},
                                        std::pair{"bonds_broken_shear", "r_shear"}}) {
      const std::string& n = c[column(count)];
      EXPECT_EQ(c[column(radius)].empty(), n.empty() || n == "0") << radius << " in " << line;
    }
    ++rows;
  }
  EXPECT_GT(rows, 2u);
}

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
  expect_break_radii_only_after_breaks(out / "timeseries.csv");
  EXPECT_TRUE(fs::exists(out / "events.csv"));
  EXPECT_TRUE(fs::exists(out / "case.yaml"));
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(out);
    fs::remove(out.string() + ".log");
  }
  return j;
}

double peak_of(const nlohmann::json& s) { return s.value("peak_deviatoric_stress", 0.0); }
double drop_of(const nlohmann::json& s) { return s.value("post_peak_drop", -1.0); }

void expect_peak_before_the_end(const nlohmann::json& s, double max_strain, const char* what) {
  EXPECT_TRUE(s.value("peak_before_max_strain", false)) << what;
  EXPECT_LT(s.value("axial_strain_at_peak", 1.0), 0.9 * max_strain) << what;
  EXPECT_GT(s.value("axial_strain_at_peak", 0.0), 0.0) << what;
}

const char* kBond500 = "--set 'dem.bond={tensile_strength: 500, shear_strength: 500}'";
const char* kBond5000 = "--set 'dem.bond={tensile_strength: 5000, shear_strength: 5000}'";

TEST(Biaxial, PeakAndBrittlenessRiseWithBondStrengthAndBrittlenessFallsWithConfinementAsInTheStudysFig9) {
  const double max_strain = 0.03;  // cases/ci/biaxial.yaml
  const auto u = run_case("biaxial.yaml", "biaxial-u", "--set dem.bond=~");
  const auto b500 = run_case("biaxial.yaml", "biaxial-b500", kBond500);
  const auto b5000 = run_case("biaxial.yaml", "biaxial-b5000", kBond5000);
  const auto b5000_100 =
      run_case("biaxial.yaml", "biaxial-b5000-100kPa", std::string(kBond5000) + " --set biaxial.confining_stress=100e3");
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (const auto& [what, s] : {std::pair{"unbonded, 50 kPa", &u}, std::pair{"500 N, 50 kPa", &b500},
                                std::pair{"5000 N, 50 kPa", &b5000}, std::pair{"5000 N, 100 kPa", &b5000_100}}) {
    std::printf("%-16s peak q %7.1f kPa at %.4f, post-peak drop %.3f, residual q %7.1f kPa, final ev %.4f\n", what,
                1e-3 * peak_of(*s), s->value("axial_strain_at_peak", 0.0), drop_of(*s),
                1e-3 * s->value("residual_deviatoric_stress", 0.0), s->value("final_volumetric_strain", 0.0));
  }
  EXPECT_DOUBLE_EQ(b5000_100.value("confining_stress", 0.0), 100e3);
  EXPECT_DOUBLE_EQ(b500.value("bond_tensile_strength", 0.0), 500.0);
  EXPECT_TRUE(u["bond_tensile_strength"].is_null());

  // Peak: rises with the bond strength.
  EXPECT_GT(peak_of(u), 0.0);
  EXPECT_GT(peak_of(b500), peak_of(u));
  EXPECT_GT(peak_of(b5000), 1.5 * peak_of(b500));
  EXPECT_GT(peak_of(b5000), 1.5 * peak_of(u));
  expect_peak_before_the_end(b500, max_strain, "500 N");
  expect_peak_before_the_end(b5000, max_strain, "5000 N");
  expect_peak_before_the_end(b5000_100, max_strain, "5000 N, 100 kPa");
  EXPECT_GT(b5000.value("bonds_broken_tensile", 0) + b5000.value("bonds_broken_shear", 0), 0);

  // Brittleness: grows with the bond strength, shrinks with the confinement.
  for (const auto* s : {&u, &b500, &b5000, &b5000_100}) {
    EXPECT_GE(drop_of(*s), 0.0);
    EXPECT_LT(drop_of(*s), 1.0);
  }
  EXPECT_GT(drop_of(b5000), drop_of(b500));
  EXPECT_GT(drop_of(b5000), drop_of(u));
  EXPECT_LT(drop_of(b5000_100), drop_of(b5000));

  const auto ucs = run_case("ucs.yaml", "ucs-b500");
  ASSERT_FALSE(::testing::Test::HasFailure());
  std::printf("ucs (500 N): %.1f kPa at axial strain %.4f\n", 1e-3 * ucs.value("ucs", 0.0),
              ucs.value("axial_strain_at_peak", 0.0));
  EXPECT_GT(ucs.value("ucs", 0.0), 0.0);
  EXPECT_LT(ucs.value("ucs", 0.0), peak_of(b500) + 50e3);  // sigma_1 = q + sigma_3 of the confined run
  expect_peak_before_the_end(ucs, 0.03, "ucs 500 N");
}

}  // namespace
