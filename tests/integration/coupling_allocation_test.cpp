// "No per-exchange allocation on either side once running": the dem_adapter
// service (native backend, 150 grains of a drilled ring under the ring load)
// and the lbm_server service, in one process over tcp://127.0.0.1, each on
// its own thread. Global operator new is replaced by one that counts per
// thread; after a warm-up (buffers grown, the neighbour list built), a
// coupled run of 100 exchanges must not call it at all on the lbm_server
// thread, and on the dem_adapter thread only for what is not per exchange:
// the run request's own status report and the ring's boundary re-detection
// (every 500 DEM cycles), so far fewer times than there are exchanges.
// libzmq's own buffers come from malloc inside the library and are not ours
// to count.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include "bdl/dem_adapter/backends.hpp"
#include "bdl/dem_adapter/service.hpp"
#include "bdl/lbm/service.hpp"
#include "bdl/protocol/transport.hpp"
#include "bdl/test/dem_config.hpp"

namespace {
thread_local std::uint64_t t_allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace bdl {
namespace {

TEST(CouplingAllocation, SteadyExchangesAllocateNothingOnEitherSide) {
  spdlog::set_level(spdlog::level::warn);
  protocol::Context ctx;
  protocol::Server server(ctx, "tcp://127.0.0.1:*", {.name = "lbm_server"});
  lbm::Service lbm;
  std::atomic<bool> counting{false};
  std::atomic<std::uint64_t> server_allocations{0};
  std::thread t([&] {
    server.serve([&](const v1::Request& req, v1::Reply& rep) {
      const std::uint64_t before = t_allocations;
      const bool go_on = lbm.handle(req, rep);
      if (counting.load() && req.has_step()) server_allocations += t_allocations - before;
      return go_on;
    });
  });

  // The orchestrator's part, done here by hand: configure the lattice.
  {
    protocol::Client c(ctx, server.endpoint(), {.peer_name = "lbm_server"});
    c.handshake(v1::ROLE_ORCHESTRATOR, v1::ROLE_LBM_SERVER);
    v1::Request req;
    auto* cfg = req.mutable_configure_lbm();
    cfg->set_spacing_m(2e-4);
    cfg->set_tau(0.521);
    cfg->set_density_kg_m3(803);
    cfg->set_viscosity_m2_s(3e-5);
    cfg->mutable_domain()->set_x_min(-0.03);
    cfg->mutable_domain()->set_y_min(-0.03);
    cfg->mutable_domain()->set_x_max(0.03);
    cfg->mutable_domain()->set_y_max(0.03);
    cfg->set_hydraulic_radius_multiplier(0.8);
    cfg->set_depth_m(1.0);
    cfg->set_expected_velocity_m_s(0.01);
    cfg->set_characteristic_length_m(3e-3);
    auto* r = cfg->add_pressure_regions();
    r->set_name("outer");
    r->set_kind(v1::PressureRegion::KIND_FRAME);
    r->mutable_box()->set_x_min(-0.025);
    r->mutable_box()->set_y_min(-0.025);
    r->mutable_box()->set_x_max(0.025);
    r->mutable_box()->set_y_max(0.025);
    r->set_pressure_pa(500);
    v1::Reply rep;
    c.call(req, rep);
    ASSERT_TRUE(rep.has_configured());
    const double dt_lb = rep.configured().dt_s();

    dem_adapter::Service dem(dem_adapter::make_backend("native"));
    v1::Request q;
    v1::Reply a;
    q.mutable_hello()->set_protocol_version(protocol::kProtocolVersion);
    dem.handle(q, a);
    *q.mutable_configure_dem() = test::study_dem_config(150, 500, 3);
    dem.handle(q, a);
    auto* p = q.mutable_prepare_dem();
    p->mutable_ring()->set_outer_radius_m(0.018);
    p->mutable_ring()->set_cavity_diameter_m(8e-3);
    p->mutable_compaction()->set_stress_pa(12.5e3);
    p->mutable_compaction()->set_friction(0.3);
    p->mutable_compaction()->set_target_void_ratio(0.2);
    p->set_bond(true);
    p->set_drill(true);
    dem.handle(q, a);
    auto* cp = q.mutable_couple_dem();
    cp->set_lbm_endpoint(server.endpoint());
    cp->set_lbm_time_step_s(dt_lb);
    dem.handle(q, a);
    const std::uint32_t n_sub = a.dem_coupled().sub_steps();
    auto* run = q.mutable_run_dem();
    run->set_coupled(true);
    run->mutable_load()->set_kind(v1::DemLoad::KIND_RING_STRESS);
    run->mutable_load()->set_stress_pa(12.5e3);
    run->set_cycles(200 * n_sub);  // warm-up: arrays grown, contact lists at size
    dem.handle(q, a);
    ASSERT_EQ(a.dem_status().exchanges(), 200u);

    constexpr std::uint64_t kExchanges = 100;
    run->set_cycles(kExchanges * n_sub);
    counting = true;
    const std::uint64_t before = t_allocations;
    dem.handle(q, a);
    const std::uint64_t dem_allocations = t_allocations - before;
    counting = false;
    EXPECT_EQ(a.dem_status().exchanges(), 200u + kExchanges);
    EXPECT_EQ(server_allocations.load(), 0u) << "lbm_server side, over " << kExchanges << " exchanges";
    const std::uint64_t reloads = kExchanges * n_sub / 500 + 1;
    EXPECT_LT(dem_allocations, kExchanges / 4) << "dem_adapter side allocates per exchange";
    std::printf("allocations over %llu exchanges (n_sub %u, %llu ring re-detections): dem_adapter %llu, "
                "lbm_server %llu\n",
                static_cast<unsigned long long>(kExchanges), n_sub, static_cast<unsigned long long>(reloads),
                static_cast<unsigned long long>(dem_allocations),
                static_cast<unsigned long long>(server_allocations.load()));
  }
  server.stop();
  t.join();
}

}  // namespace
}  // namespace bdl
