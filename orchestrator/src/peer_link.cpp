#include "bdl/orchestrator/peer_link.hpp"

#include <unistd.h>

#include <filesystem>

#include "bdl/orchestrator/signals.hpp"

namespace bdl::orchestrator {

namespace fs = std::filesystem;
namespace v1 = bdl::v1;

namespace {

void throw_if_stopped() {
  if (int sig = stop_signal()) throw Interrupted(sig);
}

// An ipc:// path must fit sockaddr_un (108 bytes); fall back to the temp dir.
std::string socket_path_for(const std::string& run_dir, const std::string& file) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(run_dir) / file, ec);
  if (!ec && p.string().size() < 100) return p.string();
  fs::path rel = fs::path(run_dir) / file;
  if (rel.string().size() < 100) return rel.string();
  return (fs::temp_directory_path() / ("bdl-" + std::to_string(::getpid()) + "-" + file)).string();
}

}  // namespace

PeerLink::PeerLink(std::string name, v1::Role role, const std::string& socket_file, const PeerLinkOptions& options)
    : name_(std::move(name)), options_(options) {
  throw_if_stopped();
  if (options_.endpoint.empty()) {
    socket_path_ = socket_path_for(options_.run_dir, socket_file);
    std::error_code ec;
    fs::remove(socket_path_, ec);  // a stale socket of an earlier run
    endpoint_ = "ipc://" + socket_path_;
    log_path_ = (fs::path(options_.run_dir) / (name_ + ".log")).string();
    SpawnOptions so;
    so.program = options_.program;
    so.args = options_.args;
    so.args.push_back("--bind");
    so.args.push_back(endpoint_);
    so.output_path = log_path_;
    // Two servers of a coupled run take turns: each waits while the other
    // computes. OpenMP threads that spin while waiting would take the cores
    // from the other process (measured roughly: 241 against 272 cycles per
    // second over the first 10,000-20,000 cycles of the study's B1H20 with
    // two threads each). A server alone keeps OpenMP's default.
    if (options_.takes_turns) so.env_defaults = {{"OMP_WAIT_POLICY", "passive"}};
    try {
      child_ = ChildProcess::spawn(so);
    } catch (const std::exception& e) {
      throw RunError("cannot start " + name_ + ": " + e.what());
    }
  } else {
    endpoint_ = options_.endpoint;
  }
  context_ = std::make_unique<protocol::Context>();

  // Hello with a short timeout, repeated while the server starts and binds.
  const auto deadline = std::chrono::steady_clock::now() + options_.start_timeout;
  while (true) {
    throw_if_stopped();
    if (owns_server()) {
      if (auto st = child_.poll()) {
        throw RunError(name_ + " " + st->describe() + " before answering Hello" + child_end_text());
      }
    }
    try {
      protocol::Client probe(*context_, endpoint_,
                             protocol::ClientOptions{name_, std::chrono::milliseconds(250),
                                                     protocol::kDefaultMaxMessageBytes});
      hello_ = probe.handshake(v1::ROLE_ORCHESTRATOR, role);
      break;
    } catch (const protocol::TimeoutError&) {
      if (std::chrono::steady_clock::now() >= deadline) {
        throw RunError(name_ + " did not answer Hello within " +
                       std::to_string(options_.start_timeout.count() / 1000) + " s at " + endpoint_ +
                       child_end_text());
      }
    } catch (const protocol::RemoteError& e) {
      throw RunError(std::string("handshake failed: ") + e.what());
    } catch (const protocol::TransportError& e) {
      throw_if_stopped();
      if (owns_server()) {
        if (auto st = child_.wait_for(std::chrono::milliseconds(200))) {
          throw RunError(name_ + " " + st->describe() + " before answering Hello" + child_end_text());
        }
      }
      // EINTR from a stray SIGCHLD: try again; anything else is final.
      if (std::string(e.what()).find("nterrupted") == std::string::npos) {
        throw RunError(std::string("handshake failed: ") + e.what());
      }
    }
  }
  client_ = std::make_unique<protocol::Client>(
      *context_, endpoint_, protocol::ClientOptions{name_, options_.request_timeout, protocol::kDefaultMaxMessageBytes});
}

PeerLink::~PeerLink() {
  try {
    if (!shut_down_) abort();
  } catch (...) {
  }
}

std::string PeerLink::child_end_text() {
  if (log_path_.empty()) return {};
  std::string s = " (see " + log_path_;
  const std::string last = last_line_of(log_path_);
  if (!last.empty()) s += ": \"" + last + "\"";
  return s + ")";
}

void PeerLink::fail(const char* what, const std::exception& e) {
  throw_if_stopped();
  const bool refused = dynamic_cast<const protocol::RemoteError*>(&e) != nullptr;
  if (owns_server()) {
    const auto st = refused ? child_.poll() : child_.wait_for(std::chrono::milliseconds(500));
    if (st) throw RunError(name_ + " " + st->describe() + " during " + what + child_end_text());
  }
  std::string text = e.what();
  const std::string twice = name_ + ": " + name_ + ": ";
  if (text.rfind(twice, 0) == 0) text.erase(0, name_.size() + 2);
  if (refused) throw RunError(std::string(what) + " refused: " + text);
  throw RunError(std::string(what) + " failed: " + text);
}

void PeerLink::call(const char* what, const v1::Request& request, v1::Reply& reply,
                    std::optional<std::chrono::milliseconds> timeout) {
  throw_if_stopped();
  if (!client_) throw RunError(name_ + " is not connected (" + what + ")");
  // A child that died while this side was not blocked (so no EINTR woke a
  // wait) would otherwise cost a whole timeout: look before sending.
  if (owns_server() && child_signalled()) {
    if (auto st = child_.poll()) throw RunError(name_ + " " + st->describe() + " before " + what + child_end_text());
  }
  try {
    if (timeout && *timeout != options_.request_timeout) {
      protocol::Client longer(*context_, endpoint_,
                              protocol::ClientOptions{name_, *timeout, protocol::kDefaultMaxMessageBytes});
      longer.call(request, reply);
    } else {
      client_->call(request, reply);
    }
  } catch (const protocol::TransportError& e) {
    fail(what, e);
  }
}

std::optional<std::string> PeerLink::shutdown() {
  std::optional<std::string> warning;
  if (shut_down_) return warning;
  v1::Request req;
  req.mutable_shutdown();
  v1::Reply reply;
  try {
    call("shutdown", req, reply);
  } catch (const Interrupted&) {
    throw;
  } catch (const RunError& e) {
    warning = e.what();
  }
  if (owns_server()) {
    auto st = child_.wait_for(options_.shutdown_grace);
    if (!st) {
      child_.terminate();
      warning = name_ + " did not exit within " + std::to_string(options_.shutdown_grace.count()) +
                " ms after Shutdown and was stopped";
    } else if (!st->success() && !warning) {
      warning = name_ + " " + st->describe() + " after Shutdown" + child_end_text();
    }
  }
  client_.reset();
  remove_socket();
  shut_down_ = true;
  return warning;
}

void PeerLink::abort() {
  client_.reset();
  if (owns_server() && child_.running()) child_.terminate(std::chrono::milliseconds(2000));
  remove_socket();
  shut_down_ = true;
}

std::optional<std::string> PeerLink::ended() {
  if (!owns_server() || shut_down_) return std::nullopt;
  if (auto st = child_.poll()) return name_ + " " + st->describe() + child_end_text();
  return std::nullopt;
}

void PeerLink::remove_socket() {
  if (socket_path_.empty()) return;
  std::error_code ec;
  fs::remove(socket_path_, ec);
}

}  // namespace bdl::orchestrator
