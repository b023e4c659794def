#include "bdl/protocol/stop_signal.hpp"

#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>

namespace bdl::protocol {

namespace {
// A signal handler may touch nothing else; all three are set before the
// handlers are installed and only read (or g_stop set to 1) after.
volatile std::sig_atomic_t g_stop = 0;
pid_t g_parent = 0;
bool g_tied_to_parent = false;

extern "C" void on_stop_signal(int sig) {
  // getppid and _exit are async-signal-safe; a reparented server (its
  // starter gone) has nobody to answer, so nothing is lost by not waiting.
  if (g_tied_to_parent && ::getppid() != g_parent) ::_exit(128 + sig);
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

}  // namespace bdl::protocol
