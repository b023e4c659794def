// The orchestrator's side of dem_adapter: start (or connect to) the DEM
// process, handshake (role ROLE_DEM_ADAPTER), and the requests a run makes:
// configure, prepare, run, state, shutdown. Failures are RunErrors naming
// dem_adapter (and, for a child that died, its exit status or signal).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bdl/orchestrator/peer_link.hpp"

namespace bdl::orchestrator {

// The liggghts backend's input, sent with every configure.
struct LiggghtsInput {
  std::string script;       // the script's text
  std::string script_name;  // its path as the case gives it
  std::string log_path;     // LIGGGHTS's log (in the run folder); empty: none
};

struct DemLinkOptions {
  std::string endpoint;         // connect here when set (--dem); else start a child
  std::string adapter_program;  // the dem_adapter executable for a child
  std::string backend = "native";  // --backend of the child
  std::string run_dir;          // the child's dem.sock and dem_adapter.log go here
  std::optional<LiggghtsInput> liggghts;  // backend liggghts
  std::chrono::milliseconds request_timeout{60000};
  std::chrono::milliseconds prepare_timeout{1800000};  // compaction of a large specimen
  std::chrono::milliseconds start_timeout{15000};
  std::chrono::milliseconds shutdown_grace{5000};
  bool takes_turns = false;  // PeerLinkOptions::takes_turns
};

class DemLink {
 public:
  static constexpr const char* kPeerName = "dem_adapter";

  explicit DemLink(const DemLinkOptions& options);

  const std::string& endpoint() const { return link_.endpoint(); }
  const bdl::v1::Hello& peer_hello() const { return link_.peer_hello(); }
  bool owns_server() const { return link_.owns_server(); }
  std::string log_path() const { return link_.log_path(); }

  bdl::v1::DemConfigured configure(const bdl::v1::DemConfig& config);
  bdl::v1::DemPrepared prepare(const bdl::v1::DemPrepare& prepare);
  // `cycles` DEM steps under `load` (time_step 0: dt_dem0); cycles 0 = status only.
  bdl::v1::DemStatus run(std::uint64_t cycles, const bdl::v1::DemLoad& load, double time_step_s = 0);
  bdl::v1::DemStatus status() { return run(0, bdl::v1::DemLoad{}); }
  // outlines: with each grain's outline (for write_particles_vtp).
  void state(bdl::v1::DemState& out, bool outlines = false);

  // Connects dem_adapter to the lbm_server at `lbm_endpoint` (configured,
  // with time step dt_lb) for the data plane; it registers every grain.
  bdl::v1::DemCoupled couple(const std::string& lbm_endpoint, double dt_lb_s,
                             std::chrono::milliseconds exchange_timeout);
  // `cycles` coupled DEM cycles (rounded up to whole exchanges of n_sub).
  // frozen: the grains hold still (DemRun.frozen).
  // stop_above_mach > 0: the run ends after the first exchange past that Mach number.
  bdl::v1::DemStatus run_coupled(std::uint64_t cycles, const bdl::v1::DemLoad& load, bool frozen = false,
                                 double stop_above_mach = 0.0);
  void remove(const std::vector<std::uint32_t>& ids);
  // Checkpoints (bdl.proto SaveState / LoadState): `path` as dem_adapter sees it.
  void save_state(const std::string& path);
  bdl::v1::DemPrepared load_state(const std::string& path);

  std::optional<std::string> shutdown() { return link_.shutdown(); }
  void abort() { link_.abort(); }
  std::optional<std::string> ended() { return link_.ended(); }

 private:
  static PeerLinkOptions peer_options(const DemLinkOptions& o);

  DemLinkOptions options_;
  // dem_adapter's per-exchange timeout (from couple()): a coupled run is
  // given that much longer than a plain request, so that a silent lbm_server
  // is reported by dem_adapter, naming it, before this side gives up.
  std::chrono::milliseconds exchange_timeout_{0};
  PeerLink link_;
  bdl::v1::Reply reply_;
};

}  // namespace bdl::orchestrator
