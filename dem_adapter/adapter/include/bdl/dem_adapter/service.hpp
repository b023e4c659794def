// The dem_adapter's request handler: bdl.v1 DEM requests in, a Backend behind
// them. Kept apart from main() so tests can drive it in-process. The wire
// messages are converted to the Backend's plain SI structs here and nowhere
// else.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bdl/dem_adapter/backend.hpp"
#include "bdl/v1/bdl.pb.h"

namespace bdl::dem_adapter {

// Wire to backend conversions (SI both sides). Throw protocol::RequestError
// (CODE_INVALID_ARGUMENT) for what cannot be converted.
Config config_from_wire(const v1::DemConfig& config);
PrepareSpec prepare_from_wire(const v1::DemPrepare& prepare);
Load load_from_wire(const v1::DemLoad& load);

class Service {
 public:
  // `stopped` (optional): the process's stop flag. A coupled run asks it
  // between exchanges and gives up with an error when it is set, and so does
  // the wait for the lbm_server's answer (ClientOptions::interrupted).
  explicit Service(std::unique_ptr<Backend> backend, std::function<bool()> stopped = {});
  ~Service();
  // Fills `reply` (exactly one body). Returns false after a Shutdown.
  // Throws protocol::RequestError for requests it refuses.
  bool handle(const v1::Request& request, v1::Reply& reply);

  Backend& backend() { return *backend_; }

 private:
  void configure(const v1::DemConfig& config, v1::Reply& reply);
  void prepare(const v1::DemPrepare& prepare, v1::Reply& reply);
  void run(const v1::DemRun& run, v1::Reply& reply);
  void state(bool outlines, v1::Reply& reply);
  void remove(const v1::RemoveGrains& remove, v1::Reply& reply);
  void couple(const v1::DemCouple& couple, v1::Reply& reply);
  void save_state(const std::string& path, v1::Reply& reply);
  void load_state(const std::string& path, v1::Reply& reply);
  // One coupling exchange: poses out, forces in, n_sub DEM steps (none
  // and zero velocities when frozen).
  void exchange(const Load& load, bool frozen);

  bool hello_ = false;
  std::unique_ptr<Backend> backend_;
  std::function<bool()> stopped_;
  State state_;          // reused between state requests and exchanges
  double dt_dem0_ = 0;   // s, of the prepared specimen
  std::string configured_;  // the DemConfig in use, for checkpoints (threads cleared)

  // The data plane to the lbm_server (after DemCouple). Every buffer is
  // kept between exchanges so that a steady run allocates nothing.
  struct Coupling;
  std::unique_ptr<Coupling> coupling_;
};

}  // namespace bdl::dem_adapter
