#include "bdl/orchestrator/coupling.hpp"

namespace bdl::orchestrator {

nlohmann::ordered_json coupled_numerics(const Case& c, const bdl::v1::ConfigureReply& lattice,
                                        const bdl::v1::DemCoupled& coupled, double dt_dem0_s) {
  nlohmann::ordered_json n;
  n["h_m"] = c.lbm.spacing_m;
  n["tau"] = c.lbm.tau;
  n["nx"] = lattice.nx();
  n["ny"] = lattice.ny();
  n["dt_lb_s"] = lattice.dt_s();
  n["dt_dem0_s"] = dt_dem0_s;
  n["dt_dem_s"] = coupled.dt_dem_s();
  n["n_sub"] = coupled.sub_steps();
  n["expected_mach"] = lattice.expected_mach();
  n["max_mach"] = nullptr;
  return n;
}

}  // namespace bdl::orchestrator
