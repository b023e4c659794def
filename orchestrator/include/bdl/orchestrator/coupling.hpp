// What the coupled kinds (sedimentation, permeability, sand_production)
// share: their run options and the numerics block of summary.json.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>

#include "bdl/orchestrator/case.hpp"
#include "bdl/v1/bdl.pb.h"

namespace bdl::orchestrator {

struct CoupledRunOptions {
  bool terminal = false;         // progress on one redrawn line
  double log_interval_s = 10.0;  // otherwise a log line at most this often
  // dem_adapter's wait for each lbm_server exchange (DemCouple.timeout_ms).
  std::chrono::milliseconds exchange_timeout{30000};
  // sand_production: go on from the run folder's checkpoint (orchestrator
  // resume) instead of preparing a specimen.
  bool resume = false;
  // sand_production: writes summary.json as it stands, with status
  // "running", after every checkpoint, so that a run killed without warning
  // (SIGKILL, a power cut) still shows its completed stages. Empty: nothing
  // is written before the end.
  std::function<void()> save_summary;
};

// summary.json's "numerics" of a coupled run: h_m, tau, nx, ny, dt_lb_s,
// dt_dem0_s, dt_dem_s, n_sub, expected_mach, and max_mach (null until the
// run sets it).
nlohmann::ordered_json coupled_numerics(const Case& c, const bdl::v1::ConfigureReply& lattice,
                                        const bdl::v1::DemCoupled& coupled, double dt_dem0_s);

}  // namespace bdl::orchestrator
