#pragma once
// SIGINT and SIGTERM for a server executable (lbm_server, dem_adapter).
//
// A signal asks the server to stop once the request in progress has been
// answered (pass stop_requested to Server::serve and to whatever loops the
// server runs between exchanges), so that a client waiting for a reply gets
// it whole. When the process that started the server is gone, nobody waits.
// The orchestrator starts its servers with PR_SET_PDEATHSIG = SIGTERM; a
// server whose orchestrator was killed in the middle of a long request (the
// preparation of a ring, DEM cycles without the lattice) would otherwise run
// that request to its end and keep its endpoint in the run folder as long.
// So when the server was started that way (PR_GET_PDEATHSIG set) and its
// parent has changed, the signal ends the process at once, with status 128 +
// the signal. A server started by hand stops after answering, whoever its
// parent is by then.
#include <string>

namespace bdl::protocol {

// Installs the handlers and records the current parent process. Call once,
// early in main().
void install_stop_signals();

// True once SIGINT or SIGTERM has arrived (async-signal-safe to set, cheap to read).
bool stop_requested();

// The endpoint the server has bound: an ipc:// socket file is removed by the
// early exit, which skips Server's destructor (where it is removed otherwise).
// Call once the server is bound; other transports are ignored.
void remove_on_early_exit(const std::string& endpoint);

}  // namespace bdl::protocol
