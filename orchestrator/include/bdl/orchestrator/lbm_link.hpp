// The orchestrator's side of lbm_server: start (or connect to) the server,
// handshake, and the requests a run makes. Every failure is a RunError with
// one line that names the peer and, for a child that died, how it ended.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "bdl/orchestrator/child_process.hpp"
#include "bdl/protocol/transport.hpp"

namespace bdl::orchestrator {

struct Case;

// A run cannot go on; what() is one line for the user.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Thrown when SIGINT or SIGTERM stops a run.
class Interrupted : public RunError {
 public:
  explicit Interrupted(int sig);
  int signal() const { return signal_; }

 private:
  int signal_;
};

struct LbmLinkOptions {
  std::string endpoint;        // connect here when set (--lbm); else start a child
  std::string server_program;  // the lbm_server executable for a child
  std::string run_dir;         // the child's socket and lbm_server.log go here
  std::chrono::milliseconds request_timeout{60000};
  std::chrono::milliseconds start_timeout{15000};  // to answer the first Hello
  std::chrono::milliseconds shutdown_grace{5000};
  bool takes_turns = false;  // PeerLinkOptions::takes_turns
};

class PeerLink;

class LbmLink {
 public:
  static constexpr const char* kPeerName = "lbm_server";

  // Starts the child (unless options.endpoint is set), connects, handshakes.
  explicit LbmLink(const LbmLinkOptions& options);
  // Kills a child that was not shut down and removes its socket file.
  ~LbmLink();
  LbmLink(const LbmLink&) = delete;
  LbmLink& operator=(const LbmLink&) = delete;

  const std::string& endpoint() const;
  const bdl::v1::Hello& peer_hello() const;
  bool owns_server() const;
  std::string log_path() const;

  bdl::v1::ConfigureReply configure(const bdl::v1::LbmConfig& config);
  bdl::v1::FluidStatus advance(std::uint32_t steps);
  void field(bdl::v1::FieldReply& out);
  void set_pressure(const std::string& region, double pressure_pa);
  // Checkpoints (bdl.proto SaveState / LoadState): `path` as lbm_server sees it.
  void save_state(const std::string& path);
  void load_state(const std::string& path);

  // Sends Shutdown and waits for a child to exit (terminating it after the
  // grace). Returns a warning when the child did not end cleanly.
  std::optional<std::string> shutdown();
  // Kills the child now (SIGTERM, then SIGKILL) and removes the socket file.
  void abort();
  // When the child has ended, how (see PeerLink::ended).
  std::optional<std::string> ended();

 private:
  void call(const char* what, const bdl::v1::Request& request, bdl::v1::Reply& reply);

  // The child, the connection and the handshake (peer_link.hpp).
  std::unique_ptr<PeerLink> link_;
  bdl::v1::Reply reply_;
};

// The lbm block of a case as an LbmConfig: spacing, tau, density, viscosity,
// collision, weighting, solid operator, hydraulic radius multiplier, depth
// (dem.depth) and threads. The kind adds the domain, walls, regions, forces
// and the expected velocity.
bdl::v1::LbmConfig lbm_config_base(const Case& c);

// The last non-empty line of a text file (for "see lbm_server.log" messages).
std::string last_line_of(const std::string& path);

}  // namespace bdl::orchestrator
