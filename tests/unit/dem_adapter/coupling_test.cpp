// The dem_adapter's side of the data plane, against a stand-in lbm_server on
// a thread (tcp://127.0.0.1:*, port read back) that records what it is sent
// and answers every step with a prescribed force:
//  * DemCouple: Hello with the DEM role, every grain's shape registered under
//    its id (polygon vertices or disc radius), n_sub = ceil(dt_lb / dt_dem0)
//    and dt_dem = dt_lb / n_sub (eqs. 16-17 of the study);
//  * a coupled run of N cycles makes ceil(N / n_sub) exchanges, each sending
//    the live grains' poses and velocities;
//  * the force is held over the sub-steps: a free disc under a constant force
//    F gains exactly F t / m (the central-difference update is exact for a
//    constant force), with gravity reduced by buoyancy on top;
//  * removed grains leave the next batch, and a silent server is named.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <numbers>
#include <thread>
#include <vector>

#include "bdl/dem_adapter/backends.hpp"
#include "bdl/dem_adapter/service.hpp"
#include "bdl/protocol/transport.hpp"

namespace bdl::dem_adapter {
namespace {

using protocol::RequestError;

// Answers like an lbm_server: Hello, RegisterShapes (recorded), and steps
// with force (fx, fy) and torque t on every particle.
class FakeLbm {
 public:
  explicit FakeLbm(double fx, double fy, double t, bool silent = false)
      : server_(ctx_, "tcp://127.0.0.1:*", {.name = "fake lbm_server", .poll_interval = std::chrono::milliseconds(20)}),
        fx_(fx), fy_(fy), t_(t), silent_(silent) {
    thread_ = std::thread([this] {
      server_.serve([this](const v1::Request& req, v1::Reply& rep) {
        std::lock_guard lock(mutex_);
        if (req.has_hello()) {
          hello_role = req.hello().role();
          rep.mutable_hello()->set_protocol_version(protocol::kProtocolVersion);
          rep.mutable_hello()->set_role(v1::ROLE_LBM_SERVER);
          rep.mutable_hello()->set_software_version("fake");
        } else if (req.has_register_shapes()) {
          shapes.assign(req.register_shapes().shapes().begin(), req.register_shapes().shapes().end());
          rep.mutable_ack();
        } else if (req.has_step()) {
          if (silent_ && steps >= 2) {
            stalled.store(true);
            std::this_thread::sleep_for(std::chrono::milliseconds(1500));
          }
          ++steps;
          last_ids.assign(req.step().id().begin(), req.step().id().end());
          last_y.assign(req.step().y().begin(), req.step().y().end());
          auto* f = rep.mutable_forces();
          const int n = req.step().id_size();
          f->mutable_id()->CopyFrom(req.step().id());
          f->mutable_fx()->Resize(n, fx_);
          f->mutable_fy()->Resize(n, fy_);
          f->mutable_torque()->Resize(n, t_);
          for (int k = 0; k < n; ++k) {
            f->set_fx(k, fx_);
            f->set_fy(k, fy_);
            f->set_torque(k, t_);
          }
          f->set_step(steps);
          f->set_max_mach(0.01);
          f->set_fluid_mass_kg(1.0);
        } else {
          throw RequestError(v1::Error::CODE_INVALID_ARGUMENT, "fake: unexpected request");
        }
        return true;
      });
    });
  }
  ~FakeLbm() {
    server_.stop();
    thread_.join();
  }
  std::string endpoint() const { return server_.endpoint(); }

  std::mutex mutex_;
  v1::Role hello_role = v1::ROLE_UNSPECIFIED;
  std::vector<v1::Shape> shapes;
  std::uint64_t steps = 0;
  std::vector<std::uint32_t> last_ids;
  std::vector<double> last_y;
  std::atomic<bool> stalled{false};  // silent: holding back the answer to a step

