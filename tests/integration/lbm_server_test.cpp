// lbm_server as a real process: configuration checks and a 2000-particle
// exchange. The contract all servers keep (handshake, malformed frames, a
// dead server, SIGTERM) is in server_contract_test.cpp.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <thread>

#include "bdl/protocol/transport.hpp"
#include "bdl/test/server_process.hpp"

namespace bdl {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// lbm_server on an ipc:// socket in a fresh folder; killed on destruction.
class ServerProcess : public test::ServerProcess {
 public:
  ServerProcess() : test::ServerProcess(BDL_LBM_SERVER_EXE, "lbm_server") {}
};

protocol::ClientOptions options(std::chrono::milliseconds timeout = 10s) {
  return {.peer_name = "lbm_server", .timeout = timeout};
}

void connect(protocol::Client& c) { test::connect(c, v1::ROLE_LBM_SERVER); }

// The study's TWHC lattice: h = 0.2 mm, 650 x 650 cells, Table 4 fluid.
v1::LbmConfig twhc_config() {
  v1::LbmConfig c;
  c.set_spacing_m(2.0e-4);
  c.set_tau(0.521);
  c.set_density_kg_m3(803);
  c.set_viscosity_m2_s(3.0e-5);
  auto* d = c.mutable_domain();
  d->set_x_min(-0.065);
  d->set_y_min(-0.065);
  d->set_x_max(0.065);
  d->set_y_max(0.065);
  c.set_periodic_x(true);
  c.set_periodic_y(true);
  c.set_hydraulic_radius_multiplier(0.8);
  c.set_depth_m(1.0);
  c.set_expected_velocity_m_s(0.05);
  c.set_characteristic_length_m(2.85e-3);
  return c;
}

TEST(LbmServer, RefusesMachAboveOneTenthAndRequestsBeforeConfigure) {
  ServerProcess server;
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options());
  connect(client);
  v1::Request req;
  v1::Reply rep;
  req.mutable_advance()->set_steps(1);
  EXPECT_THROW(client.call(req, rep), protocol::RemoteError);
  auto cfg = twhc_config();
  // c = h / dt_lb = 21.4 m/s and c_s = 12.4 m/s here; 2 m/s is Ma 0.16.
  cfg.set_expected_velocity_m_s(2.0);
  *req.mutable_configure_lbm() = cfg;
  try {
    client.call(req, rep);
    FAIL() << "expected a Mach refusal";
  } catch (const protocol::RemoteError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("Mach"), std::string::npos) << e.what();
  }
}

// The field's cells are placed by its origin (bdl.proto: cell (i, j) at
// origin + (i + 1/2, j + 1/2) h), which is the domain's lower corner.
TEST(LbmServer, FieldOriginIsTheDomainCorner) {
  ServerProcess server;
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options(60s));
  connect(client);
  v1::Request req;
  v1::Reply rep;
  *req.mutable_configure_lbm() = twhc_config();
  client.call(req, rep);
  req.mutable_field();
  client.call(req, rep);
  ASSERT_TRUE(rep.has_field());
  EXPECT_EQ(rep.field().origin_m().x(), -0.065);
  EXPECT_EQ(rep.field().origin_m().y(), -0.065);
  EXPECT_EQ(rep.field().nx(), 650u);
  EXPECT_EQ(rep.field().ux_m_s_size(), 650 * 650);
}

TEST(LbmServer, ExchangeOf2000OctagonsReturns2000Forces) {
  ServerProcess server;
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options(60s));
  connect(client);
  v1::Request req;
  v1::Reply rep;
  *req.mutable_configure_lbm() = twhc_config();
  client.call(req, rep);
  ASSERT_TRUE(rep.has_configured());
  EXPECT_EQ(rep.configured().nx(), 650u);
  EXPECT_EQ(rep.configured().ny(), 650u);
  EXPECT_NEAR(rep.configured().dt_s(), 0.021 * 4e-8 / 9e-5, 1e-15);

  // Three octagon sizes within the study's 2.14-3.56 mm.
  auto* shapes = req.mutable_register_shapes();
  for (std::uint32_t s = 0; s < 3; ++s) {
    const double r = 0.5 * (2.14e-3 + 0.7e-3 * s);
    auto* shape = shapes->add_shapes();
    shape->set_id(s);
    for (int k = 0; k < 8; ++k) {
      shape->mutable_polygon()->add_x(r * std::cos(std::numbers::pi * k / 4));
      shape->mutable_polygon()->add_y(r * std::sin(std::numbers::pi * k / 4));
    }
  }
  client.call(req, rep);
  ASSERT_TRUE(rep.has_ack());

  // 2000 grains on a square grid of pitch 2.4 mm inside the ring (their
  // hydraulic shapes overlap a little: cells shared by two grains).
  auto* b = req.mutable_step();
  std::uint32_t id = 100;
  for (int j = -26; j <= 26 && b->id_size() < 2000; ++j) {
    for (int i = -26; i <= 26 && b->id_size() < 2000; ++i) {
      const double x = 2.4e-3 * i, y = 2.4e-3 * j, rr = std::hypot(x, y);
      if (rr < 0.012 || rr > 0.062) continue;
      b->add_id(id++);
      b->add_shape(id % 3);
      b->add_x(x);
      b->add_y(y);
      b->add_angle(0.1 * i);
      b->add_vx(-0.01 * x / rr);  // moving inwards
      b->add_vy(-0.01 * y / rr);
      b->add_omega(1.0);
    }
  }
  ASSERT_EQ(b->id_size(), 2000);
  for (int rep_k = 0; rep_k < 3; ++rep_k) {
    client.call(req, rep);
    ASSERT_TRUE(rep.has_forces());
    const auto& f = rep.forces();
    ASSERT_EQ(f.id_size(), 2000);
    ASSERT_EQ(f.fx_size(), 2000);
    ASSERT_EQ(f.fy_size(), 2000);
    ASSERT_EQ(f.torque_size(), 2000);
    for (int k = 0; k < 2000; ++k) {
      EXPECT_EQ(f.id(k), b->id(k));
      ASSERT_TRUE(std::isfinite(f.fx(k)) && std::isfinite(f.fy(k)) && std::isfinite(f.torque(k)));
    }
    EXPECT_EQ(f.step(), static_cast<std::uint64_t>(rep_k + 1));
    EXPECT_GT(f.fluid_mass_kg(), 0.0);
  }
  // Grains moving inwards through still fluid are held back: outward drag.
  const auto& f = rep.forces();
  int outward = 0;
  for (int k = 0; k < 2000; ++k) outward += (f.fx(k) * b->x(k) + f.fy(k) * b->y(k)) > 0;
  EXPECT_GT(outward, 1900);

  req.mutable_shutdown();
  client.call(req, rep);
  EXPECT_EQ(server.wait_exit(5s), 0);
}

}  // namespace
}  // namespace bdl
