// The contract every bdl server process keeps, written once and run over
// each server executable (lbm_server, dem_adapter): it answers Hello with
// its role, refuses another protocol version, answers a malformed frame with
// an Error and goes on serving, refuses requests meant for another role,
// refuses a checkpoint before it is configured, times out by name once
// dead, and exits 0 on SIGTERM.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <string>

#include "bdl/protocol/transport.hpp"
#include "bdl/test/server_process.hpp"

namespace bdl {
namespace {

using namespace std::chrono_literals;

struct ServerKind {
  std::string name;
  std::string exe;
  std::vector<std::string> args;
  v1::Role role;
  // A request that belongs to the other role.
  void (*foreign)(v1::Request&);
};

class ServerContract : public ::testing::TestWithParam<ServerKind> {
 protected:
  test::ServerProcess start() { return test::ServerProcess(GetParam().exe, GetParam().name, GetParam().args); }
  protocol::ClientOptions options(std::chrono::milliseconds timeout = 10s) {
    return {.peer_name = GetParam().name, .timeout = timeout};
  }
};

TEST_P(ServerContract, HelloAnswersWithItsRoleAndAnotherVersionIsRefused) {
  auto server = start();
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options());
  const v1::Hello h = test::connect(client, GetParam().role);
  EXPECT_EQ(h.protocol_version(), protocol::kProtocolVersion);
  v1::Request req;
  req.mutable_hello()->set_protocol_version(protocol::kProtocolVersion + 1);
  v1::Reply rep;
  try {
    client.call(req, rep);
    FAIL() << "expected an error reply";
  } catch (const protocol::RemoteError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_VERSION_MISMATCH);
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos) << e.what();
  }
}

TEST_P(ServerContract, MalformedFrameGetsAnErrorAndTheServerKeepsServing) {
  auto server = start();
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options());
  test::connect(client, GetParam().role);
  v1::Reply rep;
  try {
    client.call_raw(std::string("\x0a\xff\xff\xff\xff\x0f not protobuf", 19), rep);
    FAIL() << "expected an error reply";
  } catch (const protocol::RemoteError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_MALFORMED);
  }
  EXPECT_EQ(test::connect(client, GetParam().role).role(), GetParam().role);
}

TEST_P(ServerContract, RequestForTheOtherRoleIsRefusedClearly) {
  auto server = start();
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options());
  test::connect(client, GetParam().role);
  v1::Request req;
  GetParam().foreign(req);
  v1::Reply rep;
  try {
    client.call(req, rep);
    FAIL() << "expected an error reply";
  } catch (const protocol::RemoteError& e) {
    EXPECT_NE(e.code(), v1::Error::CODE_MALFORMED) << e.what();  // it decoded; it is just not ours
    EXPECT_NE(std::string(e.what()).find(GetParam().name), std::string::npos) << e.what();
  }
}

// Checkpoints (bdl.proto SaveState / LoadState) need a configured solver:
// before it, both are refused as out of order, naming the server; the
// round trips themselves are the solvers' unit tests and the orchestrator's
// resume test.
TEST_P(ServerContract, ACheckpointBeforeTheConfigurationIsRefusedClearly) {
  auto server = start();
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options());
  test::connect(client, GetParam().role);
  for (const bool save : {true, false}) {
    v1::Request req;
    if (save) {
      req.mutable_save_state()->set_path("/nonexistent/state");
    } else {
      req.mutable_load_state()->set_path("/nonexistent/state");
    }
    v1::Reply rep;
    try {
      client.call(req, rep);
      FAIL() << "expected an error reply";
    } catch (const protocol::RemoteError& e) {
      EXPECT_EQ(e.code(), v1::Error::CODE_BAD_STATE) << e.what();
      EXPECT_NE(std::string(e.what()).find(GetParam().name), std::string::npos) << e.what();
    }
  }
}

TEST_P(ServerContract, RequestToADeadServerTimesOutNamingIt) {
  auto server = start();
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options(1500ms));
  test::connect(client, GetParam().role);
  server.kill_hard();
  v1::Request req;
  req.mutable_shutdown();
  v1::Reply rep;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    client.call(req, rep);
    FAIL() << "expected a timeout";
  } catch (const protocol::TimeoutError& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().name), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
}

TEST_P(ServerContract, SigtermStopsItCleanly) {
  auto server = start();
  protocol::Context ctx;
  protocol::Client client(ctx, server.endpoint(), options());
  test::connect(client, GetParam().role);
  ::kill(server.pid(), SIGTERM);
  EXPECT_EQ(server.wait_exit(5s), 0);
}

INSTANTIATE_TEST_SUITE_P(
    Servers, ServerContract,
    ::testing::Values(
        ServerKind{"lbm_server", BDL_LBM_SERVER_EXE, {}, v1::ROLE_LBM_SERVER,
                   [](v1::Request& r) { r.mutable_dem_state(); }},
        ServerKind{"dem_adapter", BDL_DEM_ADAPTER_EXE, {"--backend", "native"}, v1::ROLE_DEM_ADAPTER,
                   [](v1::Request& r) { r.mutable_advance()->set_steps(1); }}),
    [](const ::testing::TestParamInfo<ServerKind>& p) { return p.param.name; });

}  // namespace
}  // namespace bdl
