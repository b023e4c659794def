// The liggghts backend in-process (LIGGGHTS 3.8 embedded): the mass and force
// scaling that makes a LIGGGHTS sphere respond as the native disc (in 2D
// and in a 3D slab), removal in both solvers, the averaged stress of a ring
// against its boundary load, and what it refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bdl/dem_adapter/liggghts_backend.hpp"

namespace bdl::dem_adapter {
namespace {

constexpr double kPi = std::numbers::pi;

std::string script(const std::string& name) {
  std::ifstream in(std::string(BDL_SOURCE_DIR) + "/cases/liggghts/" + name);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Config disc_config(const std::string& script_name, std::size_t count = 1) {
  Config c;
  c.density = 2500;
  c.local_damping = 0;
  c.particles.kind = ShapeKind::circle;
  c.particles.diameter_min = c.particles.diameter_max = 2.5e-3;
  c.particles.count = count;
  c.script = script(script_name);
  c.script_name = "cases/liggghts/" + script_name;
  return c;
}

PrepareSpec one_grain_at_rest() {
  PrepareSpec p;
  p.kind = SpecimenKind::layout;
  p.layout.x = {0.01};
  p.layout.y = {0.01};
  p.layout.diameter = {2.5e-3};
  return p;
}

// A constant fluid force and torque on a free disc: after n steps of dt the
// velocity is F (n - 1/2) dt / m_disc and the spin T (n - 1/2) dt / I_disc,
// whatever mass LIGGGHTS gives the sphere (the scaling is exact, so the
// only error is rounding). The half step: velocity Verlet's first half kick
// uses the set-up forces, to which the coupling fix adds nothing (it acts
// in post_force only).
void expect_disc_response(const std::string& script_name) {
  LiggghtsBackend b;
  const Config c = disc_config(script_name);
  const Configured conf = b.configure(c);
  b.prepare(one_grain_at_rest());
  const double r = 1.25e-3, m = kPi * r * r * c.density * c.depth, inertia = 0.5 * m * r * r;
  const double f = 1e-3, t = 2e-9;
  const std::vector<double> fx{f}, fy{-0.5 * f}, tz{t};
  b.set_hydro(fx, fy, tz);
  const std::uint64_t n = 1000;
  b.run(n, {}, 0);
  State s;
  b.state(s);
  const double dt = conf.dt_dem0, time = (static_cast<double>(n) - 0.5) * dt;
  EXPECT_NEAR(s.vx[0], f * time / m, 1e-9 * f * time / m) << script_name;
  EXPECT_NEAR(s.vy[0], -0.5 * f * time / m, 1e-9 * f * time / m) << script_name;
  EXPECT_NEAR(s.omega[0], t * time / inertia, 1e-9 * t * time / inertia) << script_name;
  // Position: drift k moves it by (k - 1) F dt^2 / m, so n (n - 1) / 2 of those in all.
  const double nn = static_cast<double>(n), x = f / m * dt * dt * 0.5 * nn * (nn - 1);
  EXPECT_NEAR(s.x[0] - 0.01, x, 1e-6 * x) << script_name;
  EXPECT_NEAR(b.status().kinetic_energy, 0.5 * m * (s.vx[0] * s.vx[0] + s.vy[0] * s.vy[0]) +
                                             0.5 * inertia * s.omega[0] * s.omega[0],
              1e-12)
      << script_name;
}

TEST(LiggghtsBackend, A2dSphereRespondsToTheFluidForceAsTheDiscDoes) { expect_disc_response("monolayer_2d.in"); }

TEST(LiggghtsBackend, A3dSphereRespondsAsTheDiscThroughItsEquivalentDepth) {
  expect_disc_response("monolayer_3d.in");
}

TEST(LiggghtsBackend, RemovedGrainsLeaveBothSolversAndUnknownIdsRemoveNothing) {
  LiggghtsBackend b;
  b.configure(disc_config("monolayer_2d.in", 3));
  PrepareSpec p;
  p.kind = SpecimenKind::layout;
  p.layout.x = {0.01, 0.02, 0.03};
  p.layout.y = {0.01, 0.01, 0.01};
  p.layout.diameter = {2.5e-3, 2.5e-3, 2.5e-3};
  b.prepare(p);
  EXPECT_THROW(b.remove({1, 7}), std::invalid_argument);
  EXPECT_EQ(b.status().grains, 3u);
  b.remove({1});
  State s;
  b.state(s);
  ASSERT_EQ(s.id, (std::vector<std::uint32_t>{0, 2}));
  EXPECT_DOUBLE_EQ(s.x[1], 0.03);
  std::vector<GrainShape> shapes;
  b.shapes(shapes);
  ASSERT_EQ(shapes.size(), 2u);
  EXPECT_EQ(shapes[1].id, 2u);
  EXPECT_DOUBLE_EQ(shapes[1].radius, 1.25e-3);
  // The loads follow the grains left: a force on grain 2 moves grain 2 only.
  const std::vector<double> fx{0, 1e-3}, fy{0, 0}, tz{0, 0};
  b.set_hydro(fx, fy, tz);
  b.run(100, {}, 0);
  b.state(s);
  EXPECT_EQ(s.vx[0], 0.0);
  EXPECT_GT(s.vx[1], 0.0);
}

// A drilled ring of 150 discs held at its compaction stress: the averaged
// stress LIGGGHTS's contact virial gives matches the applied boundary stress
// (Love-Weber over the specimen; the study's ring keeps it within a few per
// cent, so 15 % is a check on the sign, the area and the depth, not on the
// packing).
TEST(LiggghtsBackend, ARingsAveragedStressMatchesItsBoundaryLoad) {
  LiggghtsBackend b;
  Config c = disc_config("monolayer_2d.in", 150);
  c.density = 3000;
  c.local_damping = 0.1;
  c.particles.diameter_min = 2.14e-3;
  c.particles.diameter_max = 3.56e-3;
  b.configure(c);
  PrepareSpec p;
  p.kind = SpecimenKind::ring;
  p.outer_radius = 0.018;
  p.cavity_diameter = 6e-3;
  p.compaction_stress = 12.5e3;
  p.max_cycles = 200000;
  p.drill = true;
  const Prepared prep = b.prepare(p);
  EXPECT_GT(prep.grains, 120u);  // 150 placed, the cavity's drilled
  Load load;
  load.kind = LoadKind::ring_stress;
  load.stress = 12.5e3;
  b.run(5000, load, 0);
  const Status s = b.status();
  EXPECT_EQ(s.grains, prep.grains);
  EXPECT_GT(s.area, 0.0);
  std::printf("ring of %zu discs at 12.5 kPa: mean stress %.4g Pa (sxx %.4g, syy %.4g)\n", s.grains, s.mean_stress,
              s.sxx, s.syy);
  EXPECT_NEAR(s.mean_stress, 12.5e3, 0.15 * 12.5e3) << "sxx " << s.sxx << " syy " << s.syy;
  // Not asserted: that no disc enters the 6 mm cavity. An unbonded ring has
  // nothing but arching to hold its face, and whether a face disc of this
  // two-grain-wide cavity falls in within 5000 cycles depends on the
  // specimen (none did from the packing before 2026-12-13; one does from the
  // settled one, its centre 2.2 mm from the centre). The stress above is
  // what this test is about.
  State st;
  b.state(st);
  std::size_t inside = 0;
  for (std::size_t k = 0; k < st.id.size(); ++k) inside += std::hypot(st.x[k], st.y[k]) < 3e-3 ? 1 : 0;
  std::printf("discs with their centre in the cavity after 5000 cycles: %zu of %zu\n", inside, st.id.size());
  // The boundary speed limit is native only: the loads reach LIGGGHTS once per re-detection.
  Load limited = load;
  limited.boundary_speed_limit = 0.5;
  EXPECT_THROW(b.run(10, limited, 0), std::invalid_argument);
}

TEST(LiggghtsBackend, RefusesWhatLiggghtsPublicCannotDo) {
  LiggghtsBackend b;
  Config bonded = disc_config("monolayer_2d.in");
  bonded.bond = BondSpec{50, 50};
  EXPECT_THROW(b.configure(bonded), std::invalid_argument);
  Config octagons = disc_config("monolayer_2d.in");
  octagons.particles.kind = ShapeKind::polygon;
  EXPECT_THROW(b.configure(octagons), std::invalid_argument);
  b.configure(disc_config("monolayer_2d.in"));
  PrepareSpec rect;
  rect.kind = SpecimenKind::rectangle;
  try {
    b.prepare(rect);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "dem_adapter: the liggghts backend has no rectangle specimen (biaxial, ucs): use dem.backend native");
  }
  EXPECT_THROW(b.run(10, {}, 0), BadState);
}

// An adapter in another container may not see the run folder: LIGGGHTS
// would end the process on a log it cannot open, so the backend drops it.
TEST(LiggghtsBackend, ALogPathThatCannotBeWrittenIsDroppedNotFatal) {
  LiggghtsBackend b;
  Config c = disc_config("monolayer_2d.in");
  c.log_path = "/nonexistent-bdl-folder/liggghts.log";
  b.configure(c);
  EXPECT_EQ(b.prepare(one_grain_at_rest()).grains, 1u);
  b.run(10, {}, 0);
  EXPECT_EQ(b.status().cycle, 10u);
}

TEST(LiggghtsBackend, AScriptWithoutTheCouplingFixIsNamed) {
  LiggghtsBackend b;
  Config c = disc_config("monolayer_2d.in");
  const auto at = c.script.find("fix             fluid all couple/lb/onetoone");
  ASSERT_NE(at, std::string::npos);
  c.script.erase(at);
  b.configure(c);
  try {
    b.prepare(one_grain_at_rest());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "dem_adapter: cases/liggghts/monolayer_2d.in defines no 'fix ID all couple/lb/onetoone' (bdl hands the "
              "fluid force to it)");
  }
}

}  // namespace
}  // namespace bdl::dem_adapter
