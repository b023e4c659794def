#include "bdl/protocol/transport.hpp"

#include <atomic>
#include <google/protobuf/arena.h>
#include <zmq.hpp>

#include <algorithm>
#include <filesystem>
#include <string_view>
#include <vector>

namespace bdl::protocol {

void set_error(v1::Reply& reply, v1::Error::Code code, const std::string& message) {
  auto* e = reply.mutable_error();
  e->set_code(code);
  e->set_message(message);
}

std::string ipc_socket_file(const std::string& endpoint) {
  constexpr std::string_view kIpc = "ipc://";
  if (endpoint.rfind(kIpc, 0) != 0 || endpoint.size() <= kIpc.size() || endpoint[kIpc.size()] == '@') return {};
  return endpoint.substr(kIpc.size());
}

Context::Context() : handle_(new zmq::context_t(1)) {}
Context::~Context() { delete static_cast<zmq::context_t*>(handle_); }

namespace {
zmq::context_t& ctx(Context& c) { return *static_cast<zmq::context_t*>(c.handle()); }
}  // namespace

// ---------------------------------------------------------------- Client

struct Client::Impl {
  zmq::context_t& context;
  std::unique_ptr<zmq::socket_t> socket;
  zmq::message_t in;
  std::string out;
  std::string retired;      // a zero-copy frame whose send may still be under way (see transfer)
  std::vector<char> block;  // the reply arena's first block, kept between calls
  std::unique_ptr<google::protobuf::Arena> arena;

  explicit Impl(zmq::context_t& c) : context(c) {}

  google::protobuf::Arena& reply_arena(std::int64_t bytes) {
    if (!arena) {
      block.resize(static_cast<std::size_t>(std::max<std::int64_t>(bytes, 4096)));
      google::protobuf::ArenaOptions o;
      o.initial_block = block.data();
      o.initial_block_size = block.size();
      arena = std::make_unique<google::protobuf::Arena>(o);
    }
    return *arena;
  }

