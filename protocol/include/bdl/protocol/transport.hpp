// Request/reply transport for bdl.v1 over ZeroMQ.
//
// One `Request` frame goes out, one `Reply` frame comes back. Endpoints are
// ZeroMQ strings: `inproc://name`, `ipc:///path/to/socket`, `tcp://127.0.0.1:port`
// (`tcp://127.0.0.1:*` binds a free port; `Server::endpoint()` reads it back).
// Every client request has a timeout; a peer that does not answer in time is
// reported by the name the client was given, never waited on forever.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "bdl/v1/bdl.pb.h"

namespace bdl::protocol {

// Bumped on every incompatible change of bdl.proto.
inline constexpr std::uint32_t kProtocolVersion = 1;

// Default ceiling on one frame; a 650 x 650 field snapshot is about 17 MB.
inline constexpr std::int64_t kDefaultMaxMessageBytes = 256LL << 20;

// The socket file an `ipc://` endpoint binds; empty for an abstract socket
// (`ipc://@name`) and for the other transports, which leave no file.
std::string ipc_socket_file(const std::string& endpoint);

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The peer did not answer within the timeout (dead, hung or never there).
class TimeoutError : public TransportError {
 public:
  using TransportError::TransportError;
};

// The wait for the peer was given up because ClientOptions::interrupted said so.
class InterruptedError : public TransportError {
 public:
  using TransportError::TransportError;
};

// The peer answered with `Reply.error`.
class RemoteError : public TransportError {
 public:
  RemoteError(v1::Error::Code code, const std::string& what)
      : TransportError(what), code_(code) {}
  v1::Error::Code code() const { return code_; }

 private:
  v1::Error::Code code_;
};

// Builds an error reply in place.
void set_error(v1::Reply& reply, v1::Error::Code code, const std::string& message);

// Owns one ZeroMQ context. Sockets that talk over inproc:// must share one.
class Context {
 public:
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  void* handle() const { return handle_; }

 private:
  void* handle_;
};

inline constexpr std::chrono::milliseconds kInterruptPoll{50};

struct ClientOptions {
  std::string peer_name = "peer";  // used in every error message, e.g. "lbm_server"
  std::chrono::milliseconds timeout{30000};
  std::int64_t max_message_bytes = kDefaultMaxMessageBytes;
  // First block of exchange()'s reply arena; a 2000-particle HydroForces
  // needs about 60 kB.
  std::int64_t arena_bytes = 1LL << 20;
  // Asked before each request and every kInterruptPoll while the request
  // waits to be taken and its reply to come; true ends the call with
  // InterruptedError. A server that is
  // itself a client (dem_adapter to lbm_server) passes its stop flag: a
  // signal that stops both, as the death of their common parent does, may
  // stop the peer before it answers, and the wait would otherwise run to
  // `timeout`.
  std::function<bool()> interrupted{};
};

// REQ side. Not thread-safe; one outstanding request at a time. After a
// timeout the socket is rebuilt so that the client can be used (or closed)
// without ZeroMQ's REQ state machine blocking it.
class Client {
 public:
  Client(Context& context, std::string endpoint, ClientOptions options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Sends `request`, waits for the reply into `reply`. Throws TimeoutError
  // when nothing comes back in time and RemoteError when the reply is an
  // Error. `reply` is reused by the caller so that steady exchanges allocate
  // nothing once the repeated fields have grown.
  void call(const v1::Request& request, v1::Reply& reply);
  // Same, with a raw frame (tests send malformed bytes through this).
  void call_raw(const std::string& frame, v1::Reply& reply);
  // Sends `request` and parses the reply into an arena the client owns and
  // reuses: the reference is valid until the next call. This is the
  // data-plane call: once the arena's first block has room for the reply, a
  // steady exchange makes no heap allocation of ours (a heap Reply frees and
  // rebuilds its oneof body, and so its arrays, at every parse). The request
  // is sent without a copy into ZeroMQ.
  const v1::Reply& exchange(const v1::Request& request);

  // Sends Hello with kProtocolVersion and checks the peer's role and version.
  v1::Hello handshake(v1::Role my_role, v1::Role expected_peer_role);

  const std::string& endpoint() const { return endpoint_; }
  const ClientOptions& options() const { return options_; }

 private:
  // Sends one frame and receives the answer into the Impl's message.
  void transfer(const std::string& frame, bool zero_copy);

  struct Impl;
  std::string endpoint_;
  ClientOptions options_;
  std::unique_ptr<Impl> impl_;
};

struct ServerOptions {
  std::string name = "server";
  std::int64_t max_message_bytes = kDefaultMaxMessageBytes;
  // How often serve() wakes up to check the stop flag.
  std::chrono::milliseconds poll_interval{200};
  // First block of the arena requests are parsed into (kept between
  // requests); a 2000-particle batch needs about 120 kB.
  std::int64_t arena_bytes = 8LL << 20;
};

// REP side: binds, then serve() answers requests until the handler asks to
// stop (it returns false) or stop() is called. Frames that do not decode get
// an Error reply and the server keeps serving.
class Server {
 public:
  // The handler sets exactly one body of `reply` (the reply object is reused
  // between requests so that steady exchanges do not reallocate its arrays);
  // returning false ends serve()
  // after the reply has been sent. An exception thrown by the handler becomes
  // an Error reply (CODE_INTERNAL unless it is a RemoteError-like code).
  using Handler = std::function<bool(const v1::Request& request, v1::Reply& reply)>;

  Server(Context& context, const std::string& bind_endpoint, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // The endpoint actually bound (a `tcp://...:*` wildcard resolved).
  std::string endpoint() const;

  // `should_stop` is polled between requests (e.g. a signal flag).
  void serve(const Handler& handler, const std::function<bool()>& should_stop = {});
  void stop();  // callable from another thread or a signal-safe flag setter

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Thrown by handlers to answer with a specific error code.
class RequestError : public std::runtime_error {
 public:
  RequestError(v1::Error::Code code, const std::string& what)
      : std::runtime_error(what), code_(code) {}
  v1::Error::Code code() const { return code_; }

 private:
  v1::Error::Code code_;
};

}  // namespace bdl::protocol
