// Reduced sand production (TWHC) runs through the whole coupled system
// (cases/ci/sand_production.yaml: 400 octagons, a ring of about 30 mm, an
// 8 mm cavity, the study's lattice and fluid; here stress levels of 25 and
// 50 kPa of 20,000 cycles with the outer pressure at 0, 1.5 and 3 kPa).
//
// Reference: the study's trends (its section 4, Figs. 12-13, 15-16, 18):
//  * at the same stresses an unbonded specimen produces more than a bonded
//    one (here B2, 500 N bonds) when the cavity is large enough that no
//    stable arch forms (its UH20 against UH15: "the large size of the cavity
//    prevents the formation of stable sand arches"), so this is checked
//    with a 12 mm cavity;
//  * a larger cavity produces more than a smaller one (12 mm against 8 mm,
//    B1 bonds);
//  * production grows with the stress level (something is produced after
//    the first level);
//  * bonds broken in tension lie nearer the cavity than those broken in shear
//    (r_tensile < r_shear, B1, 8 mm, at the end of 50 kPa);
// and bookkeeping that must hold exactly: the grains left plus the produced
// ones are the grains present after drilling.
//
// Why three specimens per arm. At 400 grains a ring produces a few to a few
// tens of grains per level, and whether an arch holds or collapses turns on
// details as small as roundoff: one seed of the 8 mm rings measured
// unbonded 32 against B2 7 over 25, 50 and 100 kPa with one build and 6
// against 9 with a build that differs only in the last bits of its contact
// geometry, and seeds 1-4 of one build gave unbonded 2, 9, 25, 20 against
// B2 4, 9, 3, 4. So each trend is an ordering of sums over the specimens of
// seeds 1, 2 and 3 (the seeds were fixed before any was run), and the
// arms differ enough at that size. Measured with two builds whose contact
// geometry differs in the last bits (before and after the incremental
// rotation of the grains): unbonded 39, 12, 39 and 12, 39, 39 against B2 7,
// 6, 4 and 7, 17, 5 with the 12 mm cavity over 25 and 50 kPa (two unbonded
// rings in three turn catastrophic at 50 kPa); B1 6, 7, 13 and 10, 6, 19 with
// the 8 mm cavity against 25, 14, 23 and 8, 41, 39 with the 12 mm one. One
// specimen in six orders the other way; the sums do not.
// These figures were measured on the study's lattice time step (tau =
// 0.521). At tau = 0.5105 with TRT the same rings gave unbonded 12, 40, 39
// against B2 7, 16, 6, and B1 9, 3, 15 with the 8 mm cavity against 9, 39,
// 39 with the 12 mm one. The case now runs tau = 0.5075 (the same fluid;
// cases/ci/sand_production.yaml says why): unbonded 10, 40, 40 against B2
// 6, 13, 6; B1 8, 3, 21 with the 8 mm cavity against 8, 40, 39 with the
// 12 mm one. r_tensile < r_shear is checked on every B1 8 mm ring (measured
// 11.6-17.3 mm against 21.9-22.9 mm). Since the compaction runs until the
// void ratio settles (2026-12-13: new specimens, denser in the core):
// unbonded 3, 39, 36 against B2 3, 5, 2; B1 5, 15, 16 with the 8 mm cavity
// against 3, 40, 29 with the 12 mm one; r_tensile 7.3-15.7 mm against
// r_shear 16.9-22.3 mm. Since each change of the outer pressure is ramped
// (LoadRamp, 2026-12-13): unbonded 18, 25, 3 against B2 6, 2, 0; B1 4, 7, 9
// with the 8 mm cavity against 17, 24, 0 with the 12 mm one; r_tensile
// 8.7-15.2 mm against r_shear 18.4-20.8 mm.
//
// Every run also checks the numerics (sand production acceptance):
// the largest Mach number of the run below 0.1, and the fluid mass drift
// over the second half of each constant-pressure segment below 0.1 %
// (stages[].fluid_mass_drift, the largest of the level's segments).
// Measured on the twelve rings: Mach 0.023-0.078, drift 0.006-0.047 %
// (settled specimens: 0.024-0.072 and 0.005-0.048 %; with the pressure
// ramped, 0.023-0.064 and 0.005-0.026 %; another realisation
// of them reached 0.1019 in a catastrophic burst, docs/validation.md). At
// tau = 0.5105 these rings gave 0.035-0.092, and the same recipe with the
// grains numbered by space (other specimens) up to 0.119; at tau = 0.521,
// 0.087-0.219 and drift 0.06-0.26 %.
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
// as a factor of several. Measured: native 4, 5, 6 and LIGGGHTS 4, 7, 10
// after the three segments; from the settled packing 2, 3, 4 and 2, 3, 5
// (the same with the pressure ramped)
// (4, 5, 9 and 4, 5, 11 at tau = 0.5105; 4, 5, 9 and 4, 7, 13 with
// tau = 0.521). Beyond
// 25 kPa they part (measured with tau = 0.521): at 50 kPa native adds 2
// grains and the LIGGGHTS ring turns catastrophic (27), with the lattice at
// Mach 0.25 (docs/validation.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bdl/test/run_case.hpp"

