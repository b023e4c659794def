// Case loading and validation (DESIGN.md section 4): defaults, every kind of
// problem with its line and dotted key, --set overrides, case.yaml round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bdl/orchestrator/case.hpp"

namespace bdl::orchestrator {
namespace {

namespace fs = std::filesystem;

const char* kMinimal =
    "name: p1\n"              // 1
    "kind: poiseuille\n"      // 2
    "lbm:\n"                  // 3
    "  spacing: 5.0e-3\n";    // 4

std::vector<std::string> lines_of(const LoadResult& r) {
  std::vector<std::string> out;
  for (const auto& d : r.diagnostics) out.push_back(d.to_string());
  return out;
}

std::string joined(const LoadResult& r) {
  std::string s;
  for (const auto& l : lines_of(r)) s += l + "\n";
  return s;
}

bool has_line(const LoadResult& r, const std::string& line) {
  const auto l = lines_of(r);
  return std::find(l.begin(), l.end(), line) != l.end();
}

TEST(CaseLoad, MinimalPoiseuilleFillsThePapersDefaults) {
  const auto r = try_parse_case(kMinimal, "case.yaml");
  ASSERT_TRUE(r.ok()) << joined(r);
  const Case& c = *r.value;
  EXPECT_EQ(c.name, "p1");
  EXPECT_EQ(c.kind, Kind::poiseuille);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_DOUBLE_EQ(c.lbm.spacing_m, 5.0e-3);
  EXPECT_DOUBLE_EQ(c.lbm.tau, 0.521);
  EXPECT_DOUBLE_EQ(c.lbm.density_kg_m3, 803.0);
  EXPECT_DOUBLE_EQ(c.lbm.viscosity_m2_s, 3.0e-5);
  EXPECT_EQ(c.lbm.collision, Collision::bgk);
  EXPECT_DOUBLE_EQ(c.lbm.hydraulic_radius_multiplier, 0.8);
  EXPECT_EQ(c.lbm.weighting, Weighting::b1);
  EXPECT_EQ(c.lbm.solid_operator, SolidOperator::sc1);
  EXPECT_EQ(c.lbm.threads, 1);
  EXPECT_EQ(c.dem.threads, 1);
  EXPECT_EQ(c.dem.backend, DemBackend::native);
  EXPECT_DOUBLE_EQ(c.dem.friction, 0.6);
  EXPECT_DOUBLE_EQ(c.dem.normal_stiffness_n_m, 2.0e8);
  EXPECT_EQ(c.dem.particles.shape.type, ShapeType::polygon);
  EXPECT_EQ(c.dem.particles.shape.polygon_sides, 8);
  EXPECT_DOUBLE_EQ(c.dem.particles.diameter.min_m, 2.14e-3);
  EXPECT_EQ(c.dem.particles.count, 2000);
  EXPECT_FALSE(c.dem.bond.has_value());  // omitted = unbonded
  EXPECT_DOUBLE_EQ(c.dem.specimen.compaction.stress_pa, 12.5e3);
  EXPECT_EQ(c.schedule.confining_stress_pa.size(), 9u);
  EXPECT_DOUBLE_EQ(c.schedule.confining_stress_pa.back(), 800e3);
  EXPECT_EQ(c.schedule.cycles_per_stage, 2000000);
  EXPECT_DOUBLE_EQ(c.criteria.catastrophic.produced_fraction, 0.10);
  EXPECT_EQ(c.output.dir, "results/p1");
  EXPECT_EQ(c.output.every, 10000);
  EXPECT_EQ(c.output.snapshot_every, 200000);
  ASSERT_TRUE(c.poiseuille.has_value());  // the kind's block, filled in although absent
  EXPECT_DOUBLE_EQ(c.poiseuille->width_m, 0.1);
  EXPECT_DOUBLE_EQ(c.poiseuille->length_m, 0.1);
  EXPECT_DOUBLE_EQ(c.poiseuille->pressure_difference_pa, 5.78e-3);
  EXPECT_DOUBLE_EQ(c.poiseuille->tolerance, 1e-9);
  EXPECT_EQ(c.poiseuille->max_steps, 3000000);
  EXPECT_FALSE(c.sedimentation.has_value());
  EXPECT_FALSE(c.biaxial.has_value());
}

TEST(CaseLoad, TheShippedCaseFilesAreValid) {
  const fs::path root = BDL_SOURCE_DIR;
  int seen = 0;
  for (const char* dir : {"cases/poiseuille", "cases/ci"}) {
    for (const auto& e : fs::directory_iterator(root / dir)) {
      if (e.path().extension() != ".yaml") continue;
      const auto r = try_load_case(e.path().string());
      EXPECT_TRUE(r.ok()) << e.path() << "\n" << joined(r);
      ++seen;
    }
  }
  EXPECT_GE(seen, 7);
  const Case trt = load_case((root / "cases/poiseuille/trt_h2mm.yaml").string());
  EXPECT_EQ(trt.lbm.collision, Collision::trt);
  EXPECT_DOUBLE_EQ(trt.lbm.spacing_m, 2e-3);
  EXPECT_DOUBLE_EQ(trt.lbm.tau, 0.8);
  const Case ci = load_case((root / "cases/ci/poiseuille.yaml").string());
  EXPECT_EQ(ci.lbm.collision, Collision::bgk);
  EXPECT_DOUBLE_EQ(ci.lbm.spacing_m, 5e-3);
}

TEST(CaseLoad, UnknownKeyNamesItsLineAndDottedPath) {
  const auto r = try_parse_case(std::string(kMinimal) +
                                    "  taux: 0.6\n"      // 5
                                    "dem:\n"             // 6
                                    "  particles:\n"     // 7
                                    "    colour: red\n", // 8
                                "case.yaml");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 2u) << joined(r);
  EXPECT_EQ(r.diagnostics[0].to_string(), "case.yaml:5: key 'lbm.taux': unknown key (did you mean 'lbm.tau'?)");
  EXPECT_EQ(r.diagnostics[1].origin, "case.yaml:8");
  EXPECT_EQ(r.diagnostics[1].key, "dem.particles.colour");
}

TEST(CaseLoad, WrongTypesAreRejected) {
  const auto r = try_parse_case(std::string(kMinimal) +
                                    "  tau: fast\n"            // 5
                                    "  threads: 1.5\n"         // 6
                                    "  density: \"803\"\n"     // 7
                                    "schedule:\n"              // 8
                                    "  stop_at_catastrophic: maybe\n"  // 9
                                    "  confining_stress: 5\n"  // 10
                                    "output: here\n",          // 11
                                "case.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has_line(r, "case.yaml:5: key 'lbm.tau': must be a number (got fast)")) << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:6: key 'lbm.threads': must be an integer (got 1.5)")) << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:7: key 'lbm.density': must be a number (got '803')")) << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:9: key 'schedule.stop_at_catastrophic': must be true or false (got maybe)"))
      << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:10: key 'schedule.confining_stress': must be a list of numbers (got 5)"))
      << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:11: key 'output': must be a map of keys (got here)")) << joined(r);
  EXPECT_EQ(r.diagnostics.size(), 6u) << joined(r);
}

