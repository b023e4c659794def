// dem_adapter as a real process (native backend; the handshake, version,
// malformed-frame and SIGTERM checks are in server_contract_test.cpp):
// requests out of order, a small bonded and drilled ring (150 octagons
// compacted at 12.5 kPa with friction 0.3) prepared, run under its ring
// stress, queried and thinned; the liggghts backend's refusals.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "bdl/protocol/transport.hpp"
#include "bdl/test/dem_config.hpp"
#include "bdl/test/server_process.hpp"

namespace bdl {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// dem_adapter on an ipc:// socket in a fresh folder; killed on destruction.
class AdapterProcess : public test::ServerProcess {
 public:
  explicit AdapterProcess(const std::string& backend = "native")
      : test::ServerProcess(BDL_DEM_ADAPTER_EXE, "dem_adapter", {"--backend", backend}) {}
};

protocol::ClientOptions options(std::chrono::milliseconds timeout = 10s) {
  return {.peer_name = "dem_adapter", .timeout = timeout};
}

v1::Hello connect(protocol::Client& c) { return test::connect(c, v1::ROLE_DEM_ADAPTER); }

constexpr double kCavityDiameter = 8e-3;

// 150 octagons of the study's sizes and material. Bonds of 500 N: with the
// study's 50 N this small ring (cavity three grains wide, hoop stress about
// twice the 12.5 kPa at its wall) fails within 2000 cycles after drilling.
v1::DemConfig small_config() {
  v1::DemConfig c = test::study_dem_config(150, 500, 7);
  c.set_threads(1);
  return c;
}

// A ring about 18 mm in radius at void ratio 0.2 (150 grains of about
// 5.9e-6 m2 each), compacted at 12.5 kPa with friction 0.3, bonded, drilled.
v1::DemPrepare small_ring() {
  v1::DemPrepare q;
  q.mutable_ring()->set_outer_radius_m(0.018);
  q.mutable_ring()->set_cavity_diameter_m(kCavityDiameter);
  auto* c = q.mutable_compaction();
  c->set_stress_pa(12.5e3);
  c->set_friction(0.3);
  c->set_target_void_ratio(0.20);
  c->set_max_cycles(200000);
  q.set_bond(true);
  q.set_drill(true);
  return q;
}

TEST(DemAdapter, RequestsOutOfOrderOrInvalidAreRefusedClearly) {
  AdapterProcess adapter;
  protocol::Context ctx;
  protocol::Client client(ctx, adapter.endpoint(), options());
  connect(client);
  v1::Request req;
  v1::Reply rep;
  const auto expect_error = [&](v1::Error::Code code, const std::string& words) {
    try {
      client.call(req, rep);
      ADD_FAILURE() << "expected an error reply";
    } catch (const protocol::RemoteError& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  *req.mutable_prepare_dem() = small_ring();
  expect_error(v1::Error::CODE_BAD_STATE, "not configured");
  req.mutable_run_dem()->set_cycles(10);
  expect_error(v1::Error::CODE_BAD_STATE, "DemPrepare");
  auto bad = small_config();
  bad.mutable_particles()->set_polygon_sides(2);
  *req.mutable_configure_dem() = bad;
  expect_error(v1::Error::CODE_INVALID_ARGUMENT, "3 sides");
  req.mutable_advance()->set_steps(1);
  expect_error(v1::Error::CODE_INVALID_ARGUMENT, "lbm_server");
  *req.mutable_configure_dem() = small_config();
  client.call(req, rep);
  ASSERT_TRUE(rep.has_dem_configured());
  EXPECT_EQ(rep.dem_configured().grains(), 150u);
  // dt_dem0 = 0.2 sqrt(m_min / k_n), m_min >= the smallest octagon's mass.
  const double r_min = 0.5 * 2.14e-3, r_max = 0.5 * 3.56e-3;
  const double oct = 2 * std::sqrt(2.0);  // regular octagon area / r^2
  EXPECT_GE(rep.dem_configured().mass_min_kg(), oct * r_min * r_min * 3000 * (1 - 1e-12));
  EXPECT_LE(rep.dem_configured().mass_min_kg(), oct * r_max * r_max * 3000);
  EXPECT_NEAR(rep.dem_configured().dt_dem0_s(), 0.2 * std::sqrt(rep.dem_configured().mass_min_kg() / 2e8), 1e-18);
}

TEST(DemAdapter, RingIsPreparedRunUnderItsStressQueriedAndThinned) {
  AdapterProcess adapter;
  protocol::Context ctx;
  protocol::Client client(ctx, adapter.endpoint(), options(60s));
  connect(client);
  v1::Request req;
  v1::Reply rep;
  *req.mutable_configure_dem() = small_config();
  client.call(req, rep);
  ASSERT_TRUE(rep.has_dem_configured());

  *req.mutable_prepare_dem() = small_ring();
  client.call(req, rep);
  ASSERT_TRUE(rep.has_dem_prepared());
  const auto p = rep.dem_prepared();
  std::cout << "[ measured ] 150 octagons, ring, 12.5 kPa, friction 0.3: void ratio " << p.void_ratio() << " after "
            << p.cycles() << " cycles, radius " << p.radius_m() << " m, " << p.bonds() << " bonds (" << p.bonds_intact() << " after drilling), " << p.drilled()
            << " drilled, " << p.wall_time_s() << " s\n";
  EXPECT_NEAR(p.void_ratio(), 0.20, 0.03);
  EXPECT_GT(p.cycles(), 0u);
  EXPECT_GT(p.bonds(), 100u);
  EXPECT_GT(p.drilled(), 0u);
  EXPECT_EQ(p.grains() + p.drilled(), 150u);
  EXPECT_NEAR(p.radius_m(), 0.018, 0.25 * 0.018);
  EXPECT_GT(p.dt_dem0_s(), 0.0);

  req.mutable_run_dem()->set_cycles(2000);
  req.mutable_run_dem()->mutable_load()->set_kind(v1::DemLoad::KIND_RING_STRESS);
  req.mutable_run_dem()->mutable_load()->set_stress_pa(12.5e3);
  const auto t0 = std::chrono::steady_clock::now();
  client.call(req, rep);
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(rep.has_dem_status());
  const auto st = rep.dem_status();
  std::cout << "[ measured ] 2000 cycles under 12.5 kPa: " << run_s << " s, mean stress " << st.mean_stress_pa()
            << " Pa (sxx " << st.sxx_pa() << ", syy " << st.syy_pa() << ", sxy " << st.sxy_pa() << "), bonds "
            << st.bonds_intact() << " intact, " << st.bonds_broken_tensile() << " tensile, "
            << st.bonds_broken_shear() << " shear (r_tensile " << st.r_tensile_m() << " m, r_shear " << st.r_shear_m()
            << " m), kinetic energy " << st.kinetic_energy_j() << " J\n";
  EXPECT_EQ(st.cycle(), p.cycles() + 2000);
  EXPECT_NEAR(st.time_s() - static_cast<double>(p.cycles()) * p.dt_dem0_s(), 2000 * p.dt_dem0_s(),
              1e-6 * st.time_s());
  for (double s : {st.sxx_pa(), st.syy_pa(), st.sxy_pa(), st.mean_stress_pa(), st.kinetic_energy_j()})
    EXPECT_TRUE(std::isfinite(s)) << s;
  EXPECT_GT(st.mean_stress_pa(), 0.0);  // compressed
  EXPECT_GT(st.area_m2(), 0.0);
  EXPECT_EQ(st.grains(), p.grains());
  EXPECT_LT(p.bonds_intact(), p.bonds());  // the drilled grains took theirs
  EXPECT_LE(st.bonds_intact(), p.bonds_intact());
  const int n_events = st.event_cycle_size();
  EXPECT_EQ(static_cast<std::uint32_t>(n_events), st.bonds_broken_tensile() + st.bonds_broken_shear());
  EXPECT_EQ(st.event_grain_size(), n_events);
  EXPECT_EQ(st.event_x_size(), n_events);
  EXPECT_EQ(st.event_y_size(), n_events);
  EXPECT_EQ(st.event_type_size(), n_events);
  EXPECT_EQ(st.bonds_intact() + st.bonds_broken_tensile() + st.bonds_broken_shear(), p.bonds_intact());

  // A status-only run: no cycles, no events repeated.
  req.mutable_run_dem()->set_cycles(0);
  client.call(req, rep);
  ASSERT_TRUE(rep.has_dem_status());
  EXPECT_EQ(rep.dem_status().cycle(), st.cycle());
  EXPECT_EQ(rep.dem_status().event_cycle_size(), 0);

  req.mutable_dem_state();
  client.call(req, rep);
  ASSERT_TRUE(rep.has_dem_state());
  const auto s = rep.dem_state();
  const int n = s.id_size();
  ASSERT_EQ(static_cast<std::uint32_t>(n), p.grains());
  for (int len : {s.x_size(), s.y_size(), s.angle_size(), s.vx_size(), s.vy_size(), s.omega_size(),
                  s.broken_bond_fraction_size()})
    ASSERT_EQ(len, n);
  // Not checked: that no grain centre is in the cavity. A bondless grain at
  // the cavity face may drift in during the hold (dem_adapter/README.md,
  // "The study's ring under its boundary load"); removing it is the
  // orchestrator's erosion, not the adapter's. Counted for the log.
  int in_cavity = 0;
  for (int k = 0; k < n; ++k) {
    ASSERT_TRUE(std::isfinite(s.x(k)) && std::isfinite(s.y(k)) && std::isfinite(s.vx(k)));
    if (std::hypot(s.x(k), s.y(k)) < 0.5 * kCavityDiameter) ++in_cavity;
    EXPECT_GE(s.broken_bond_fraction(k), 0.0);
    EXPECT_LE(s.broken_bond_fraction(k), 1.0);
    if (k > 0) {
      EXPECT_LT(s.id(k - 1), s.id(k));
    }
  }

  std::cout << "[ measured ] grain centres in the cavity after the 2000 cycles: " << in_cavity << "\n";

  // Remove three grains; an unknown id removes nothing.
  std::vector<std::uint32_t> gone = {s.id(0), s.id(n / 2), s.id(n - 1)};
  req.mutable_remove_grains()->add_id(999999);
  try {
    client.call(req, rep);
    ADD_FAILURE() << "expected an error for an unknown id";
  } catch (const protocol::RemoteError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("999999"), std::string::npos) << e.what();
  }
  req.mutable_remove_grains()->Clear();
  for (auto id : gone) req.mutable_remove_grains()->add_id(id);
  client.call(req, rep);
  ASSERT_TRUE(rep.has_ack());
  req.mutable_dem_state();
  client.call(req, rep);
  ASSERT_TRUE(rep.has_dem_state());
  EXPECT_EQ(rep.dem_state().id_size(), n - 3);
  std::set<std::uint32_t> left(rep.dem_state().id().begin(), rep.dem_state().id().end());
  for (auto id : gone) EXPECT_EQ(left.count(id), 0u);

  // The run goes on without them.
  req.mutable_run_dem()->set_cycles(100);
  req.mutable_run_dem()->mutable_load()->set_kind(v1::DemLoad::KIND_RING_STRESS);
  req.mutable_run_dem()->mutable_load()->set_stress_pa(12.5e3);
  client.call(req, rep);
  ASSERT_TRUE(rep.has_dem_status());
  EXPECT_EQ(rep.dem_status().grains(), p.grains() - 3);
  // WALLS needs a rectangle.
  req.mutable_run_dem()->mutable_load()->set_kind(v1::DemLoad::KIND_WALLS);
  EXPECT_THROW(client.call(req, rep), protocol::RemoteError);

  req.mutable_shutdown();
  client.call(req, rep);
  EXPECT_EQ(adapter.wait_exit(5s), 0);
}

// The liggghts backend starts where libliggghts was built in; what
// LIGGGHTS-PUBLIC cannot do (bonds, polygons) is refused at configure, in
// one line, and the process keeps serving.
TEST(DemAdapter, LiggghtsBackendRefusesBondsAndPolygonsInOneLine) {
  AdapterProcess adapter("liggghts");
  protocol::Context ctx;
  protocol::Client client(ctx, adapter.endpoint(), options());
  connect(client);
  v1::Request req;
  v1::Reply rep;
  *req.mutable_configure_dem() = small_config();  // bonded octagons
  req.mutable_configure_dem()->mutable_liggghts()->set_script("units si\n");
  try {
    client.call(req, rep);
    FAIL() << "a bonded configuration was accepted";
  } catch (const protocol::RemoteError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("the liggghts backend has no breakable bonds"), std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  req.mutable_configure_dem()->clear_bond();
  try {
    client.call(req, rep);
    FAIL() << "octagons were accepted";
  } catch (const protocol::RemoteError& e) {
    EXPECT_NE(std::string(e.what()).find("set dem.particles.shape to {circle: true}"), std::string::npos)
        << e.what();
  }
  req.mutable_shutdown();
  client.call(req, rep);
  EXPECT_EQ(adapter.wait_exit(5s), 0);
}

}  // namespace
}  // namespace bdl