namespace {

namespace fs = std::filesystem;

// The specimens of every trend below (see the header).
constexpr int kSeeds[] = {1, 2, 3};
const char* kTwoLevels = "--set 'schedule.confining_stress=[25e3, 50e3]'";

nlohmann::json run_case(const std::string& tag, const std::string& extra) {
  return bdl::test::run_orchestrator_case(BDL_ORCHESTRATOR_EXE, BDL_SOURCE_DIR, "cases/ci/sand_production.yaml",
                                          "sp-" + tag, std::string(kTwoLevels) + " " + extra);
}

std::string seeded(int seed) { return "--set seed=" + std::to_string(seed); }

// Produced over the first `stages` levels (a run that turned catastrophic
// has fewer).
std::uint64_t produced_by_stage(const nlohmann::json& s, std::size_t stages) {
  std::uint64_t n = 0;
  const std::size_t done = s.at("stages").size();
  for (std::size_t k = 0; k < stages && k < done; ++k) n += s["stages"][k].at("produced").get<std::uint64_t>();
  return n;
}

std::size_t levels(const nlohmann::json& s) { return s.at("stages").size(); }

// The limits on the lattice: Mach below 0.1 over the whole run, and
// once the flow has settled (the second half of each constant-pressure
// segment) the fluid mass drifting by less than 0.1 %.
void expect_numerics(const nlohmann::json& s, const std::string& what) {
  const double mach = s.at("numerics").at("max_mach").get<double>();
  EXPECT_LT(mach, 0.1) << what;
  double drift = 0;
  for (const auto& st : s.at("stages")) {
    if (st.at("fluid_mass_drift").is_null()) continue;
    drift = std::max(drift, st["fluid_mass_drift"].get<double>());
    EXPECT_LT(st["fluid_mass_drift"].get<double>(), 1e-3) << what << ", level of " << st.at("stress") << " Pa";
  }
  std::cout << "[ measured ] " << what << ": max Mach " << mach << ", largest fluid mass drift " << 100 * drift
            << " %\n";
}

void expect_conserved(const nlohmann::json& s, const std::string& what) {
  EXPECT_EQ(s.at("grains_remaining").get<std::uint64_t>() + s.at("produced_total").get<std::uint64_t>(),
            s.at("specimen").at("grains_after_drilling").get<std::uint64_t>())
      << what;
}

TEST(SandProduction, UnbondedProducesMoreThanBonded) {
  const std::string c12 = "--set dem.specimen.cavity_diameter=0.012 ";
  std::uint64_t pu = 0, pb = 0;
  for (int seed : kSeeds) {
    const std::string tag = std::to_string(seed);
    const auto u = run_case("U-s" + tag, c12 + "--set dem.bond=null " + seeded(seed));
    const auto b2 = run_case("B2-s" + tag, c12 + "--set 'dem.bond={tensile_strength: 500, shear_strength: 500}' " +
                                               seeded(seed));
    // Over the stages both ran (a catastrophic stage ends a run early).
    const std::size_t m = std::min(levels(u), levels(b2));
    const std::uint64_t nu = produced_by_stage(u, m), nb = produced_by_stage(b2, m);
    std::printf("seed %d, 12 mm cavity, over %zu level(s): unbonded %llu, B2 %llu\n", seed, m,
                static_cast<unsigned long long>(nu), static_cast<unsigned long long>(nb));
    pu += nu;
    pb += nb;
    expect_conserved(u, "unbonded, seed " + tag);
    expect_conserved(b2, "B2, seed " + tag);
    expect_numerics(u, "unbonded, seed " + tag);
    expect_numerics(b2, "B2, seed " + tag);
  }
  EXPECT_GT(pu, pb);
}

TEST(SandProduction, LargerCavityProducesMoreAndTensileBreaksLieNearer) {
  std::uint64_t small = 0, large = 0, after_first = 0;
  int initiated_first = 0;
  for (int seed : kSeeds) {
    const std::string tag = std::to_string(seed);
    const auto b1 = run_case("B1-s" + tag, seeded(seed));
    const auto wide =
        run_case("B1c12-s" + tag, "--set dem.specimen.cavity_diameter=0.012 " + seeded(seed));
    const std::uint64_t ns = produced_by_stage(b1, 2), nl = produced_by_stage(wide, 2);
    std::printf("seed %d, B1, by the end of 50 kPa: 8 mm %llu, 12 mm %llu\n", seed,
                static_cast<unsigned long long>(ns), static_cast<unsigned long long>(nl));
    small += ns;
    large += nl;
    expect_conserved(b1, "B1, seed " + tag);
    expect_conserved(wide, "B1, 12 mm, seed " + tag);
    expect_numerics(b1, "B1, seed " + tag);
    expect_numerics(wide, "B1, 12 mm, seed " + tag);
    after_first += produced_by_stage(b1, 2) - produced_by_stage(b1, 1);
    if (b1.at("initiation_stress") == 25e3) ++initiated_first;
    ASSERT_EQ(b1.at("stages").size(), 2u) << "seed " << tag << ": the 8 mm B1 ring did not finish both levels";
    const auto& last = b1["stages"].back();
    ASSERT_FALSE(last.at("r_tensile").is_null() || last.at("r_shear").is_null())
        << "seed " << tag << ": no bond broke in tension or in shear by the end of 50 kPa";
    const double rt = last.at("r_tensile").get<double>(), rs = last.at("r_shear").get<double>();
    std::printf("seed %d, B1, 8 mm: r_tensile %.2f mm, r_shear %.2f mm\n", seed, 1e3 * rt, 1e3 * rs);
    EXPECT_GT(rt, 0.0) << "seed " << tag;
    EXPECT_GT(rs, 0.0) << "seed " << tag;
    EXPECT_LT(rt, rs) << "seed " << tag;
  }
  EXPECT_GT(large, small);
  EXPECT_GT(after_first, 0u) << "nothing produced after the first level";
  // Production starts at the first level (measured 4 grains there in each);
  // one ring in three may wait for the second.
  EXPECT_GE(initiated_first, 2);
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
  expect_numerics(native, "native");
  expect_numerics(lg, "liggghts");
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