TEST(CaseLoad, BondModelIsOneOfTwo) {
  const Case c = parse_case(kMinimal, "m.yaml", {"dem.bond={tensile_strength: 50, shear_strength: 50}"});
  ASSERT_TRUE(c.dem.bond.has_value());
  EXPECT_EQ(c.dem.bond->model, BondModel::contact);  // DESIGN.md's, by default
  EXPECT_FALSE(c.dem.specimen.balanced_load);
  const auto r = try_parse_case(std::string(kMinimal), "case.yaml", {"dem.bond={model: stiff}"});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(joined(r).find("dem.bond.model"), std::string::npos) << joined(r);
  EXPECT_NE(joined(r).find("must be one of contact, beam (got stiff)"), std::string::npos) << joined(r);
  EXPECT_EQ(c.dem.bond->shear_law, BondShearLaw::constant);  // DESIGN.md's, by default
  EXPECT_EQ(parse_case(kMinimal, "m.yaml", {"dem.bond={shear_strength: 50, shear_law: mohr_coulomb}"})
                .dem.bond->shear_law,
            BondShearLaw::mohr_coulomb);
  const auto l = try_parse_case(std::string(kMinimal), "case.yaml", {"dem.bond={shear_strength: 50, shear_law: jiang}"});
  ASSERT_FALSE(l.ok());
  EXPECT_NE(joined(l).find("dem.bond.shear_law"), std::string::npos) << joined(l);
  EXPECT_NE(joined(l).find("must be one of constant, mohr_coulomb (got jiang)"), std::string::npos) << joined(l);
  // Taking out the loose grains at the face needs bonds.
  const auto u = try_parse_case(std::string(kMinimal), "case.yaml", {"dem.specimen.drill_loose=true"});
  ASSERT_FALSE(u.ok());
  EXPECT_NE(joined(u).find("dem.specimen.drill_loose"), std::string::npos) << joined(u);
  EXPECT_TRUE(parse_case(kMinimal, "m.yaml",
                         {"dem.bond={tensile_strength: 50, shear_strength: 50}", "dem.specimen.drill_loose=true"})
                  .dem.specimen.drill_loose);
}