  void open(const std::string& endpoint, const ClientOptions& o) {
    socket = std::make_unique<zmq::socket_t>(context, zmq::socket_type::req);
    socket->set(zmq::sockopt::linger, 0);
    socket->set(zmq::sockopt::maxmsgsize, o.max_message_bytes);
    // A REQ socket with no live peer (an inproc server that has gone) blocks
    // in send: bound that wait by the same timeout.
    socket->set(zmq::sockopt::sndtimeo, static_cast<int>(o.timeout.count()));
    socket->connect(endpoint);
  }
};

Client::Client(Context& context, std::string endpoint, ClientOptions options)
    : endpoint_(std::move(endpoint)), options_(std::move(options)),
      impl_(std::make_unique<Impl>(ctx(context))) {
  try {
    impl_->open(endpoint_, options_);
  } catch (const zmq::error_t& e) {
    throw TransportError(options_.peer_name + ": cannot connect to " + endpoint_ + ": " + e.what());
  }
}

Client::~Client() = default;

void Client::call(const v1::Request& request, v1::Reply& reply) {
  if (!request.SerializeToString(&impl_->out)) {
    throw TransportError(options_.peer_name + ": request does not serialise");
  }
  call_raw(impl_->out, reply);
}

void Client::call_raw(const std::string& frame, v1::Reply& reply) {
  transfer(frame, false);
  if (!reply.ParseFromArray(impl_->in.data(), static_cast<int>(impl_->in.size()))) {
    throw TransportError(options_.peer_name + ": reply does not decode");
  }
  if (reply.has_error()) {
    throw RemoteError(reply.error().code(), options_.peer_name + ": " + reply.error().message());
  }
}

const v1::Reply& Client::exchange(const v1::Request& request) {
  if (!request.SerializeToString(&impl_->out)) {
    throw TransportError(options_.peer_name + ": request does not serialise");
  }
  transfer(impl_->out, true);
  auto& arena = impl_->reply_arena(options_.arena_bytes);
  arena.Reset();
  auto& reply = *google::protobuf::Arena::CreateMessage<v1::Reply>(&arena);
  if (!reply.ParseFromArray(impl_->in.data(), static_cast<int>(impl_->in.size()))) {
    throw TransportError(options_.peer_name + ": reply does not decode");
  }
  if (reply.has_error()) {
    throw RemoteError(reply.error().code(), options_.peer_name + ": " + reply.error().message());
  }
  return reply;
}

void Client::transfer(const std::string& frame, bool zero_copy) {
  auto& s = *impl_->socket;
  // A zero-copy frame is ZeroMQ's to read until the reply comes. When none
  // comes, the socket is dropped with the frame perhaps still queued: its
  // buffer is then parked in `retired` rather than freed or overwritten.
  const auto abandon = [&] {
    if (zero_copy) impl_->retired.swap(impl_->out);
    impl_->open(endpoint_, options_);
  };
  const auto interrupted = [&] { return options_.interrupted && options_.interrupted(); };
  if (interrupted()) throw InterruptedError(options_.peer_name + ": interrupted before the request was sent");
  try {
    // A null free function makes ZeroMQ send the buffer as it is.
    zmq::message_t msg = zero_copy ? zmq::message_t(const_cast<char*>(frame.data()), frame.size(), nullptr, nullptr)
                                   : zmq::message_t(frame.data(), frame.size());
    // Both waits (for the peer to take the request, then for its answer) go
    // in slices of kInterruptPoll when they may be interrupted, else in one
    // poll of the whole timeout; a negative timeout (ZeroMQ's "for ever")
    // never runs out. `attempt` is tried again after each slice that found
    // the socket ready. A REQ socket that sent without receiving cannot
    // send again, so a wait given up rebuilds it.
    const bool forever = options_.timeout.count() < 0;
    const auto wait = [&](short event, const auto& attempt, const char* interrupted_while, const char* timed_out) {
      for (auto left = options_.timeout; !attempt();) {
        const auto slice = !options_.interrupted ? left : forever ? kInterruptPoll : std::min(left, kInterruptPoll);
        zmq::pollitem_t item{static_cast<void*>(s), 0, event, 0};
        zmq::poll(&item, 1, slice);
        if (item.revents & event) continue;
        if (!forever) left -= slice;
        if (interrupted()) {
          abandon();
          throw InterruptedError(options_.peer_name + ": interrupted " + interrupted_while + " at " + endpoint_);
        }
        if (!forever && left.count() <= 0) {
          abandon();
          throw TimeoutError(options_.peer_name + " " + timed_out + " within " +
                             std::to_string(options_.timeout.count()) + " ms at " + endpoint_);
        }
      }
    };
    // A send that fails leaves the message as it was, to be sent again.
    wait(ZMQ_POLLOUT, [&] { return s.send(msg, zmq::send_flags::dontwait).has_value(); },
         "before it took the request", "took no request");
    wait(ZMQ_POLLIN, [&] { return s.recv(impl_->in, zmq::recv_flags::dontwait).has_value(); },
         "while waiting for its answer", "did not answer");
  } catch (const zmq::error_t& e) {
    // Interrupted or failed after the send: the REQ socket waits for a reply
    // that will not be read, so it is rebuilt (and a zero-copy frame parked).
    abandon();
    throw TransportError(options_.peer_name + " at " + endpoint_ + ": " + e.what());
  }
}

v1::Hello Client::handshake(v1::Role my_role, v1::Role expected_peer_role) {
  v1::Request req;
  auto* h = req.mutable_hello();
  h->set_protocol_version(kProtocolVersion);
  h->set_role(my_role);
  h->set_software_version("bdl " BDL_VERSION_STRING);
  v1::Reply rep;
  call(req, rep);
  if (!rep.has_hello()) throw TransportError(options_.peer_name + ": Hello answered with something else");
  if (rep.hello().protocol_version() != kProtocolVersion) {
    throw TransportError(options_.peer_name + " speaks protocol version " +
                         std::to_string(rep.hello().protocol_version()) + ", this side " +
                         std::to_string(kProtocolVersion));
  }
  if (expected_peer_role != v1::ROLE_UNSPECIFIED && rep.hello().role() != expected_peer_role) {
    throw TransportError(options_.peer_name + " at " + endpoint_ + " is a " +
                         v1::Role_Name(rep.hello().role()) + ", expected " +
                         v1::Role_Name(expected_peer_role));
  }
  return rep.hello();
}

// ---------------------------------------------------------------- Server

struct Server::Impl {
  zmq::socket_t socket;
  ServerOptions options;
  std::atomic<bool> stopping{false};
  Impl(zmq::context_t& c, ServerOptions o) : socket(c, zmq::socket_type::rep), options(std::move(o)) {}
};

Server::Server(Context& context, const std::string& bind_endpoint, ServerOptions options)
    : impl_(std::make_unique<Impl>(ctx(context), std::move(options))) {
  impl_->socket.set(zmq::sockopt::linger, 0);
  // Oversized frames are dropped by ZeroMQ (the peer is disconnected) instead
  // of being buffered whole; the client then reports a timeout by name.
  impl_->socket.set(zmq::sockopt::maxmsgsize, impl_->options.max_message_bytes);
  try {
    impl_->socket.bind(bind_endpoint);
  } catch (const zmq::error_t& e) {
    throw TransportError(impl_->options.name + ": cannot bind " + bind_endpoint + ": " + e.what());
  }
}

Server::~Server() {
  // ZeroMQ leaves a bound ipc:// socket file behind; the server that bound
  // it removes it, so that no run leaves stale sockets.
  std::string ep;
  try {
    ep = endpoint();
    impl_->socket.close();
  } catch (const zmq::error_t&) {
  }
  if (const std::string file = ipc_socket_file(ep); !file.empty()) {
    std::error_code ec;
    std::filesystem::remove(file, ec);
  }
}

std::string Server::endpoint() const { return impl_->socket.get(zmq::sockopt::last_endpoint); }

void Server::stop() { impl_->stopping.store(true); }

void Server::serve(const Handler& handler, const std::function<bool()>& should_stop) {
  auto& s = impl_->socket;
  // Requests are parsed into an arena whose first block is ours and survives
  // Reset(): a steady exchange (same batch size) then allocates nothing for
  // the request, where a heap message would free and reallocate its arrays
  // at every parse.
  std::vector<char> block(static_cast<std::size_t>(std::max<std::int64_t>(impl_->options.arena_bytes, 4096)));
  google::protobuf::ArenaOptions arena_options;
  arena_options.initial_block = block.data();
  arena_options.initial_block_size = block.size();
  google::protobuf::Arena arena(arena_options);
  v1::Reply reply;
  std::string out;
  zmq::message_t in;
  while (!impl_->stopping.load() && !(should_stop && should_stop())) {
    zmq::pollitem_t item{static_cast<void*>(s), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, impl_->options.poll_interval);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // a signal: look at the stop flag again
      throw;
    }
    if ((item.revents & ZMQ_POLLIN) == 0) continue;
    if (!s.recv(in, zmq::recv_flags::none)) continue;
    bool more_frames = in.more();
    while (in.more()) {  // a REP reply must follow the whole message: drain it
      if (!s.recv(in, zmq::recv_flags::none)) break;
    }
    bool keep_going = true;
    arena.Reset();
    v1::Request& request = *google::protobuf::Arena::CreateMessage<v1::Request>(&arena);
    if (more_frames) {
      set_error(reply, v1::Error::CODE_MALFORMED, impl_->options.name + ": expected one frame per request");
    } else if (!request.ParseFromArray(in.data(), static_cast<int>(in.size()))) {
      set_error(reply, v1::Error::CODE_MALFORMED,
                impl_->options.name + ": request of " + std::to_string(in.size()) +
                    " bytes does not decode as bdl.v1.Request");
    } else if (request.body_case() == v1::Request::BODY_NOT_SET) {
      set_error(reply, v1::Error::CODE_MALFORMED, impl_->options.name + ": empty request");
    } else {
      try {
        keep_going = handler(request, reply);
      } catch (const RequestError& e) {
        set_error(reply, e.code(), e.what());
      } catch (const std::exception& e) {
        set_error(reply, v1::Error::CODE_INTERNAL, e.what());
      }
    }
    reply.SerializeToString(&out);
    s.send(zmq::buffer(out), zmq::send_flags::none);
    if (!keep_going) break;
  }
}

}  // namespace bdl::protocol
