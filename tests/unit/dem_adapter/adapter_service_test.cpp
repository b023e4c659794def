// bdl::dem_adapter::Service in-process over the native backend: Hello first,
// the backend names, dt_dem0 of a single disc, a vertex-list rectangle under
// servo and velocity walls, bond breaks of a drilled ring reported once each
// with consistent counts, zones and broken-bond fractions, a refused prepare
// that keeps the previous specimen, two identical runs giving identical
// states, and a checkpoint read back running on to the bit.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>
#include <set>
#include <string>

#include "bdl/dem_adapter/native_backend.hpp"
#include "bdl/dem_adapter/backends.hpp"
#include "bdl/dem_adapter/service.hpp"
#include "bdl/protocol/transport.hpp"
#include "bdl/test/dem_config.hpp"

namespace bdl::dem_adapter {
namespace {

using protocol::RequestError;

v1::DemConfig config(std::uint32_t count, double bond_strength) {
  return test::study_dem_config(count, bond_strength, 7);
}

v1::DemPrepare ring(bool bond, bool drill) {
  v1::DemPrepare q;
  q.mutable_ring()->set_outer_radius_m(0.018);
  q.mutable_ring()->set_cavity_diameter_m(8e-3);
  q.mutable_compaction()->set_stress_pa(12.5e3);
  q.mutable_compaction()->set_friction(0.3);
  q.mutable_compaction()->set_target_void_ratio(0.2);
  q.set_bond(bond);
  q.set_drill(drill);
  return q;
}

class Fixture {
 public:
  Fixture() : service(make_backend("native")) {
    spdlog::set_level(spdlog::level::warn);  // the service logs every request at info
    req.mutable_hello()->set_protocol_version(protocol::kProtocolVersion);
    service.handle(req, rep);
  }
  const v1::Reply& send(const v1::Request& r) {
    service.handle(r, rep);
    return rep;
  }
  const v1::Reply& configure(const v1::DemConfig& c) {
    *req.mutable_configure_dem() = c;
    return send(req);
  }
  const v1::Reply& prepare(const v1::DemPrepare& p) {
    *req.mutable_prepare_dem() = p;
    return send(req);
  }
  const v1::Reply& run(std::uint64_t cycles, const v1::DemLoad& load) {
    req.mutable_run_dem()->set_cycles(cycles);
    *req.mutable_run_dem()->mutable_load() = load;
    return send(req);
  }
  const v1::Reply& state() {
    req.mutable_dem_state();
    return send(req);
  }
  const v1::Reply& save_state(const std::string& path) {
    req.mutable_save_state()->set_path(path);
    return send(req);
  }
  const v1::Reply& load_state(const std::string& path) {
    req.mutable_load_state()->set_path(path);
    return send(req);
  }
  Service service;
  v1::Request req;
  v1::Reply rep;
};

v1::DemLoad ring_stress(double s) {
  v1::DemLoad l;
  l.set_kind(v1::DemLoad::KIND_RING_STRESS);
  l.set_stress_pa(s);
  return l;
}

TEST(AdapterService, HelloComesFirstAndBackendsAreNamed) {
  Service s(make_backend("native"));
  v1::Request req;
  v1::Reply rep;
  *req.mutable_configure_dem() = config(10, 0);
  try {
    s.handle(req, rep);
    FAIL() << "expected a refusal before Hello";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_BAD_STATE);
  }
  req.mutable_hello()->set_protocol_version(protocol::kProtocolVersion);
  EXPECT_TRUE(s.handle(req, rep));
  EXPECT_EQ(rep.hello().role(), v1::ROLE_DEM_ADAPTER);
  req.mutable_shutdown();
  EXPECT_FALSE(s.handle(req, rep));
  EXPECT_TRUE(rep.has_ack());
  if (has_liggghts_backend()) {
    EXPECT_STREQ(make_backend("liggghts")->name(), "liggghts");
  } else {
    try {
      (void)make_backend("liggghts");
      FAIL();
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()),
                "the liggghts backend is not built here (libliggghts-dev was not found at build time)");
    }
  }
  EXPECT_THROW((void)make_backend("lammps"), std::invalid_argument);
}