// `--set dem.bond.model=beam` on an unbonded case would create the bond block
// and bond the specimen at the default strengths; a block without a strength
// is refused instead, while one strength alone is enough.
TEST(CaseLoad, ABondBlockNamesItsStrength) {
  const auto r = try_parse_case(std::string(kMinimal), "case.yaml", {"dem.bond.model=beam"});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(joined(r).find("key 'dem.bond': gives neither tensile_strength nor shear_strength"), std::string::npos)
      << joined(r);
  EXPECT_FALSE(try_parse_case(std::string(kMinimal), "case.yaml", {"dem.bond={}"}).ok());
  const Case c = parse_case(kMinimal, "m.yaml", {"dem.bond={shear_strength: 80}", "dem.bond.model=beam"});
  ASSERT_TRUE(c.dem.bond.has_value());
  EXPECT_EQ(c.dem.bond->model, BondModel::beam);
  EXPECT_DOUBLE_EQ(c.dem.bond->shear_strength_n, 80);
}

TEST(CaseLoad, OutOfRangeValuesAreRejected) {
  const auto r = try_parse_case(std::string(kMinimal) +
                                    "  tau: 0.4\n"             // 5
                                    "  collision: mrt\n"       // 6
                                    "dem:\n"                   // 7
                                    "  local_damping: 1.5\n"   // 8
                                    "  particles: {count: 0}\n",  // 9
                                "case.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has_line(r, "case.yaml:5: key 'lbm.tau': must be > 0.5 (got 0.4)")) << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:6: key 'lbm.collision': must be one of bgk, trt (got mrt)")) << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:8: key 'dem.local_damping': must be in [0, 1] (got 1.5)")) << joined(r);
  EXPECT_TRUE(has_line(r, "case.yaml:9: key 'dem.particles.count': must be >= 1 (got 0)")) << joined(r);
}

TEST(CaseLoad, MissingRequiredKeysAreReported) {
  // Poiseuille needs the lattice spacing (the study varies it; the 0.2 mm
  // sand-production default would be a 500 x 500 lattice).
  const auto a = try_parse_case("name: p\nkind: poiseuille\nlbm:\n  tau: 0.8\n", "case.yaml");
  ASSERT_FALSE(a.ok());
  ASSERT_EQ(a.diagnostics.size(), 1u) << joined(a);
  EXPECT_EQ(a.diagnostics[0].to_string(), "case.yaml:3: key 'lbm.spacing': missing: required for kind poiseuille");

  const auto b = try_parse_case("kind: poiseuille\nlbm: {spacing: 5e-3}\n", "case.yaml");
  ASSERT_FALSE(b.ok());
  EXPECT_TRUE(has_line(b, "case.yaml:1: key 'name': missing: required")) << joined(b);

  // The same key is optional for another kind...
  EXPECT_TRUE(try_parse_case("name: s\nkind: sand_production\n", "case.yaml").ok());
  // ... and other kinds require their own keys.
  const auto c = try_parse_case("name: b\nkind: biaxial\nbiaxial:\n  confining_stress: 50e3\n", "case.yaml");
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(has_line(c, "case.yaml:3: key 'biaxial.strain_rate': missing: required for kind biaxial")) << joined(c);
  EXPECT_TRUE(has_line(c, "case.yaml:1: key 'dem.specimen.width': missing: required for kind biaxial")) << joined(c);
  // A block given for another kind is validated, but its required keys are not required.
  EXPECT_TRUE(try_parse_case(std::string(kMinimal) + "biaxial: {confining_stress: 100e3}\n", "case.yaml").ok());
  const auto d = try_parse_case(std::string(kMinimal) + "biaxial: {confining_stress: -1}\n", "case.yaml");
  EXPECT_TRUE(has_line(d, "case.yaml:5: key 'biaxial.confining_stress': must be > 0 (got -1)")) << joined(d);
  // An optional block, once given, needs its own required keys.
  const auto e = try_parse_case(std::string(kMinimal) + "dem:\n  particles:\n    layout: {array: square}\n",
                                "case.yaml");
  EXPECT_TRUE(has_line(e, "case.yaml:7: key 'dem.particles.layout.porosity': missing: required when "
                          "dem.particles.layout is given"))
      << joined(e);
}

