// SIGINT / SIGTERM / SIGCHLD handling for a run.
//
// The handlers only record the signal. They are installed without SA_RESTART,
// so a blocking request in progress returns early (EINTR) and the run can stop
// at once: it kills its child processes, writes a failed summary and exits.
#pragma once

namespace bdl::orchestrator {

class SignalScope {
 public:
  SignalScope();   // installs the handlers, clears the flags
  ~SignalScope();  // restores the previous handlers
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;
};

// The SIGINT or SIGTERM received since the scope began, or 0.
int stop_signal();
// True once a SIGCHLD arrived since the scope began (or since the last clear).
bool child_signalled();
void clear_child_signalled();
// For tests: behave as if `sig` had arrived.
void raise_stop_signal_for_test(int sig);

}  // namespace bdl::orchestrator
