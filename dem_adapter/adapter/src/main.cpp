// dem_adapter --backend native|liggghts --bind ENDPOINT: serves bdl.v1 DEM
// requests until Shutdown, SIGINT or SIGTERM.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>

#include "bdl/dem_adapter/backends.hpp"
#include "bdl/dem_adapter/service.hpp"
#include "bdl/protocol/stop_signal.hpp"
#include "bdl/protocol/transport.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bdl DEM adapter (native polygon DEM; LIGGGHTS 3.8 as a library)"};
  std::string backend_name;
  std::string bind;
  std::string level = "info";
  app.add_option("--backend", backend_name, "native | liggghts")->required()->check(CLI::IsMember({"native", "liggghts"}));
  app.add_option("--bind", bind, "ZeroMQ endpoint to bind, e.g. ipc:///tmp/dem.sock or tcp://127.0.0.1:5556")
      ->required();
  app.add_option("--log-level", level, "trace | debug | info | warn | error")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(level));
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [dem_adapter] [%l] %v");

  std::unique_ptr<bdl::dem_adapter::Backend> backend;
  try {
    backend = bdl::dem_adapter::make_backend(backend_name);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_adapter: %s\n", e.what());
    return 2;
  }

  bdl::protocol::install_stop_signals();
  try {
    bdl::protocol::Context context;
    bdl::protocol::Server server(context, bind, {.name = "dem_adapter"});
    bdl::protocol::remove_on_early_exit(server.endpoint());
    spdlog::info("listening on {} ({} backend)", server.endpoint(), backend->name());
    bdl::dem_adapter::Service service(std::move(backend), bdl::protocol::stop_requested);
    server.serve([&](const bdl::v1::Request& req, bdl::v1::Reply& rep) { return service.handle(req, rep); },
                 bdl::protocol::stop_requested);
    spdlog::info(bdl::protocol::stop_requested() ? "stopped by signal" : "done");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_adapter: %s\n", e.what());
    return 1;
  }
  return 0;
}