TEST(CaseLoad, EveryProblemIsReportedInFileOrder) {
  const auto r = try_parse_case(
      "name: many\n"                   // 1
      "kind: poiseuille\n"             // 2
      "seed: -1\n"                     // 3
      "lbm:\n"                         // 4
      "  spacing: 5.0e-3\n"            // 5
      "  tau: 0.5\n"                   // 6
      "  viscosity: none\n"            // 7
      "poiseuille:\n"                  // 8
      "  width: 0.1\n"                 // 9
      "  lenght: 0.1\n"                // 10
      "  max_steps: 0\n",              // 11
      "case.yaml");
  ASSERT_FALSE(r.ok());
  const std::vector<std::string> expected{
      "case.yaml:3: key 'seed': must be >= 0 (got -1)",
      "case.yaml:6: key 'lbm.tau': must be > 0.5 (got 0.5)",
      "case.yaml:7: key 'lbm.viscosity': must be a number (got none)",
      "case.yaml:10: key 'poiseuille.lenght': unknown key (did you mean 'poiseuille.length'?)",
      "case.yaml:11: key 'poiseuille.max_steps': must be >= 1 (got 0)",
  };
  EXPECT_EQ(lines_of(r), expected);
  // The exception carries them all too.
  try {
    parse_case("name: x\nkind: poiseuille\nlbm: {spacing: 5e-3, tau: 0}\nfoo: 1\n", "f.yaml");
    FAIL() << "no CaseError";
  } catch (const CaseError& e) {
    EXPECT_EQ(e.diagnostics().size(), 2u);
    EXPECT_NE(std::string(e.what()).find("f.yaml:4: key 'foo': unknown key"), std::string::npos) << e.what();
  }
}

