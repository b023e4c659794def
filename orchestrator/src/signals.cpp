#include "bdl/orchestrator/signals.hpp"

#include <signal.h>

#include <csignal>

namespace bdl::orchestrator {

namespace {
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_child = 0;
struct sigaction g_old_int, g_old_term, g_old_chld;

extern "C" void on_stop(int sig) {
  if (g_stop == 0) g_stop = sig;
}
extern "C" void on_child(int) { g_child = 1; }
}  // namespace

SignalScope::SignalScope() {
  g_stop = 0;
  g_child = 0;
  struct sigaction sa{};
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking calls return with EINTR
  sa.sa_handler = on_stop;
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
  sa.sa_handler = on_child;
  sa.sa_flags = SA_NOCLDSTOP;
  sigaction(SIGCHLD, &sa, &g_old_chld);
}

SignalScope::~SignalScope() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  sigaction(SIGCHLD, &g_old_chld, nullptr);
}

int stop_signal() { return static_cast<int>(g_stop); }
bool child_signalled() { return g_child != 0; }
void clear_child_signalled() { g_child = 0; }
void raise_stop_signal_for_test(int sig) { g_stop = sig; }

}  // namespace bdl::orchestrator
