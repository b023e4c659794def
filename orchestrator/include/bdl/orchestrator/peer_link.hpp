// The part every server link shares: start the server as a child (or connect
// to an endpoint), retry Hello while it binds, make requests, and shut it
// down. Every failure is a RunError with one line that names the peer and,
// for a child that died, how it ended. DemLink is built on it.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bdl/orchestrator/child_process.hpp"
#include "bdl/orchestrator/lbm_link.hpp"  // RunError, Interrupted, last_line_of
#include "bdl/protocol/transport.hpp"

namespace bdl::orchestrator {

struct PeerLinkOptions {
  std::string endpoint;               // connect here when set; else start a child
  std::string program;                // the server executable for a child
  std::vector<std::string> args;      // given to the child before "--bind ENDPOINT"
  std::string run_dir;                // the child's socket and log go here
  std::chrono::milliseconds request_timeout{60000};
  std::chrono::milliseconds start_timeout{15000};  // to answer the first Hello
  std::chrono::milliseconds shutdown_grace{5000};
  // The child takes turns with another server on the same cores (a coupled
  // run): its OpenMP threads wait passively (OMP_WAIT_POLICY, unless set).
  bool takes_turns = false;
};

class PeerLink {
 public:
  // `name` is the peer's name in messages ("dem_adapter"); a child binds
  // ipc://RUN/<socket_file> and logs to RUN/<name>.log.
  PeerLink(std::string name, bdl::v1::Role role, const std::string& socket_file, const PeerLinkOptions& options);
  ~PeerLink();
  PeerLink(const PeerLink&) = delete;
  PeerLink& operator=(const PeerLink&) = delete;

  const std::string& name() const { return name_; }
  const std::string& endpoint() const { return endpoint_; }
  const bdl::v1::Hello& peer_hello() const { return hello_; }
  bool owns_server() const { return child_.pid() > 0; }
  const std::string& log_path() const { return log_path_; }

  // One request; `timeout` replaces the request timeout for this call (a
  // long preparation).
  void call(const char* what, const bdl::v1::Request& request, bdl::v1::Reply& reply,
            std::optional<std::chrono::milliseconds> timeout = std::nullopt);

  // Sends Shutdown and waits for a child to exit (terminating it after the
  // grace). Returns a warning when the child did not end cleanly.
  std::optional<std::string> shutdown();
  // Kills the child now (SIGTERM, then SIGKILL) and removes the socket file.
  void abort();
  // When the child has ended: "<name> was killed by SIGKILL (see LOG: ...)".
  std::optional<std::string> ended();

 private:
  [[noreturn]] void fail(const char* what, const std::exception& e);
  std::string child_end_text();
  void remove_socket();

  std::string name_;
  PeerLinkOptions options_;
  std::string endpoint_;
  std::string socket_path_;
  std::string log_path_;
  ChildProcess child_;
  std::unique_ptr<bdl::protocol::Context> context_;
  std::unique_ptr<bdl::protocol::Client> client_;
  bdl::v1::Hello hello_;
  bool shut_down_ = false;
};

}  // namespace bdl::orchestrator