TEST(AdapterService, TimeStepOfOneDiscIsSafetyTimesSqrtMassOverStiffness) {
  Fixture f;
  auto c = config(1, 0);
  c.mutable_particles()->set_circle(true);
  c.mutable_particles()->set_diameter_min_m(2e-3);
  c.mutable_particles()->set_diameter_max_m(2e-3);
  c.mutable_material()->set_shear_stiffness_n_m(4e8);  // the larger stiffness counts
  const auto& r = f.configure(c).dem_configured();
  const double m = std::numbers::pi * 1e-6 * 3000;
  EXPECT_EQ(r.grains(), 1u);
  EXPECT_NEAR(r.mass_min_kg(), m, 1e-12 * m);
  EXPECT_NEAR(r.dt_dem0_s(), 0.2 * std::sqrt(m / 4e8), 1e-18);
  EXPECT_NEAR(r.solid_area_m2(), std::numbers::pi * 1e-6, 1e-18);
  // Missing blocks and bad values are refused with a reason.
  c.clear_material();
  EXPECT_THROW(f.configure(c), RequestError);
  c = config(10, 0);
  c.mutable_material()->set_local_damping(1.5);
  EXPECT_THROW(f.configure(c), RequestError);
  c = config(10, 0);
  c.mutable_particles()->clear_shape();
  EXPECT_THROW(f.configure(c), RequestError);
}

TEST(AdapterService, VertexListRectangleRunsUnderServoAndVelocityWalls) {
  Fixture f;
  auto c = config(120, 0);
  auto* v = c.mutable_particles()->mutable_vertices();
  for (auto [x, y] : {std::pair{0.0, 0.0}, {2.0, 0.0}, {2.5, 1.0}, {1.0, 1.6}, {-0.3, 0.9}}) {
    v->add_x(x);  // any scale: the drawn diameter sets the size
    v->add_y(y);
  }
  ASSERT_EQ(f.configure(c).dem_configured().grains(), 120u);
  v1::DemPrepare p;
  p.mutable_rectangle()->set_width_m(0.02);
  p.mutable_rectangle()->set_height_m(0.04);
  p.mutable_compaction()->set_stress_pa(12.5e3);
  p.mutable_compaction()->set_friction(0.05);
  p.mutable_compaction()->set_target_void_ratio(0.25);
  p.mutable_compaction()->set_max_cycles(100000);
  const auto pr = f.prepare(p).dem_prepared();
  EXPECT_EQ(pr.grains(), 120u);
  EXPECT_GT(pr.width_m(), 0.0);
  EXPECT_GT(pr.height_m(), 1.5 * pr.width_m());  // placed at aspect 2 (compaction does not keep it)
  EXPECT_TRUE(std::isfinite(pr.void_ratio()));

  v1::DemLoad walls;
  walls.set_kind(v1::DemLoad::KIND_WALLS);
  for (int k = 0; k < 4; ++k) {
    auto* w = walls.add_walls();
    w->set_mode(v1::DemWall::MODE_SERVO);
    w->set_target_stress_pa(12.5e3);
  }
  const auto s1 = f.run(1000, walls).dem_status();
  EXPECT_EQ(s1.cycle(), pr.cycles() + 1000);
  EXPECT_GT(s1.mean_stress_pa(), 0.0);
  EXPECT_NEAR(s1.area_m2(), pr.width_m() * pr.height_m(), 0.05 * s1.area_m2());
  // Top wall pushing down at 5 mm/s, the others fixed: the specimen is loaded harder.
  for (auto& w : *walls.mutable_walls()) w.set_mode(v1::DemWall::MODE_FIXED);
  walls.mutable_walls(3)->set_mode(v1::DemWall::MODE_VELOCITY);
  walls.mutable_walls(3)->set_velocity_m_s(5e-3);
  const double dt = s1.time_step_s();
  const auto s2 = f.run(4000, walls).dem_status();
  EXPECT_NEAR(s2.area_m2(), s1.area_m2() - pr.width_m() * 5e-3 * 4000 * dt, 0.02 * s1.area_m2());
  EXPECT_GT(s2.mean_stress_pa(), s1.mean_stress_pa());
  walls.mutable_walls()->RemoveLast();
  EXPECT_THROW(f.run(10, walls), RequestError);
  EXPECT_THROW(f.run(10, ring_stress(1e3)), RequestError);  // not a ring
}

