// Reduced sand production (TWHC) runs through the whole coupled system
// (cases/ci/sand_production.yaml: 400 octagons, a ring of about 30 mm, an
// 8 mm cavity, the study's lattice and fluid, stress levels 25, 50 and
// 100 kPa of 20,000 cycles with the outer pressure at 0, 1.5 and 3 kPa).
//
// Reference: the study's trends (its section 4, Figs. 12-13, 15-16):
//  * at the same stresses an unbonded specimen produces more than a bonded
//    one (here B2, 500 N bonds);
//  * a larger cavity produces more than a smaller one (12 mm against 8 mm,
//    B1 bonds, stress levels 25 and 50 kPa);
//  * production grows with the stress level: the cumulative production at the
//    last level exceeds that of the first (unbonded, and B1 by 50 kPa); a
//    strongly bonded ring may produce nothing at a level (B2 at 100 kPa
//    here), as the study's arches do, so no stage-by-stage check;
//  * bonds broken in tension lie nearer the cavity than those broken in shear
//    (r_tensile < r_shear, B1, at the end of 50 kPa);
// and bookkeeping that must hold exactly: the grains left plus the produced
// ones are the grains present after drilling.
// These are orderings, not tolerances. At 400 grains this build measures
// unbonded 32 against B2 7 over the three stages, 39 against 6 by the end of
// 50 kPa for the 12 mm and 8 mm cavities (the 12 mm ring turns catastrophic
// in that stage: more than 10 % produced), and r_tensile 13.4 mm against
// r_shear 21.8 mm. The 8 mm B1 ring collapses at 100 kPa within a few
// thousand cycles, faster than the cavity check removes grains, and the
// lattice passes Mach 0.3 (the run stops with an error), so that test runs
// two stages. Unbonded against the weakest
// bonds (B1, 50 N) is not checked: at this size the two produce about as
// much (the 50 N bonds near the cavity break while drilled and loaded).
//
// The two DEM backends on one case (cases/ci/sand_production_unbonded.yaml:
// the same ring with discs and no bonds; the liggghts run changes only
// dem.backend and dem.liggghts.script). Both start from the same packing
// (the liggghts backend takes over the native preparation), with the same
// linear springs and friction; they differ in damping (native: local
// damping 0.1; LIGGGHTS: a normal dashpot of damping ratio 0.1 / pi) and in
// the integrator. Compared over the first stress level (25 kPa, outer
// pressure 0, 1.5, 3 kPa), by the production curve per constant-pressure
// segment. Tolerance: the cumulative count after each segment may differ by
// max(4, 60 %) and the totals by a factor of 2. The counts are about ten
// grains: two independent Poisson counts of ten differ by more than 4 one
// time in five, and the damping models differ, so tighter would test
// chance; a lost force scale or a produced grain left in one solver shows
// as a factor of several. Measured on this build: native 4, 5, 9 and
// LIGGGHTS 4, 7, 13 after the three segments. Beyond 25 kPa they part: at
// 50 kPa native adds 2 grains and the LIGGGHTS ring turns catastrophic (27),
// with the lattice at Mach 0.25 (docs/validation.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bdl/test/run_case.hpp"

