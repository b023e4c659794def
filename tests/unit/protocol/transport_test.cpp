// The transport contract, written once and run over each ZeroMQ transport:
// inproc://, ipc:// and tcp://127.0.0.1 (a wildcard port read back).
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "bdl/protocol/transport.hpp"

namespace bdl::protocol {
namespace {

std::string endpoint_for(const std::string& transport) {
  static std::atomic<int> counter{0};
  const int k = counter++;
  if (transport == "inproc") return "inproc://transport-test-" + std::to_string(k);
  if (transport == "ipc") {
    return "ipc://" + (std::filesystem::temp_directory_path() /
                       ("bdl-transport-" + std::to_string(::getpid()) + "-" + std::to_string(k) + ".sock"))
                          .string();
  }
  return "tcp://127.0.0.1:*";
}

// An echo server on a thread: answers Hello with its own Hello, Shutdown
// with Ack (and stops), anything else with an error.
class EchoServer {
 public:
  EchoServer(Context& ctx, const std::string& bind) : server_(ctx, bind, {.name = "echo"}) {
    thread_ = std::thread([this] {
      server_.serve([](const v1::Request& req, v1::Reply& rep) {
        if (req.has_hello()) {
          auto* h = rep.mutable_hello();
          h->set_protocol_version(req.hello().protocol_version());
          h->set_role(v1::ROLE_LBM_SERVER);
          return true;
        }
        if (req.has_shutdown()) {
          rep.mutable_ack();
          return false;
        }
        if (req.has_step()) {  // forces (id, -x, -y) per particle: a data-plane stand-in
          auto* f = rep.mutable_forces();
          f->mutable_id()->CopyFrom(req.step().id());
          f->mutable_fx()->Assign(req.step().x().begin(), req.step().x().end());
          f->mutable_fy()->Assign(req.step().y().begin(), req.step().y().end());
          for (auto& v : *f->mutable_fx()) v = -v;
          for (auto& v : *f->mutable_fy()) v = -v;
          f->set_step(static_cast<std::uint64_t>(req.step().id_size()));
          return true;
        }
        if (req.has_advance() && req.advance().steps() == 7) {
          throw RequestError(v1::Error::CODE_BAD_STATE, "echo: seven is refused");
        }
        if (req.has_advance()) {
          rep.mutable_status()->set_step(req.advance().steps());
          return true;
        }
        throw std::runtime_error("echo: unexpected request");
      });
    });
  }
  ~EchoServer() {
    server_.stop();
    thread_.join();
  }
  std::string endpoint() const { return server_.endpoint(); }