TEST(AdapterService, BondBreaksAreReportedOnceWithConsistentCountsAndZones) {
  Fixture f;
  f.configure(config(150, 50));
  const auto pr = f.prepare(ring(true, true)).dem_prepared();
  ASSERT_GT(pr.bonds_intact(), 100u);
  // The study's 50 N bonds fail around this small cavity under 12.5 kPa.
  const auto s = f.run(2000, ring_stress(12.5e3)).dem_status();
  const std::uint32_t broken = s.bonds_broken_tensile() + s.bonds_broken_shear();
  ASSERT_GT(broken, 0u);
  EXPECT_EQ(s.bonds_intact() + broken, pr.bonds_intact());
  ASSERT_EQ(static_cast<std::uint32_t>(s.event_cycle_size()), broken);
  std::uint32_t tensile = 0;
  double r_t = 0;
  for (int k = 0; k < s.event_cycle_size(); ++k) {
    EXPECT_GE(s.event_cycle(k), pr.cycles());
    EXPECT_LT(s.event_cycle(k), s.cycle());
    if (s.event_type(k) == v1::BOND_BREAK_TENSILE) {
      ++tensile;
      r_t += std::hypot(s.event_x(k), s.event_y(k));
    }
  }
  EXPECT_EQ(tensile, s.bonds_broken_tensile());
  if (tensile > 0) {
    EXPECT_NEAR(s.r_tensile_m(), r_t / tensile, 1e-12);
  }
  EXPECT_GT(s.r_tensile_m() + s.r_shear_m(), 0.0);
  EXPECT_LT(s.r_tensile_m(), pr.radius_m());
  EXPECT_LT(s.r_shear_m(), pr.radius_m());

  const auto st = f.state().dem_state();
  double sum = 0;
  for (double b : st.broken_bond_fraction()) {
    EXPECT_GE(b, 0.0);
    EXPECT_LE(b, 1.0);
    sum += b;
  }
  EXPECT_GT(sum, 0.0);

  const auto again = f.run(0, ring_stress(12.5e3)).dem_status();
  EXPECT_EQ(again.event_cycle_size(), 0);
  EXPECT_EQ(again.bonds_broken_tensile(), s.bonds_broken_tensile());
  EXPECT_DOUBLE_EQ(again.r_tensile_m(), s.r_tensile_m());
}

TEST(AdapterService, RefusedPrepareKeepsThePreviousSpecimen) {
  Fixture f;
  f.configure(config(60, 0));
  EXPECT_THROW(f.prepare(ring(true, false)), RequestError);  // no bond strengths configured
  EXPECT_THROW(f.state(), RequestError);                     // nothing prepared yet
  const auto pr = f.prepare(ring(false, false)).dem_prepared();
  v1::DemPrepare bad;
  bad.mutable_rectangle()->set_width_m(0.01);
  bad.mutable_rectangle()->set_height_m(0.01);
  *bad.mutable_compaction() = ring(false, false).compaction();
  bad.set_drill(true);
  try {
    f.prepare(bad);
    FAIL() << "expected a refusal";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("ring"), std::string::npos) << e.what();
  }
  EXPECT_EQ(static_cast<std::uint32_t>(f.state().dem_state().id_size()), pr.grains());
}

// The prepared ring's outline: its largest reach is the farthest vertex of
// any grain (read back from the grains' outlines, no step between), its least
// one no larger, and a ring of 150 grains is round to within a quarter.
TEST(AdapterService, TheRingsOutlineIsReported) {
  Fixture f;
  f.configure(config(150, 0));
  const auto pr = f.prepare(ring(false, false)).dem_prepared();
  ASSERT_GT(pr.outline_reach_max_m(), 0.0);
  f.req.mutable_dem_state()->set_outlines(true);
  const auto st = f.send(f.req).dem_state();
  ASSERT_GT(st.outline_x_size(), 0);
  double far = 0;
  for (int k = 0; k < st.outline_x_size(); ++k) far = std::max(far, std::hypot(st.outline_x(k), st.outline_y(k)));
  EXPECT_NEAR(pr.outline_reach_max_m(), far, 1e-12);
  EXPECT_GT(pr.outline_reach_min_m(), 0.5 * pr.outline_reach_max_m());
  EXPECT_LE(pr.outline_reach_min_m(), pr.outline_reach_max_m());
  // The reached area's disc lies within the farthest reach (its outline
  // points stand out by an equivalent radius, at most 3 % of a grain more).
  EXPECT_LT(pr.radius_m(), pr.outline_reach_max_m() + 1e-4);
  EXPECT_NEAR(pr.outline_fourfold(), 1.0, 0.25);
}

