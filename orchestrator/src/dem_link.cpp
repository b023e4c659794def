#include "bdl/orchestrator/dem_link.hpp"

namespace bdl::orchestrator {

namespace v1 = bdl::v1;

PeerLinkOptions DemLink::peer_options(const DemLinkOptions& o) {
  PeerLinkOptions p;
  p.endpoint = o.endpoint;
  p.program = o.adapter_program;
  p.args = {"--backend", o.backend};
  p.run_dir = o.run_dir;
  p.request_timeout = o.request_timeout;
  p.start_timeout = o.start_timeout;
  p.shutdown_grace = o.shutdown_grace;
  p.takes_turns = o.takes_turns;
  return p;
}

DemLink::DemLink(const DemLinkOptions& options)
    : options_(options), link_(kPeerName, v1::ROLE_DEM_ADAPTER, "dem.sock", peer_options(options)) {}

v1::DemConfigured DemLink::configure(const v1::DemConfig& config) {
  v1::Request req;
  *req.mutable_configure_dem() = config;
  if (options_.liggghts) {
    auto* l = req.mutable_configure_dem()->mutable_liggghts();
    l->set_script(options_.liggghts->script);
    l->set_script_name(options_.liggghts->script_name);
    l->set_log_path(options_.liggghts->log_path);
  }
  link_.call("DEM configure", req, reply_);
  if (!reply_.has_dem_configured()) throw RunError("dem_adapter answered configure with something else");
  return reply_.dem_configured();
}

v1::DemPrepared DemLink::prepare(const v1::DemPrepare& prepare) {
  v1::Request req;
  *req.mutable_prepare_dem() = prepare;
  link_.call("specimen preparation", req, reply_, options_.prepare_timeout);
  if (!reply_.has_dem_prepared()) throw RunError("dem_adapter answered prepare with something else");
  return reply_.dem_prepared();
}

v1::DemStatus DemLink::run(std::uint64_t cycles, const v1::DemLoad& load, double time_step_s) {
  v1::Request req;
  auto* r = req.mutable_run_dem();
  r->set_cycles(cycles);
  *r->mutable_load() = load;
  r->set_time_step_s(time_step_s);
  link_.call("DEM run", req, reply_);
  if (!reply_.has_dem_status()) throw RunError("dem_adapter answered run with something else");
  return reply_.dem_status();
}

v1::DemCoupled DemLink::couple(const std::string& lbm_endpoint, double dt_lb_s,
                              std::chrono::milliseconds exchange_timeout) {
  v1::Request req;
  auto* c = req.mutable_couple_dem();
  c->set_lbm_endpoint(lbm_endpoint);
  c->set_lbm_time_step_s(dt_lb_s);
  c->set_timeout_ms(static_cast<std::uint32_t>(exchange_timeout.count()));
  link_.call("coupling to lbm_server", req, reply_);
  if (!reply_.has_dem_coupled()) throw RunError("dem_adapter answered the coupling request with something else");
  exchange_timeout_ = exchange_timeout;
  return reply_.dem_coupled();
}

v1::DemStatus DemLink::run_coupled(std::uint64_t cycles, const v1::DemLoad& load, bool frozen,
                                  double stop_above_mach) {
  v1::Request req;
  auto* r = req.mutable_run_dem();
  r->set_cycles(cycles);
  *r->mutable_load() = load;
  r->set_coupled(true);
  r->set_frozen(frozen);
  r->set_stop_above_mach(stop_above_mach);
  link_.call("coupled run", req, reply_, options_.request_timeout + exchange_timeout_);
  if (!reply_.has_dem_status()) throw RunError("dem_adapter answered run with something else");
  return reply_.dem_status();
}

void DemLink::remove(const std::vector<std::uint32_t>& ids) {
  v1::Request req;
  auto* r = req.mutable_remove_grains();
  r->mutable_id()->Assign(ids.begin(), ids.end());
  link_.call("grain removal", req, reply_);
  if (!reply_.has_ack()) throw RunError("dem_adapter answered the removal with something else");
}

void DemLink::save_state(const std::string& path) {
  v1::Request req;
  req.mutable_save_state()->set_path(path);
  link_.call("checkpoint", req, reply_);
  if (!reply_.has_ack()) throw RunError("dem_adapter answered the checkpoint with something else");
}

v1::DemPrepared DemLink::load_state(const std::string& path) {
  v1::Request req;
  req.mutable_load_state()->set_path(path);
  link_.call("reading a checkpoint", req, reply_, options_.prepare_timeout);
  if (!reply_.has_dem_prepared()) throw RunError("dem_adapter answered the checkpoint's reading with something else");
  return reply_.dem_prepared();
}

void DemLink::state(v1::DemState& out, bool outlines) {
  v1::Request req;
  req.mutable_dem_state()->set_outlines(outlines);
  link_.call("DEM state request", req, reply_);
  if (!reply_.has_dem_state()) throw RunError("dem_adapter answered the state request with something else");
  out.Swap(reply_.mutable_dem_state());
}

}  // namespace bdl::orchestrator
