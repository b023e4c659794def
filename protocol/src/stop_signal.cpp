#include "bdl/protocol/stop_signal.hpp"

#include "bdl/protocol/transport.hpp"

#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace bdl::protocol {

namespace {
// A signal handler may touch nothing else. The parent and the tie to it are
// set before the handlers are installed, the socket file once after the bind
// (its flag last); the handler only reads them and sets g_stop.
volatile std::sig_atomic_t g_stop = 0;
pid_t g_parent = 0;
bool g_tied_to_parent = false;
char g_socket_file[4096] = {};
volatile std::sig_atomic_t g_socket_file_set = 0;  // set after g_socket_file is whole

extern "C" void on_stop_signal(int sig) {
  // getppid and _exit are async-signal-safe; a reparented server (its
  // starter gone) has nobody to answer, so nothing is lost by not waiting.
  if (g_tied_to_parent && ::getppid() != g_parent) {
    if (g_socket_file_set != 0) {
      std::atomic_signal_fence(std::memory_order_acquire);
      ::unlink(g_socket_file);  // async-signal-safe too
    }
    ::_exit(128 + sig);
  }
  g_stop = 1;
}
}  // namespace

void install_stop_signals() {
  g_parent = ::getppid();
  // Only a server started to die with its parent (the setting survives
  // exec): one started by hand whose shell has gone still answers first.
  int death_signal = 0;
  g_tied_to_parent = ::prctl(PR_GET_PDEATHSIG, &death_signal) == 0 && death_signal != 0;
  struct sigaction sa{};
  sa.sa_handler = on_stop_signal;
  ::sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // as std::signal on glibc: a blocking call resumes
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop != 0; }

void remove_on_early_exit(const std::string& endpoint) {
  const std::string path = ipc_socket_file(endpoint);
  // Empty: no file to remove; too long: no socket path the kernel takes is.
  if (path.empty() || path.size() >= sizeof g_socket_file) return;
  std::memcpy(g_socket_file, path.c_str(), path.size() + 1);
  std::atomic_signal_fence(std::memory_order_release);  // the path before its flag, for the handler
  g_socket_file_set = 1;
}

}  // namespace bdl::protocol