// The study compacts with other damping than it tests with: a compaction
// damping changes the preparation only, and one outside [0, 1] is refused.
TEST(AdapterService, ACompactionDampingChangesThePreparationAndIsRangeChecked) {
  Fixture f;
  f.configure(config(60, 0));
  const auto plain = f.prepare(ring(false, false)).dem_prepared();
  v1::DemPrepare damped = ring(false, false);
  damped.mutable_compaction()->set_local_damping(0.1);  // the material's (Table 2): the same preparation
  const auto same = f.prepare(damped).dem_prepared();
  EXPECT_EQ(same.cycles(), plain.cycles());
  EXPECT_EQ(same.void_ratio(), plain.void_ratio());
  damped.mutable_compaction()->set_local_damping(0.7);
  const auto heavy = f.prepare(damped).dem_prepared();
  EXPECT_NE(heavy.cycles(), plain.cycles());
  damped.mutable_compaction()->set_local_damping(1.5);
  try {
    f.prepare(damped);
    FAIL() << "expected a refusal";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("local damping"), std::string::npos) << e.what();
  }
}

TEST(AdapterService, SameRequestsGiveBitIdenticalStates) {
  auto run_once = [] {
    Fixture f;
    f.configure(config(80, 200));
    f.prepare(ring(true, true));
    f.run(500, ring_stress(20e3));
    return f.state().dem_state();
  };
  const auto a = run_once(), b = run_once();
  ASSERT_EQ(a.id_size(), b.id_size());
  ASSERT_GT(a.id_size(), 0);
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
}

// SaveState / LoadState: a drilled, bonded ring written mid-run (bonds
// breaking, boundary grains detected 250 cycles before) and read into a
// fresh service configured alike (on two threads) runs on as the one that
// wrote it: the same status, break events and state, to the bit; the events
// handed out before the save are not handed out again. A service configured
// otherwise, and a file that is not a checkpoint, are refused.
TEST(AdapterService, ACheckpointReadBackRunsOnToTheBit) {
  const std::string path = testing::TempDir() + "adapter_service_checkpoint.state";
  Fixture a;
  a.configure(config(150, 50));
  a.prepare(ring(true, true));
  a.run(750, ring_stress(12.5e3));
  ASSERT_TRUE(a.save_state(path).has_ack());
  const auto sa = a.run(1250, ring_stress(12.5e3)).dem_status();
  ASSERT_GT(sa.event_cycle_size(), 0) << "no bond broke after the save: the events are not tested";
  const auto xa = a.state().dem_state();

  Fixture b;
  v1::DemConfig two = config(150, 50);
  two.set_threads(2);
  b.configure(two);
  const auto back = b.load_state(path).dem_prepared();
  EXPECT_EQ(back.grains(), static_cast<std::uint32_t>(xa.id_size()));
  const auto sb = b.run(1250, ring_stress(12.5e3)).dem_status();
  EXPECT_EQ(sa.SerializeAsString(), sb.SerializeAsString());
  EXPECT_EQ(xa.SerializeAsString(), b.state().dem_state().SerializeAsString());

  Fixture c;
  c.configure(config(150, 60));
  EXPECT_THROW(c.load_state(path), RequestError);
  Fixture d;
  d.configure(config(150, 50));
  EXPECT_THROW(d.load_state(path + ".missing"), RequestError);
}