 private:
  protocol::Context ctx_;
  protocol::Server server_;
  double fx_, fy_, t_;
  bool silent_;
  std::thread thread_;
};

struct Adapter {
  explicit Adapter(std::function<bool()> stopped = {}) : service(make_backend("native"), std::move(stopped)) {
    spdlog::set_level(spdlog::level::warn);
    req.mutable_hello()->set_protocol_version(protocol::kProtocolVersion);
    service.handle(req, rep);
  }
  const v1::Reply& send() {
    service.handle(req, rep);
    return rep;
  }
  Service service;
  v1::Request req;
  v1::Reply rep;
};

// Discs of diameter d (or regular n-gons), density rho, no damping, at the
// given places, no container.
v1::DemConfig config(std::uint32_t count, double d, int sides, double rho) {
  v1::DemConfig c;
  c.set_depth_m(1.0);
  auto* m = c.mutable_material();
  m->set_density_kg_m3(rho);
  m->set_normal_stiffness_n_m(2e8);
  m->set_shear_stiffness_n_m(2e8);
  m->set_friction(0.6);
  m->set_local_damping(0.0);
  c.set_time_step_safety(0.2);
  auto* p = c.mutable_particles();
  if (sides > 0) p->set_polygon_sides(static_cast<std::uint32_t>(sides));
  else p->set_circle(true);
  p->set_diameter_min_m(d);
  p->set_diameter_max_m(d);
  p->set_count(count);
  return c;
}

v1::DemPrepare layout(const std::vector<std::pair<double, double>>& at, double d) {
  v1::DemPrepare p;
  auto* l = p.mutable_layout();
  for (auto [x, y] : at) {
    l->add_x(x);
    l->add_y(y);
    l->add_diameter_m(d);
  }
  return p;
}

TEST(Coupling, CoupleRegistersEveryShapeAndChoosesTheSubSteps) {
  FakeLbm lbm(0, 0, 0);
  Adapter a;
  *a.req.mutable_configure_dem() = config(3, 2e-3, 8, 2500);
  a.send();
  *a.req.mutable_prepare_dem() = layout({{0, 0}, {0.01, 0}, {0.02, 0}}, 2e-3);
  const double dt0 = a.send().dem_prepared().dt_dem0_s();
  ASSERT_GT(dt0, 0);
  const double dt_lb = 37.3 * dt0;
  auto* c = a.req.mutable_couple_dem();
  c->set_lbm_endpoint(lbm.endpoint());
  c->set_lbm_time_step_s(dt_lb);
  const auto& r = a.send();
  ASSERT_TRUE(r.has_dem_coupled());
  EXPECT_EQ(r.dem_coupled().sub_steps(), 38u);
  EXPECT_DOUBLE_EQ(r.dem_coupled().dt_dem_s(), dt_lb / 38);
  EXPECT_LE(r.dem_coupled().dt_dem_s(), dt0);
  EXPECT_EQ(r.dem_coupled().shapes(), 3u);
  std::lock_guard lock(lbm.mutex_);
  EXPECT_EQ(lbm.hello_role, v1::ROLE_DEM_ADAPTER);
  ASSERT_EQ(lbm.shapes.size(), 3u);
  for (std::uint32_t k = 0; k < 3; ++k) {
    EXPECT_EQ(lbm.shapes[k].id(), k);
    ASSERT_TRUE(lbm.shapes[k].has_polygon());
    ASSERT_EQ(lbm.shapes[k].polygon().x_size(), 8);
    // Circumscribed radius 1 mm about the centroid.
    EXPECT_NEAR(std::hypot(lbm.shapes[k].polygon().x(0), lbm.shapes[k].polygon().y(0)), 1e-3, 1e-15);
  }
}

TEST(Coupling, HeldForceAndBuoyantGravityGiveTheExactVelocity) {
  const double d = 2.5e-3, rho = 1250, rho_f = 1000, fx = 0.02, fy = 0.05, g = -9.81;
  FakeLbm lbm(fx, fy, 0);
  Adapter a;
  auto cfg = config(1, d, 0, rho);
  cfg.mutable_gravity_m_s2()->set_y(g);
  cfg.set_fluid_density_kg_m3(rho_f);
  *a.req.mutable_configure_dem() = cfg;
  a.send();
  *a.req.mutable_prepare_dem() = layout({{0, 0}}, d);
  const double dt0 = a.send().dem_prepared().dt_dem0_s();
  auto* c = a.req.mutable_couple_dem();
  c->set_lbm_endpoint(lbm.endpoint());
  c->set_lbm_time_step_s(10.5 * dt0);
  const std::uint32_t n_sub = a.send().dem_coupled().sub_steps();
  ASSERT_EQ(n_sub, 11u);
  auto* run = a.req.mutable_run_dem();
  run->set_cycles(100);  // 10 exchanges, rounded up to whole ones: 110 cycles
  run->set_coupled(true);
  const auto& st = a.send().dem_status();
  EXPECT_EQ(st.cycle(), 110u);
  EXPECT_EQ(st.exchanges(), 10u);
  EXPECT_EQ(st.lbm_step(), 10u);
  a.req.mutable_dem_state();
  const auto& s = a.send().dem_state();
  const double m = rho * std::numbers::pi * d * d / 4;
  const double t = s.time_s();
  EXPECT_NEAR(t, 10 * 10.5 * dt0, 1e-15);
  EXPECT_NEAR(s.vx(0), fx / m * t, 1e-12 * fx / m * t);
  const double ay = fy / m + g * (1 - rho_f / rho);
  EXPECT_NEAR(s.vy(0), ay * t, 1e-12 * std::fabs(ay * t));
  std::lock_guard lock(lbm.mutex_);
  EXPECT_EQ(lbm.steps, 10u);
}

TEST(Coupling, RemovedGrainsLeaveTheNextBatch) {
  FakeLbm lbm(0, 0, 0);
  Adapter a;
  *a.req.mutable_configure_dem() = config(3, 2e-3, 0, 2500);
  a.send();
  *a.req.mutable_prepare_dem() = layout({{0, 0}, {0.01, 0}, {0.02, 0}}, 2e-3);
  const double dt0 = a.send().dem_prepared().dt_dem0_s();
  auto* c = a.req.mutable_couple_dem();
  c->set_lbm_endpoint(lbm.endpoint());
  c->set_lbm_time_step_s(2 * dt0);
  a.send();
  a.req.mutable_run_dem()->set_cycles(2);
  a.req.mutable_run_dem()->set_coupled(true);
  a.send();
  {
    std::lock_guard lock(lbm.mutex_);
    EXPECT_EQ(lbm.last_ids, (std::vector<std::uint32_t>{0, 1, 2}));
  }
  a.req.mutable_remove_grains()->add_id(1);
  a.send();
  a.req.mutable_run_dem()->set_cycles(2);
  a.req.mutable_run_dem()->set_coupled(true);
  EXPECT_EQ(a.send().dem_status().grains(), 2u);
  std::lock_guard lock(lbm.mutex_);
  EXPECT_EQ(lbm.last_ids, (std::vector<std::uint32_t>{0, 2}));
}

TEST(Coupling, ASilentLbmServerIsNamedAndACoupledRunNeedsCoupling) {
  FakeLbm lbm(0, 0, 0, /*silent=*/true);
  Adapter a;
  *a.req.mutable_configure_dem() = config(1, 2e-3, 0, 2500);
  a.send();
  *a.req.mutable_prepare_dem() = layout({{0, 0}}, 2e-3);
  const double dt0 = a.send().dem_prepared().dt_dem0_s();
  a.req.mutable_run_dem()->set_cycles(10);
  a.req.mutable_run_dem()->set_coupled(true);
  EXPECT_THROW(a.send(), RequestError);  // no DemCouple yet
  auto* c = a.req.mutable_couple_dem();
  c->set_lbm_endpoint(lbm.endpoint());
  c->set_lbm_time_step_s(dt0);
  c->set_timeout_ms(300);
  a.send();
  a.req.mutable_run_dem()->set_cycles(10);
  a.req.mutable_run_dem()->set_coupled(true);
  try {
    a.send();
    FAIL() << "a silent lbm_server went unnoticed";
  } catch (const RequestError& e) {
    EXPECT_NE(std::string(e.what()).find("lbm_server did not answer within 300 ms"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("exchange 3"), std::string::npos) << e.what();
  }
}

// The adapter's stop flag (set by SIGTERM in dem_adapter) ends a coupled run
// waiting on an lbm_server that will not answer (stopped by the same signal)
// long before the request timeout, and a coupled run asked for once it is
// set does not start.
TEST(Coupling, AStoppedAdapterGivesUpItsWaitForTheLbmServer) {
  FakeLbm lbm(0, 0, 0, /*silent=*/true);
  std::atomic<bool> stop{false};
  Adapter a([&] { return stop.load(); });
  *a.req.mutable_configure_dem() = config(1, 2e-3, 0, 2500);
  a.send();
  *a.req.mutable_prepare_dem() = layout({{0, 0}}, 2e-3);
  const double dt0 = a.send().dem_prepared().dt_dem0_s();
  auto* c = a.req.mutable_couple_dem();
  c->set_lbm_endpoint(lbm.endpoint());
  c->set_lbm_time_step_s(dt0);
  c->set_timeout_ms(30000);
  a.send();
  // Raised once the fake server holds back an answer, so that the stop
  // finds the adapter waiting (however long the exchanges before took).
  std::thread flag([&] {
    for (int k = 0; k < 1000 && !lbm.stalled.load(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop.store(true);
  });
  a.req.mutable_run_dem()->set_cycles(10);
  a.req.mutable_run_dem()->set_coupled(true);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    a.send();
    FAIL() << "the wait was not given up";
  } catch (const RequestError& e) {
    EXPECT_NE(std::string(e.what()).find("lbm_server: interrupted while waiting"), std::string::npos) << e.what();
  }
  flag.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  a.req.mutable_run_dem()->set_cycles(10);
  a.req.mutable_run_dem()->set_coupled(true);
  try {
    a.send();
    FAIL() << "a coupled run started after the stop";
  } catch (const RequestError& e) {
    EXPECT_NE(std::string(e.what()).find("stopped by a signal after 0 of 10 exchanges"), std::string::npos)
        << e.what();
  }
}

TEST(Coupling, FixedLayoutGrainsDoNotMove) {
  FakeLbm lbm(1.0, 1.0, 1e-3);
  Adapter a;
  *a.req.mutable_configure_dem() = config(2, 2e-3, 0, 2500);
  a.send();
  auto p = layout({{0, 0}, {0.01, 0}}, 2e-3);
  p.mutable_layout()->set_fixed(true);
  *a.req.mutable_prepare_dem() = p;
  const double dt0 = a.send().dem_prepared().dt_dem0_s();
  auto* c = a.req.mutable_couple_dem();
  c->set_lbm_endpoint(lbm.endpoint());
  c->set_lbm_time_step_s(3 * dt0);
  a.send();
  a.req.mutable_run_dem()->set_cycles(30);
  a.req.mutable_run_dem()->set_coupled(true);
  a.send();
  a.req.mutable_dem_state();
  const auto& s = a.send().dem_state();
  EXPECT_EQ(s.x(0), 0.0);
  EXPECT_EQ(s.y(1), 0.0);
  EXPECT_EQ(s.vx(0), 0.0);
  EXPECT_EQ(s.omega(1), 0.0);
}

}  // namespace
}  // namespace bdl::dem_adapter
