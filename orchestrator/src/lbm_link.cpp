#include "bdl/orchestrator/lbm_link.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/peer_link.hpp"

namespace bdl::orchestrator {

namespace fs = std::filesystem;
namespace v1 = bdl::v1;

Interrupted::Interrupted(int sig) : RunError("interrupted by " + signal_name(sig)), signal_(sig) {}

v1::LbmConfig lbm_config_base(const Case& c) {
  v1::LbmConfig cfg;
  cfg.set_spacing_m(c.lbm.spacing_m);
  cfg.set_tau(c.lbm.tau);
  cfg.set_density_kg_m3(c.lbm.density_kg_m3);
  cfg.set_viscosity_m2_s(c.lbm.viscosity_m2_s);
  cfg.set_collision(c.lbm.collision == Collision::trt ? v1::COLLISION_TRT : v1::COLLISION_BGK);
  cfg.set_weighting(c.lbm.weighting == Weighting::b2 ? v1::WEIGHTING_B2 : v1::WEIGHTING_B1);
  switch (c.lbm.solid_operator) {
    case SolidOperator::sc1: cfg.set_solid_operator(v1::SOLID_OPERATOR_SC1); break;
    case SolidOperator::sc2: cfg.set_solid_operator(v1::SOLID_OPERATOR_SC2); break;
    case SolidOperator::sc3: cfg.set_solid_operator(v1::SOLID_OPERATOR_SC3); break;
  }
  cfg.set_hydraulic_radius_multiplier(c.lbm.hydraulic_radius_multiplier);
  cfg.set_depth_m(c.dem.depth_m);
  cfg.set_threads(static_cast<std::uint32_t>(c.lbm.threads));
  return cfg;
}

std::string last_line_of(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) last = line;
  }
  if (last.size() > 200) last = last.substr(0, 200) + "...";
  return last;
}

LbmLink::LbmLink(const LbmLinkOptions& options) {
  PeerLinkOptions p;
  p.endpoint = options.endpoint;
  p.program = options.server_program;
  p.run_dir = options.run_dir;
  p.request_timeout = options.request_timeout;
  p.start_timeout = options.start_timeout;
  p.shutdown_grace = options.shutdown_grace;
  p.takes_turns = options.takes_turns;
  link_ = std::make_unique<PeerLink>(kPeerName, v1::ROLE_LBM_SERVER, "lbm.sock", p);
}

LbmLink::~LbmLink() = default;  // PeerLink's destructor kills a child that was not shut down

const std::string& LbmLink::endpoint() const { return link_->endpoint(); }
const v1::Hello& LbmLink::peer_hello() const { return link_->peer_hello(); }
bool LbmLink::owns_server() const { return link_->owns_server(); }
std::string LbmLink::log_path() const { return link_->log_path(); }

void LbmLink::call(const char* what, const v1::Request& request, v1::Reply& reply) {
  link_->call(what, request, reply);
}

v1::ConfigureReply LbmLink::configure(const v1::LbmConfig& config) {
  v1::Request req;
  *req.mutable_configure_lbm() = config;
  call("configure", req, reply_);
  if (!reply_.has_configured()) throw RunError("lbm_server answered configure with something else");
  return reply_.configured();
}

v1::FluidStatus LbmLink::advance(std::uint32_t steps) {
  v1::Request req;
  req.mutable_advance()->set_steps(steps);
  call("advance", req, reply_);
  if (!reply_.has_status()) throw RunError("lbm_server answered advance with something else");
  return reply_.status();
}

void LbmLink::field(v1::FieldReply& out) {
  v1::Request req;
  req.mutable_field();
  call("field request", req, reply_);
  if (!reply_.has_field()) throw RunError("lbm_server answered the field request with something else");
  out.Swap(reply_.mutable_field());
}

void LbmLink::set_pressure(const std::string& region, double pressure_pa) {
  v1::Request req;
  req.mutable_set_pressure()->set_region(region);
  req.mutable_set_pressure()->set_pressure_pa(pressure_pa);
  call("set_pressure", req, reply_);
}

void LbmLink::save_state(const std::string& path) {
  v1::Request req;
  req.mutable_save_state()->set_path(path);
  call("checkpoint", req, reply_);
}

void LbmLink::load_state(const std::string& path) {
  v1::Request req;
  req.mutable_load_state()->set_path(path);
  call("reading a checkpoint", req, reply_);
}

std::optional<std::string> LbmLink::shutdown() { return link_->shutdown(); }

std::optional<std::string> LbmLink::ended() { return link_->ended(); }

void LbmLink::abort() { link_->abort(); }

}  // namespace bdl::orchestrator