// dem.bond.model and dem.specimen.balanced_load reach the DEM: the same
// specimen under the same load moves differently with each (and alike when
// neither is asked for, above).
TEST(AdapterService, TheBondModelAndTheBalancedLoadsReachTheDem) {
  auto run_with = [](v1::BondModel model, bool balanced) {
    Fixture f;
    v1::DemConfig c = config(80, 200);
    c.mutable_bond()->set_model(model);
    f.configure(c);
    v1::DemPrepare p = ring(true, true);
    p.mutable_ring()->set_balanced_load(balanced);
    EXPECT_TRUE(f.prepare(p).has_dem_prepared()) << f.rep.DebugString();
    const std::uint32_t bonds = f.rep.dem_prepared().bonds();
    f.run(500, ring_stress(20e3));
    auto s = f.state().dem_state();
    return std::pair{bonds, s.SerializeAsString()};
  };
  const auto contact = run_with(v1::BOND_MODEL_CONTACT, false), beam = run_with(v1::BOND_MODEL_BEAM, false),
             balanced = run_with(v1::BOND_MODEL_CONTACT, true);
  // The preparation is the same (bonds are made alike; balancing starts after compaction).
  EXPECT_EQ(contact.first, beam.first);
  EXPECT_EQ(contact.first, balanced.first);
  EXPECT_NE(contact.second, beam.second);
  EXPECT_NE(contact.second, balanced.second);
}

// dem.specimen.boundary_speed_limit reaches the DEM: an unbonded ring of 80
// grains whose load jumps from 12.5 to 400 kPa rushes in; with its boundary
// grains held to 0.05 m/s, it moves far slower, and each request reports the
// grain-cycles the limit left unloaded. The limit is range-checked.
TEST(AdapterService, TheBoundarySpeedLimitReachesTheDem) {
  struct Peak {
    double kinetic_energy = 0;  // J
    std::uint64_t unloaded = 0;  // grain-cycles, summed over the requests
  };
  auto peak_kinetic_energy = [](double limit) {
    Fixture f;
    f.configure(config(80, 0));
    EXPECT_TRUE(f.prepare(ring(false, true)).has_dem_prepared()) << f.rep.DebugString();
    v1::DemLoad l = ring_stress(400e3);
    l.set_boundary_speed_limit_m_s(limit);
    Peak p;
    for (int k = 0; k < 20; ++k) {
      const auto& st = f.run(50, l).dem_status();
      p.kinetic_energy = std::max(p.kinetic_energy, st.kinetic_energy_j());
      p.unloaded += st.boundary_unloaded();
    }
    return p;
  };
  const Peak free = peak_kinetic_energy(0), limited = peak_kinetic_energy(0.05);
  std::cout << "[ measured ] peak kinetic energy after a jump to 400 kPa: " << free.kinetic_energy << " J free, "
            << limited.kinetic_energy << " J with the boundary held to 0.05 m/s, which left grains unloaded in "
            << limited.unloaded << " grain-cycles of 1000 cycles\n";
  EXPECT_LT(limited.kinetic_energy, 0.1 * free.kinetic_energy);
  // Each request reports the grain-cycles the limit unloaded: none without it.
  EXPECT_EQ(free.unloaded, 0u);
  EXPECT_GT(limited.unloaded, 0u);
  Fixture f;
  f.configure(config(80, 0));
  ASSERT_TRUE(f.prepare(ring(false, true)).has_dem_prepared());
  v1::DemLoad bad = ring_stress(20e3);
  bad.set_boundary_speed_limit_m_s(-1);
  EXPECT_THROW(f.run(10, bad), RequestError);
}

// A checkpoint written while the limit holds grains back runs on to the bit:
// which grains carry a boundary load is found again from the state read back.
TEST(AdapterService, ACheckpointReadBackRunsOnUnderTheBoundarySpeedLimit) {
  const std::string path = testing::TempDir() + "adapter_service_speed_limit.state";
  v1::DemLoad l = ring_stress(400e3);
  l.set_boundary_speed_limit_m_s(0.05);
  Fixture a;
  a.configure(config(80, 0));
  ASSERT_TRUE(a.prepare(ring(false, true)).has_dem_prepared());
  a.run(120, l);  // the first re-detection at the new stress, then 120 cycles of the rush
  ASSERT_TRUE(a.save_state(path).has_ack());
  a.run(300, l);
  const auto xa = a.state().dem_state();
  Fixture b;
  b.configure(config(80, 0));
  ASSERT_TRUE(b.load_state(path).has_dem_prepared());
  b.run(300, l);
  EXPECT_EQ(xa.SerializeAsString(), b.state().dem_state().SerializeAsString());
}