 private:
  Server server_;
  std::thread thread_;
};

class Transport : public ::testing::TestWithParam<std::string> {
 protected:
  Context ctx;
};

TEST_P(Transport, HandshakeAndRequests) {
  EchoServer server(ctx, endpoint_for(GetParam()));
  const std::string ep = server.endpoint();
  if (GetParam() == "tcp") {
    EXPECT_EQ(ep.rfind("tcp://127.0.0.1:", 0), 0u) << ep;
  }
  Client client(ctx, ep, {.peer_name = "echo", .timeout = std::chrono::milliseconds(5000)});
  const auto hello = client.handshake(v1::ROLE_ORCHESTRATOR, v1::ROLE_LBM_SERVER);
  EXPECT_EQ(hello.protocol_version(), kProtocolVersion);
  v1::Request req;
  v1::Reply rep;
  for (std::uint32_t k = 1; k <= 5; ++k) {
    req.mutable_advance()->set_steps(k);
    client.call(req, rep);
    ASSERT_TRUE(rep.has_status());
    EXPECT_EQ(rep.status().step(), k);
  }
}

// The data-plane call: replies parsed into the client's reused arena, valid
// until the next call; errors still raised; a 2000-particle batch round-trips.
TEST_P(Transport, ExchangeReturnsEachReplyInTheReusedArena) {
  EchoServer server(ctx, endpoint_for(GetParam()));
  Client client(ctx, server.endpoint(), {.peer_name = "echo", .timeout = std::chrono::milliseconds(5000)});
  v1::Request req;
  auto* b = req.mutable_step();
  for (std::uint32_t k = 0; k < 2000; ++k) {
    b->add_id(k);
    b->add_x(0.001 * k);
    b->add_y(-0.002 * k);
  }
  const v1::Reply* first = nullptr;
  for (int round = 0; round < 3; ++round) {
    b->set_x(5, 0.5 + round);
    const v1::Reply& rep = client.exchange(req);
    if (!first) first = &rep;
    EXPECT_EQ(&rep, first) << "the reply moved: not the reused arena";
    ASSERT_TRUE(rep.has_forces());
    ASSERT_EQ(rep.forces().fx_size(), 2000);
    EXPECT_EQ(rep.forces().fx(5), -(0.5 + round));
    EXPECT_EQ(rep.forces().fy(1999), 0.002 * 1999);
    EXPECT_EQ(rep.forces().id(1234), 1234u);
  }
  v1::Request seven;
  seven.mutable_advance()->set_steps(7);
  EXPECT_THROW(client.exchange(seven), RemoteError);
  EXPECT_EQ(client.exchange(req).forces().step(), 2000u);  // still in step
}

TEST_P(Transport, HandlerErrorsBecomeErrorReplies) {
  EchoServer server(ctx, endpoint_for(GetParam()));
  Client client(ctx, server.endpoint(), {.peer_name = "echo", .timeout = std::chrono::milliseconds(5000)});
  v1::Request req;
  v1::Reply rep;
  req.mutable_advance()->set_steps(7);
  try {
    client.call(req, rep);
    FAIL() << "expected a RemoteError";
  } catch (const RemoteError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_BAD_STATE);
    EXPECT_NE(std::string(e.what()).find("seven is refused"), std::string::npos);
  }
  req.mutable_set_pressure();
  EXPECT_THROW(client.call(req, rep), RemoteError);
  // Still serving.
  req.mutable_advance()->set_steps(3);
  client.call(req, rep);
  EXPECT_EQ(rep.status().step(), 3u);
}

TEST_P(Transport, MalformedFrameGetsErrorAndServerKeepsServing) {
  EchoServer server(ctx, endpoint_for(GetParam()));
  Client client(ctx, server.endpoint(), {.peer_name = "echo", .timeout = std::chrono::milliseconds(5000)});
  v1::Reply rep;
  try {
    client.call_raw(std::string("\xff\xff\xff\xff garbage", 12), rep);
    FAIL() << "expected a RemoteError";
  } catch (const RemoteError& e) {
    EXPECT_EQ(e.code(), v1::Error::CODE_MALFORMED);
  }
  EXPECT_THROW(client.call_raw(std::string(), rep), RemoteError);  // empty request
  client.handshake(v1::ROLE_ORCHESTRATOR, v1::ROLE_LBM_SERVER);
}

TEST_P(Transport, ShutdownEndsServeAndLaterRequestsTimeOutNamingThePeer) {
  auto server = std::make_unique<EchoServer>(ctx, endpoint_for(GetParam()));
  Client client(ctx, server->endpoint(), {.peer_name = "the echo server", .timeout = std::chrono::milliseconds(300)});
  v1::Request req;
  v1::Reply rep;
  req.mutable_shutdown();
  client.call(req, rep);
  EXPECT_TRUE(rep.has_ack());
  server.reset();
  req.mutable_advance()->set_steps(1);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    client.call(req, rep);
    FAIL() << "expected a TimeoutError";
  } catch (const TimeoutError& e) {
    EXPECT_NE(std::string(e.what()).find("the echo server"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  // The client is usable after a timeout (its socket was rebuilt).
  EXPECT_THROW(client.call(req, rep), TimeoutError);
}

// ClientOptions::interrupted ends the wait for a peer that will not answer
// (stopped by the same signal as its client) long before the timeout, and
// a call made once it is set sends nothing.
TEST_P(Transport, AnInterruptedWaitEndsBeforeTheTimeout) {
  auto server = std::make_unique<EchoServer>(ctx, endpoint_for(GetParam()));
  std::atomic<bool> stop{false};
  Client client(ctx, server->endpoint(),
                {.peer_name = "the echo server", .timeout = std::chrono::milliseconds(30000),
                 .interrupted = [&] { return stop.load(); }});
  client.handshake(v1::ROLE_ORCHESTRATOR, v1::ROLE_LBM_SERVER);  // answered as usual
  v1::Request req;
  v1::Reply rep;
  req.mutable_shutdown();
  client.call(req, rep);
  server.reset();
  req.mutable_advance()->set_steps(1);
  const auto t0 = std::chrono::steady_clock::now();
  std::thread flag([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    stop.store(true);
  });
  // Over inproc the gone server's pipe may already be closed, so that the
  // request is not even taken: that wait is interrupted alike.
  try {
    client.call(req, rep);
    ADD_FAILURE() << "expected an InterruptedError";
  } catch (const InterruptedError& e) {
    EXPECT_NE(std::string(e.what()).find("the echo server: interrupted"), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected an InterruptedError, got: " << e.what();
  }
  flag.join();
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(took, std::chrono::milliseconds(200));
  EXPECT_LT(took, std::chrono::seconds(3));
  try {
    client.call(req, rep);
    FAIL() << "expected an InterruptedError";
  } catch (const InterruptedError& e) {
    EXPECT_NE(std::string(e.what()).find("before the request was sent"), std::string::npos) << e.what();
  }
}

TEST(TransportIpc, AnEndedServerRemovesItsSocketFile) {
  Context ctx;
  const std::string ep = endpoint_for("ipc");
  const std::string path = ep.substr(6);
  {
    EchoServer server(ctx, ep);
    EXPECT_TRUE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST_P(Transport, WrongRoleIsReported) {
  EchoServer server(ctx, endpoint_for(GetParam()));
  Client client(ctx, server.endpoint(), {.peer_name = "echo", .timeout = std::chrono::milliseconds(5000)});
  EXPECT_THROW(client.handshake(v1::ROLE_ORCHESTRATOR, v1::ROLE_DEM_ADAPTER), TransportError);
}

INSTANTIATE_TEST_SUITE_P(AllTransports, Transport, ::testing::Values("inproc", "ipc", "tcp"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(TransportErrors, BindingABadEndpointSaysWhich) {
  Context ctx;
  try {
    Server s(ctx, "tcp://no-such-host-name:1", {.name = "lbm_server"});
    FAIL();
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("lbm_server"), std::string::npos);
  }
}

// The file a server removes when it goes (and an orphaned one on its early exit).
TEST(IpcSocketFile, IsThePathOfAnIpcEndpointAndNothingElse) {
  EXPECT_EQ(ipc_socket_file("ipc:///tmp/run/lbm.sock"), "/tmp/run/lbm.sock");
  EXPECT_EQ(ipc_socket_file("ipc://@abstract"), "");
  EXPECT_EQ(ipc_socket_file("ipc://"), "");
  EXPECT_EQ(ipc_socket_file("tcp://127.0.0.1:5555"), "");
  EXPECT_EQ(ipc_socket_file("inproc://x"), "");
}

}  // namespace
}  // namespace bdl::protocol