TEST(CaseLoad, SyntaxErrorsAndOtherFileProblems) {
  const auto r = try_parse_case("name: x\nkind: [poiseuille\n", "case.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics[0].origin.rfind("case.yaml:", 0), 0u);
  EXPECT_NE(r.diagnostics[0].message.find("syntax error"), std::string::npos);
  EXPECT_FALSE(try_parse_case("", "case.yaml").ok());
  EXPECT_FALSE(try_parse_case("- a\n- b\n", "case.yaml").ok());
  const auto missing = try_load_case("/nonexistent/case.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.diagnostics[0].to_string().find("cannot read"), std::string::npos);
  const auto dup = try_parse_case(std::string(kMinimal) + "  spacing: 2e-3\n", "case.yaml");
  EXPECT_TRUE(has_line(dup, "case.yaml:5: key 'lbm.spacing': appears twice")) << joined(dup);
}

TEST(CaseLoad, PoiseuilleNeedsWholeCellsAcrossAndAlong) {
  const auto r = try_parse_case("name: p\nkind: poiseuille\nlbm:\n  spacing: 3e-3\n", "case.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.diagnostics[0].to_string().find("poiseuille.width / lbm.spacing"), std::string::npos) << joined(r);
  EXPECT_EQ(r.diagnostics[0].key, "lbm.spacing");
  // 0.1 / 1e-3 is not exactly 100 in binary, but within 1e-9.
  EXPECT_TRUE(try_parse_case("name: p\nkind: poiseuille\nlbm: {spacing: 1.0e-3}\n", "case.yaml").ok());
  const auto narrow = try_parse_case("name: p\nkind: poiseuille\nlbm: {spacing: 0.05}\n", "case.yaml");
  EXPECT_FALSE(narrow.ok());
}

TEST(CaseLoad, ShapeIsExactlyOneOfThree) {
  const std::string base = "name: s\nkind: sand_production\ndem:\n  particles:\n";
  auto circle = try_parse_case(base + "    shape: {circle: true}\n", "c.yaml");
  ASSERT_TRUE(circle.ok()) << joined(circle);
  EXPECT_EQ(circle.value->dem.particles.shape.type, ShapeType::circle);
  auto poly = try_parse_case(base + "    shape: {vertices: [[0, 0], [1, 0], [0, 1]]}\n", "c.yaml");
  ASSERT_TRUE(poly.ok()) << joined(poly);
  EXPECT_EQ(poly.value->dem.particles.shape.vertices_m.size(), 3u);
  auto cw = try_parse_case(base + "    shape: {vertices: [[0, 0], [0, 1], [1, 0]]}\n", "c.yaml");
  EXPECT_TRUE(has_line(cw, "c.yaml:5: key 'dem.particles.shape.vertices': must be a convex polygon listed "
                           "counter-clockwise"))
      << joined(cw);
  auto two = try_parse_case(base + "    shape: {polygon: 6, circle: true}\n", "c.yaml");
  EXPECT_TRUE(has_line(two, "c.yaml:5: key 'dem.particles.shape': must have exactly one of polygon, vertices, "
                            "circle (got 2)"))
      << joined(two);
  auto tri = try_parse_case(base + "    shape: {polygon: 2}\n", "c.yaml");
  EXPECT_FALSE(tri.ok());
}

TEST(CaseLoad, CrossChecks) {
  const auto liggghts = try_parse_case("name: s\nkind: sand_production\ndem: {backend: liggghts}\n", "c.yaml");
  EXPECT_TRUE(has_line(liggghts, "c.yaml:3: key 'dem.liggghts.script': missing: required for dem.backend liggghts"))
      << joined(liggghts);
  // What LIGGGHTS-PUBLIC cannot do, refused at validation.
  const std::string lg = "name: s\nkind: sand_production\ndem:\n  backend: liggghts\n  liggghts: {script: a.in}\n";
  const auto bonded = try_parse_case(lg + "  bond: {tensile_strength: 50, shear_strength: 50}\n  particles: {shape: "
                                          "{circle: true}}\n", "c.yaml");
  EXPECT_TRUE(has_line(bonded, "c.yaml:6: key 'dem.bond': not available with dem.backend liggghts: LIGGGHTS-PUBLIC "
                               "has no breakable bond model (leave dem.bond out, or use dem.backend native)"))
      << joined(bonded);
  const auto octagons = try_parse_case(lg, "c.yaml");
  EXPECT_NE(joined(octagons).find("'dem.particles.shape': must be {circle: true} with dem.backend liggghts"),
            std::string::npos)
      << joined(octagons);
  const auto discs = try_parse_case(lg + "  particles: {shape: {circle: true}}\n", "c.yaml");
  EXPECT_TRUE(discs.ok()) << joined(discs);
  const auto limited = try_parse_case(lg + "  particles: {shape: {circle: true}}\n  specimen: {boundary_speed_limit: 0.5}\n",
                                      "c.yaml");
  EXPECT_NE(joined(limited).find("'dem.specimen.boundary_speed_limit': not available with dem.backend liggghts"),
            std::string::npos)
      << joined(limited);
  const auto zero = try_parse_case("name: s\nkind: sand_production\ndem: {specimen: {boundary_speed_limit: 0}}\n",
                                   "c.yaml");
  EXPECT_FALSE(zero.ok());
  EXPECT_NE(joined(zero).find("boundary_speed_limit"), std::string::npos) << joined(zero);
  const auto biaxial_limited = try_parse_case("name: s\nkind: biaxial\ndem: {specimen: {width: 0.07, height: 0.14, "
                                              "boundary_speed_limit: 0.5}}\nbiaxial: {confining_stress: 5.0e4}\n",
                                              "c.yaml");
  EXPECT_NE(joined(biaxial_limited).find("'dem.specimen.boundary_speed_limit': only for kind sand_production"),
            std::string::npos)
      << joined(biaxial_limited);
  // Omitted, it is not written: a checkpoint's case text from before the key still matches.
  const auto plain = try_parse_case("name: s\nkind: sand_production\n", "c.yaml");
  ASSERT_TRUE(plain.ok()) << joined(plain);
  EXPECT_EQ(emit_case_yaml(*plain.value).find("boundary_speed_limit"), std::string::npos);
  const auto biaxial = try_parse_case("name: s\nkind: biaxial\ndem:\n  backend: liggghts\n  liggghts: {script: a.in}\n"
                                      "  particles: {shape: {circle: true}}\n  specimen: {width: 0.07, height: 0.14}\n"
                                      "biaxial: {confining_stress: 5.0e4}\n",
                                      "c.yaml");
  EXPECT_NE(joined(biaxial).find("liggghts is not available for kind biaxial"), std::string::npos) << joined(biaxial);
  const auto sed = try_parse_case("name: s\nkind: sedimentation\nsedimentation: {duration: 1.0}\n", "c.yaml");
  EXPECT_FALSE(sed.ok());
  EXPECT_NE(joined(sed).find("'dem.particles.count': must be 1 for kind sedimentation"), std::string::npos)
      << joined(sed);
  const auto sed_ok = try_parse_case(
      "name: s\nkind: sedimentation\ndem:\n  particles: {shape: {polygon: 20}, diameter: {min: 2.5e-3, max: 2.5e-3}, "
      "count: 1}\nsedimentation: {duration: 1.0}\n",
      "c.yaml");
  ASSERT_TRUE(sed_ok.ok()) << joined(sed_ok);
  EXPECT_DOUBLE_EQ(sed_ok.value->sedimentation->gravity_m_s2[1], -9.81);
  const auto stress = try_parse_case("name: s\nkind: sand_production\nschedule: {confining_stress: [2, 1]}\n", "c.yaml");
  EXPECT_FALSE(stress.ok());
}

TEST(CaseOverrides, SetValuesAreAppliedBeforeValidation) {
  const auto r = try_parse_case(kMinimal, "case.yaml",
                                {"lbm.tau=0.6", "lbm.collision=trt", "seed=7", "poiseuille.width=0.2",
                                 "schedule.confining_stress=[1e3, 2e3]", "dem.bond={tensile_strength: 500}"});
  ASSERT_TRUE(r.ok()) << joined(r);
  const Case& c = *r.value;
  EXPECT_DOUBLE_EQ(c.lbm.tau, 0.6);
  EXPECT_EQ(c.lbm.collision, Collision::trt);
  EXPECT_EQ(c.seed, 7u);
  EXPECT_DOUBLE_EQ(c.poiseuille->width_m, 0.2);
  EXPECT_DOUBLE_EQ(c.lbm.spacing_m, 5e-3);  // untouched
  EXPECT_EQ(c.schedule.confining_stress_pa, (std::vector<double>{1e3, 2e3}));
  ASSERT_TRUE(c.dem.bond.has_value());
  EXPECT_DOUBLE_EQ(c.dem.bond->tensile_strength_n, 500);
  EXPECT_DOUBLE_EQ(c.dem.bond->shear_strength_n, 50);
  // ~ drops a key: its default applies again.
  const auto d = try_parse_case(std::string(kMinimal) + "  tau: 0.9\n", "case.yaml", {"lbm.tau=~"});
  ASSERT_TRUE(d.ok()) << joined(d);
  EXPECT_DOUBLE_EQ(d.value->lbm.tau, 0.521);
}

TEST(CaseOverrides, UnknownOrBadOverridesNameTheOverride) {
  const auto r = try_parse_case(kMinimal, "case.yaml", {"lbm.taux=0.6", "lbm.tau=0.4", "noequals", "lbm.tau="});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(lines_of(r), (std::vector<std::string>{
                             "--set lbm.taux=0.6: key 'lbm.taux': unknown key (did you mean 'lbm.tau'?)",
                             "--set lbm.tau=0.4: key 'lbm.tau': must be > 0.5 (got 0.4)",
                             "--set noequals: expected KEY=VALUE",
                             "--set lbm.tau=: key 'lbm.tau': no value after '=' (use ~ to drop the key and use its "
                             "default)",
                         }));
  const auto scalar_parent = try_parse_case(kMinimal, "case.yaml", {"name.x=1"});
  EXPECT_FALSE(scalar_parent.ok());
}

TEST(CaseYaml, EmittedCaseLoadsAsTheSameStruct) {
  const std::string full =
      "name: rt\n"
      "kind: sand_production\n"
      "seed: 12345\n"
      "dem:\n"
      "  backend: native\n"
      "  liggghts: {script: cases/liggghts/ring.in}\n"
      "  bond: {tensile_strength: 500, shear_strength: 400, model: beam}\n"
      "  particles:\n"
      "    shape: {vertices: [[0.001, 0], [0, 0.001], [-0.001, 0], [0, -0.001]]}\n"
      "    diameter: {min: 1.0e-3, max: 2.0e-3}\n"
      "    layout: {array: square, porosity: 0.4}\n"
      "  specimen: {width: 0.1, height: 0.2, balanced_load: true, drill_loose: true}\n"
      "lbm:\n"
      "  spacing: 1.0e-4\n"
      "  tau: 0.6\n"
      "  collision: trt\n"
      "  weighting: b2\n"
      "  solid_operator: sc3\n"
      "  threads: 2\n"
      "schedule: {confining_stress: [1.0e5, 2.5e5], pressure_ramp: [0, 3000.5], stop_at_catastrophic: false}\n"
      "output: {dir: 'out dir/with: colon', every: 7, snapshot_every: 0}\n"
      "sedimentation: {duration: 0.5, start: [0.005, 0.03]}\n"
      "ucs: {strain_rate: 0.01}\n"
      "permeability: {pressure_gradient: 12.5, axis: y}\n";
  const Case a = parse_case(full, "full.yaml", {"lbm.viscosity=1.0e-6", "criteria.catastrophic.produced_fraction=0.3"});
  const std::string text = emit_case_yaml(a, {"header line"});
  EXPECT_EQ(text.rfind("# header line\n", 0), 0u) << text;
  EXPECT_NE(text.find("tau: 0.6"), std::string::npos) << text;
  const Case b = parse_case(text, "emitted.yaml");
  EXPECT_EQ(a, b) << text;
  EXPECT_EQ(emit_case_yaml(b), emit_case_yaml(a));
  EXPECT_EQ(b.output.dir, "out dir/with: colon");
  EXPECT_DOUBLE_EQ(b.lbm.viscosity_m2_s, 1.0e-6);
  EXPECT_FALSE(b.biaxial.has_value());
  EXPECT_TRUE(b.ucs.has_value());
  EXPECT_FALSE(b.ucs->max_axial_strain.has_value());
  ASSERT_TRUE(b.dem.bond.has_value());
  EXPECT_EQ(b.dem.bond->model, BondModel::beam);
  EXPECT_TRUE(b.dem.specimen.balanced_load);
  EXPECT_TRUE(b.dem.specimen.drill_loose);

  // The minimal case: every default is written out, and reads back the same.
  const Case m = parse_case(kMinimal, "m.yaml");
  const std::string mt = emit_case_yaml(m);
  for (const char* key : {"seed: 42", "friction: 0.6", "tau: 0.521", "dir: results/p1", "pressure_difference: 0.00578",
                          "max_steps: 3000000", "polygon: 8"}) {
    EXPECT_NE(mt.find(key), std::string::npos) << key << "\n" << mt;
  }
  EXPECT_EQ(parse_case(mt, "m2.yaml"), m) << mt;
  EXPECT_EQ(mt.find("bond"), std::string::npos) << mt;  // unbonded stays unbonded
}

TEST(CaseYaml, SchemaReferenceListsEveryKey) {
  const std::string ref = schema_reference();
  for (const char* key : {"`lbm.tau`", "`poiseuille.tolerance`", "`dem.particles.layout.porosity`",
                          "`criteria.catastrophic.stress_relaxation`", "`lbm.threads`"}) {
    EXPECT_NE(ref.find(key), std::string::npos) << key;
  }
}

TEST(CaseYaml, TheModuleReadmeListsEveryKey) {
  std::ifstream in(fs::path(BDL_SOURCE_DIR) / "orchestrator" / "README.md");
  std::stringstream readme;
  readme << in.rdbuf();
  std::stringstream ref(schema_reference());
  std::string line;
  int keys = 0;
  while (std::getline(ref, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::string key = line.substr(0, line.find('`', 3) + 1);
    EXPECT_NE(readme.str().find(key + " |"), std::string::npos) << key << " is not in orchestrator/README.md";
    ++keys;
  }
  EXPECT_GT(keys, 50);
}

}  // namespace
}  // namespace bdl::orchestrator