// A run without the limit after one with it loads every boundary grain from
// its first step, as a run from the same state read back does (the limit's
// last step may have left grains unloaded). A limit with another load than
// RING_STRESS is refused.
TEST(AdapterService, ARunWithoutTheLimitAfterOneWithItLoadsEveryBoundaryGrain) {
  const std::string path = testing::TempDir() + "adapter_service_limit_off.state";
  v1::DemLoad limited = ring_stress(400e3);
  limited.set_boundary_speed_limit_m_s(0.05);
  Fixture a;
  a.configure(config(80, 0));
  ASSERT_TRUE(a.prepare(ring(false, true)).has_dem_prepared());
  a.run(120, limited);
  ASSERT_TRUE(a.save_state(path).has_ack());
  a.run(50, ring_stress(400e3));
  Fixture b;
  b.configure(config(80, 0));
  ASSERT_TRUE(b.load_state(path).has_dem_prepared());
  b.run(50, ring_stress(400e3));
  EXPECT_EQ(a.state().dem_state().SerializeAsString(), b.state().dem_state().SerializeAsString());
  v1::DemLoad none;
  none.set_kind(v1::DemLoad::KIND_NONE);
  none.set_boundary_speed_limit_m_s(0.5);
  EXPECT_THROW(a.run(10, none), RequestError);
}

// dem.bond.shear_law reaches the DEM: 20 N bonds under 60 kPa, where a
// contact carries more than that; bonds that add friction to their strength
// lose fewer of them in shear.
TEST(AdapterService, TheBondShearLawReachesTheDem) {
  auto broken_in_shear = [](v1::BondShearLaw law) {
    Fixture f;
    v1::DemConfig c = config(80, 20);
    c.mutable_bond()->set_shear_law(law);
    f.configure(c);
    EXPECT_TRUE(f.prepare(ring(true, true)).has_dem_prepared()) << f.rep.DebugString();
    return f.run(2000, ring_stress(60e3)).dem_status().bonds_broken_shear();
  };
  const std::uint32_t constant = broken_in_shear(v1::BOND_SHEAR_LAW_CONSTANT),
                      mohr_coulomb = broken_in_shear(v1::BOND_SHEAR_LAW_MOHR_COULOMB);
  std::cout << "[ measured ] bonds broken in shear: constant " << constant << ", mohr_coulomb " << mohr_coulomb
            << "\n";
  EXPECT_GT(constant, 0u);
  EXPECT_LT(mohr_coulomb, constant);
}

// dem.specimen.drill_loose: the drilling also takes out the face's grains
// without a bond, and says how many; refused without bonds. The ring is
// compacted only to a target of 0.34, so that its core is still loose and
// its face has such grains (2 of the 9 drilled; targets of 0.32-0.40 give the
// same): settled at 0.2 this one has none, and since the narrow phase
// rebuilds the overlap from its crossing edges, neither has it at 0.30.
TEST(AdapterService, DrillingTheLooseGrainsAtTheFaceIsCountedApart) {
  auto prepare = [](bool loose, double bond) {
    Fixture f;
    f.configure(config(120, bond));
    v1::DemPrepare p = ring(bond > 0, true);
    p.mutable_compaction()->set_target_void_ratio(0.34);
    p.mutable_ring()->set_drill_loose(loose);
    return f.prepare(p);
  };
  const v1::Reply plain = prepare(false, 200), loose = prepare(true, 200);
  ASSERT_TRUE(plain.has_dem_prepared()) << plain.DebugString();
  ASSERT_TRUE(loose.has_dem_prepared()) << loose.DebugString();
  const auto &a = plain.dem_prepared(), &b = loose.dem_prepared();
  std::printf("120 grains, 8 mm cavity: drilled %u, of them loose at the face %u\n", b.drilled(), b.drilled_loose());
  EXPECT_EQ(a.drilled_loose(), 0u);
  EXPECT_GT(b.drilled_loose(), 0u);
  EXPECT_EQ(b.drilled(), a.drilled() + b.drilled_loose());
  EXPECT_EQ(b.grains() + b.drilled_loose(), a.grains());
  EXPECT_EQ(b.bonds_intact(), a.bonds_intact());  // loose grains hold no bond
  try {
    prepare(true, 0);
    FAIL() << "expected a refusal";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("drill_loose"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bdl::dem_adapter
