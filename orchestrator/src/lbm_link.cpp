#include "bdl/orchestrator/lbm_link.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "bdl/orchestrator/signals.hpp"

namespace bdl::orchestrator {

namespace fs = std::filesystem;
namespace v1 = bdl::v1;

Interrupted::Interrupted(int sig) : RunError("interrupted by " + signal_name(sig)), signal_(sig) {}

std::string last_line_of(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) last = line;
  }
  if (last.size() > 200) last = last.substr(0, 200) + "...";
  return last;
}

namespace {

void throw_if_stopped() {
  if (int sig = stop_signal()) throw Interrupted(sig);
}

// An ipc:// path must fit sockaddr_un (108 bytes); fall back to the temp dir.
std::string socket_path_for(const std::string& run_dir) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(run_dir) / "lbm.sock", ec);
  if (!ec && p.string().size() < 100) return p.string();
  fs::path rel = fs::path(run_dir) / "lbm.sock";
  if (rel.string().size() < 100) return rel.string();
  return (fs::temp_directory_path() / ("bdl-" + std::to_string(::getpid()) + "-lbm.sock")).string();
}

}  // namespace

LbmLink::LbmLink(const LbmLinkOptions& options) : options_(options) {
  throw_if_stopped();
  if (options_.endpoint.empty()) {
    socket_path_ = socket_path_for(options_.run_dir);
    std::error_code ec;
    fs::remove(socket_path_, ec);  // a stale socket of an earlier run
    endpoint_ = "ipc://" + socket_path_;
    log_path_ = (fs::path(options_.run_dir) / "lbm_server.log").string();
    SpawnOptions so;
    so.program = options_.server_program;
    so.args = {"--bind", endpoint_};
    so.output_path = log_path_;
    try {
      child_ = ChildProcess::spawn(so);
    } catch (const std::exception& e) {
      throw RunError(std::string("cannot start lbm_server: ") + e.what());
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
        throw RunError("lbm_server " + st->describe() + " before answering Hello" + child_end_text());
      }
    }
    try {
      protocol::Client probe(*context_, endpoint_,
                             protocol::ClientOptions{kPeerName, std::chrono::milliseconds(250),
                                                     protocol::kDefaultMaxMessageBytes});
      hello_ = probe.handshake(v1::ROLE_ORCHESTRATOR, v1::ROLE_LBM_SERVER);
      break;
    } catch (const protocol::TimeoutError&) {
      if (std::chrono::steady_clock::now() >= deadline) {
        throw RunError(std::string(kPeerName) + " did not answer Hello within " +
                       std::to_string(options_.start_timeout.count() / 1000) + " s at " + endpoint_ +
                       child_end_text());
      }
    } catch (const protocol::RemoteError& e) {
      throw RunError(std::string("handshake failed: ") + e.what());
    } catch (const protocol::TransportError& e) {
      throw_if_stopped();
      if (owns_server()) {
        if (auto st = child_.wait_for(std::chrono::milliseconds(200))) {
          throw RunError("lbm_server " + st->describe() + " before answering Hello" + child_end_text());
        }
      }
      // EINTR from a stray SIGCHLD: try again; anything else is final.
      if (std::string(e.what()).find("nterrupted") == std::string::npos) {
        throw RunError(std::string("handshake failed: ") + e.what());
      }
    }
  }
  client_ = std::make_unique<protocol::Client>(
      *context_, endpoint_,
      protocol::ClientOptions{kPeerName, options_.request_timeout, protocol::kDefaultMaxMessageBytes});
}

LbmLink::~LbmLink() {
  try {
    if (!shut_down_) abort();
  } catch (...) {
  }
}

std::string LbmLink::child_end_text() {
  if (log_path_.empty()) return {};
  std::string s = " (see " + log_path_;
  const std::string last = last_line_of(log_path_);
  if (!last.empty()) s += ": \"" + last + "\"";
  return s + ")";
}

void LbmLink::fail(const char* what, const std::exception& e) {
  throw_if_stopped();
  const bool refused = dynamic_cast<const protocol::RemoteError*>(&e) != nullptr;
  if (owns_server()) {
    // A child that died interrupts the wait (SIGCHLD) or times it out; one
    // that refused a request is alive and answering.
    const auto st = refused ? child_.poll() : child_.wait_for(std::chrono::milliseconds(500));
    if (st) {
      throw RunError(std::string("lbm_server ") + st->describe() + " during " + what + child_end_text());
    }
  }
  // The transport prefixes the peer's name; a server that names itself too
  // would read "lbm_server: lbm_server: ...".
  std::string text = e.what();
  const std::string twice = std::string(kPeerName) + ": " + kPeerName + ": ";
  if (text.rfind(twice, 0) == 0) text.erase(0, std::string(kPeerName).size() + 2);
  if (refused) {
    throw RunError(std::string(what) + " refused: " + text);
  }
  throw RunError(std::string(what) + " failed: " + text);
}

void LbmLink::call(const char* what, const v1::Request& request, v1::Reply& reply) {
  throw_if_stopped();
  if (!client_) throw RunError(std::string("lbm_server is not connected (") + what + ")");
  try {
    client_->call(request, reply);
  } catch (const protocol::TransportError& e) {
    fail(what, e);
  }
}

v1::ConfigureReply LbmLink::configure(const v1::LbmConfig& config) {
  v1::Request req;
  *req.mutable_configure_lbm() = config;
  call("configure", req, reply_);
  if (!reply_.has_configured()) throw RunError("lbm_server answered configure with something else");
  return reply_.configured();
}

v1::FluidStatus LbmLink::advance(std::uint32_t steps) {
  v1::Request req;
  req.mutable_advance()->set_steps(steps);
  call("advance", req, reply_);
  if (!reply_.has_status()) throw RunError("lbm_server answered advance with something else");
  return reply_.status();
}

void LbmLink::field(v1::FieldReply& out) {
  v1::Request req;
  req.mutable_field();
  call("field request", req, reply_);
  if (!reply_.has_field()) throw RunError("lbm_server answered the field request with something else");
  out.Swap(reply_.mutable_field());
}

void LbmLink::set_pressure(const std::string& region, double pressure_pa) {
  v1::Request req;
  req.mutable_set_pressure()->set_region(region);
  req.mutable_set_pressure()->set_pressure_pa(pressure_pa);
  call("set_pressure", req, reply_);
}

std::optional<std::string> LbmLink::shutdown() {
  std::optional<std::string> warning;
  if (shut_down_) return warning;
  v1::Request req;
  req.mutable_shutdown();
  try {
    call("shutdown", req, reply_);
  } catch (const Interrupted&) {
    throw;
  } catch (const RunError& e) {
    warning = e.what();
  }
  if (owns_server()) {
    auto st = child_.wait_for(options_.shutdown_grace);
    if (!st) {
      child_.terminate();
      warning = "lbm_server did not exit within " + std::to_string(options_.shutdown_grace.count()) +
                " ms after Shutdown and was stopped";
    } else if (!st->success() && !warning) {
      warning = "lbm_server " + st->describe() + " after Shutdown" + child_end_text();
    }
  }
  client_.reset();
  remove_socket();
  shut_down_ = true;
  return warning;
}

void LbmLink::abort() {
  client_.reset();
  if (owns_server() && child_.running()) child_.terminate(std::chrono::milliseconds(2000));
  remove_socket();
  shut_down_ = true;
}

void LbmLink::remove_socket() {
  if (socket_path_.empty()) return;
  std::error_code ec;
  fs::remove(socket_path_, ec);
}

}  // namespace bdl::orchestrator
