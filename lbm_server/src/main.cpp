// lbm_server --bind ENDPOINT: serves bdl.v1 LBM requests until Shutdown,
// SIGINT or SIGTERM.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>

#include "bdl/lbm/service.hpp"
#include "bdl/protocol/stop_signal.hpp"
#include "bdl/protocol/transport.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bdl lattice Boltzmann server (D2Q9, immersed moving boundary)"};
  std::string bind;
  std::string level = "info";
  app.add_option("--bind", bind, "ZeroMQ endpoint to bind, e.g. ipc:///tmp/lbm.sock or tcp://127.0.0.1:5555")
      ->required();
  app.add_option("--log-level", level, "trace | debug | info | warn | error")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(level));
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [lbm_server] [%l] %v");

  bdl::protocol::install_stop_signals();
  try {
    bdl::protocol::Context context;
    bdl::protocol::Server server(context, bind, {.name = "lbm_server"});
    bdl::protocol::remove_on_early_exit(server.endpoint());
    spdlog::info("listening on {}", server.endpoint());
    bdl::lbm::Service service;
    server.serve([&](const bdl::v1::Request& req, bdl::v1::Reply& rep) { return service.handle(req, rep); },
                 bdl::protocol::stop_requested);
    spdlog::info(bdl::protocol::stop_requested() ? "stopped by signal" : "done");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lbm_server: %s\n", e.what());
    return 1;
  }
  return 0;
}