namespace {

namespace fs = std::filesystem;

const char* kStresses = "--set 'schedule.confining_stress=[25e3, 50e3, 100e3]'";

nlohmann::json run_case(const std::string& tag, const std::string& extra, const char* stresses = kStresses) {
  return bdl::test::run_orchestrator_case(BDL_ORCHESTRATOR_EXE, BDL_SOURCE_DIR, "cases/ci/sand_production.yaml",
                                          "sp-" + tag, std::string(stresses) + " " + extra);
}

std::uint64_t produced_by_stage(const nlohmann::json& s, std::size_t stages) {
  std::uint64_t n = 0;
  for (std::size_t k = 0; k < stages && k < s.at("stages").size(); ++k) n += s["stages"][k].at("produced").get<std::uint64_t>();
  return n;
}

void expect_conserved(const nlohmann::json& s, const char* what) {
  EXPECT_EQ(s.at("grains_remaining").get<std::uint64_t>() + s.at("produced_total").get<std::uint64_t>(),
            s.at("specimen").at("grains_after_drilling").get<std::uint64_t>())
      << what;
}

void expect_growing(const nlohmann::json& s, const char* what) {
  const std::size_t n = s.at("stages").size();
  ASSERT_GE(n, 2u) << what;
  EXPECT_GT(produced_by_stage(s, n), produced_by_stage(s, 1)) << what << ": nothing produced after the first level";
}

TEST(SandProduction, UnbondedProducesMoreThanBonded) {
  const auto u = run_case("U", "--set dem.bond=null");
  const auto b2 = run_case("B2", "--set 'dem.bond={tensile_strength: 500, shear_strength: 500}'");
  // Over the stages both ran (a catastrophic stage ends a run early).
  const std::size_t m = std::min(u.at("stages").size(), b2.at("stages").size());
  const std::uint64_t pu = produced_by_stage(u, m), pb = produced_by_stage(b2, m);
  std::printf("produced over %zu stage(s): unbonded %llu, B2 %llu\n", m, static_cast<unsigned long long>(pu),
              static_cast<unsigned long long>(pb));
  EXPECT_GT(pu, pb);
  expect_conserved(u, "unbonded");
  expect_conserved(b2, "B2");
  expect_growing(u, "unbonded");
}

TEST(SandProduction, LargerCavityProducesMoreAndTensileBreaksLieNearer) {
  // Two stages: the comparison is by the end of 50 kPa.
  const char* two = "--set 'schedule.confining_stress=[25e3, 50e3]'";
  const auto b1 = run_case("B1", "", two);
  const auto wide = run_case("B1c12", "--set dem.specimen.cavity_diameter=0.012", two);
  const std::uint64_t small = produced_by_stage(b1, 2), large = produced_by_stage(wide, 2);
  std::printf("produced by the end of 50 kPa: 8 mm %llu, 12 mm %llu\n", static_cast<unsigned long long>(small),
              static_cast<unsigned long long>(large));
  EXPECT_GT(large, small);
  expect_conserved(b1, "B1");
  expect_conserved(wide, "B1, 12 mm");
  expect_growing(b1, "B1");
  const auto& last = b1.at("stages").back();
  const double rt = last.at("r_tensile").get<double>(), rs = last.at("r_shear").get<double>();
  std::printf("B1: r_tensile %.2f mm, r_shear %.2f mm\n", 1e3 * rt, 1e3 * rs);
  EXPECT_GT(rt, 0.0);
  EXPECT_GT(rs, 0.0);
  EXPECT_LT(rt, rs);
  EXPECT_EQ(b1.at("initiation_stress").get<double>(), 25e3);
}

std::vector<std::uint64_t> cumulative_by_segment(const nlohmann::json& stage) {
  std::vector<std::uint64_t> out;
  std::uint64_t n = 0;
  for (const auto& p : stage.at("produced_per_segment")) out.push_back(n += p.get<std::uint64_t>());
  return out;
}

TEST(SandProduction, NativeAndLiggghtsBackendsProduceAlikeFromOneCaseFile) {
  if (!BDL_HAVE_LIGGGHTS) GTEST_SKIP() << "built without libliggghts-dev";
  const std::string one = "--set 'schedule.confining_stress=[25e3]' ";
  const auto run = [&](const std::string& tag, const std::string& extra) {
    return bdl::test::run_orchestrator_case(BDL_ORCHESTRATOR_EXE, BDL_SOURCE_DIR,
                                            "cases/ci/sand_production_unbonded.yaml", "sp-" + tag, one + extra);
  };
  const auto native = run("native", "");
  const auto lg = run("liggghts", std::string("--set dem.backend=liggghts --set dem.liggghts.script=") + BDL_SOURCE_DIR +
                                      "/cases/liggghts/monolayer_2d.in");
  expect_conserved(native, "native");
  expect_conserved(lg, "liggghts");
  EXPECT_EQ(native.at("specimen").at("grains_after_drilling"), lg.at("specimen").at("grains_after_drilling"))
      << "the two backends start from different packings";
  ASSERT_EQ(native.at("stages").size(), 1u);
  ASSERT_EQ(lg.at("stages").size(), 1u);
  const auto a = cumulative_by_segment(native["stages"][0]), b = cumulative_by_segment(lg["stages"][0]);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    std::printf("after segment %zu: native %llu, liggghts %llu\n", k + 1, static_cast<unsigned long long>(a[k]),
                static_cast<unsigned long long>(b[k]));
    const double d = std::abs(static_cast<double>(a[k]) - static_cast<double>(b[k]));
    EXPECT_LE(d, std::max(4.0, 0.6 * static_cast<double>(std::max(a[k], b[k])))) << "segment " << k + 1;
  }
  const double na = static_cast<double>(a.back()), nb = static_cast<double>(b.back());
  EXPECT_GT(na, 0.0);
  EXPECT_GT(nb, 0.0);
  EXPECT_LE(std::max(na, nb), 2.0 * std::min(na, nb));
  EXPECT_EQ(native.at("initiation_stress").get<double>(), 25e3);
  EXPECT_EQ(lg.at("initiation_stress").get<double>(), 25e3);
}

}  // namespace
