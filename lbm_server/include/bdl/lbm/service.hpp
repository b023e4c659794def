// The lbm_server's request handler: bdl.v1 requests in, bdl::lbm::Solver
// behind them. Kept apart from main() so tests can drive it in-process.
#pragma once

#include <memory>
#include <string>

#include "bdl/lbm/solver.hpp"
#include "bdl/v1/bdl.pb.h"

namespace bdl::lbm {

// Converts a wire configuration into solver parameters (SI both sides).
SolverParams params_from_config(const v1::LbmConfig& config);

class Service {
 public:
  Service();
  ~Service();
  // Fills `reply` (exactly one body). Returns false after a Shutdown.
  // Throws protocol::RequestError for requests it refuses.
  bool handle(const v1::Request& request, v1::Reply& reply);

  const Solver* solver() const { return solver_.get(); }

 private:
  void configure(const v1::LbmConfig& config, v1::Reply& reply);
  void step(const v1::ParticleBatch& batch, v1::Reply& reply);
  void advance(const v1::Advance& advance, v1::Reply& reply);
  void field(v1::Reply& reply);
  void save_state(const std::string& path, v1::Reply& reply);
  void load_state(const std::string& path, v1::Reply& reply);
  static std::string fingerprint(const v1::LbmConfig& config);
  Solver& need_solver();

  bool hello_ = false;
  std::vector<double> ux_then_, uy_then_;  // velocity snapshot for the change measure
  std::unique_ptr<Solver> solver_;
  std::string configured_;  // fingerprint() of the configuration in use
};

}  // namespace bdl::lbm
