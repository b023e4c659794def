#include "bdl/lbm/service.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>

#include "bdl/protocol/transport.hpp"

namespace bdl::lbm {

using protocol::RequestError;
using v1::Error;

SolverParams params_from_config(const v1::LbmConfig& c) {
  SolverParams p;
  p.spacing_m = c.spacing_m();
  p.tau = c.tau();
  p.density_kg_m3 = c.density_kg_m3();
  p.viscosity_m2_s = c.viscosity_m2_s();
  p.domain = {c.domain().x_min(), c.domain().y_min(), c.domain().x_max(), c.domain().y_max()};
  p.collision = c.collision() == v1::COLLISION_TRT ? Collision::trt : Collision::bgk;
  p.weighting = c.weighting() == v1::WEIGHTING_B2 ? Weighting::b2 : Weighting::b1;
  switch (c.solid_operator()) {
    case v1::SOLID_OPERATOR_SC2: p.solid_operator = SolidOperator::sc2; break;
    case v1::SOLID_OPERATOR_SC3: p.solid_operator = SolidOperator::sc3; break;
    default: p.solid_operator = SolidOperator::sc1; break;
  }
  p.hydraulic_radius_multiplier = c.hydraulic_radius_multiplier() > 0 ? c.hydraulic_radius_multiplier() : 1.0;
  p.walls = {};
  for (int s : c.walls()) {
    switch (s) {
      case v1::SIDE_X_MIN: p.walls[static_cast<int>(Side::x_min)] = true; break;
      case v1::SIDE_X_MAX: p.walls[static_cast<int>(Side::x_max)] = true; break;
      case v1::SIDE_Y_MIN: p.walls[static_cast<int>(Side::y_min)] = true; break;
      case v1::SIDE_Y_MAX: p.walls[static_cast<int>(Side::y_max)] = true; break;
      default: throw std::invalid_argument("lbm: unknown wall side " + std::to_string(s));
    }
  }
  p.periodic_x = c.periodic_x();
  p.periodic_y = c.periodic_y();
  for (const auto& r : c.pressure_regions()) {
    p.pressure_regions.push_back({r.name(), r.kind() == v1::PressureRegion::KIND_FRAME,
                                  {r.box().x_min(), r.box().y_min(), r.box().x_max(), r.box().y_max()},
                                  r.pressure_pa()});
  }
  p.body_force_n_m3 = {c.body_force_n_m3().x(), c.body_force_n_m3().y()};
  p.depth_m = c.depth_m() > 0 ? c.depth_m() : 1.0;
  p.threads = c.threads() > 0 ? static_cast<int>(c.threads()) : 1;
  return p;
}

Service::Service() = default;
Service::~Service() = default;

Solver& Service::need_solver() {
  if (!solver_) throw RequestError(Error::CODE_BAD_STATE, "lbm_server: not configured yet");
  return *solver_;
}

bool Service::handle(const v1::Request& request, v1::Reply& reply) {
  using R = v1::Request;
  if (request.body_case() != R::kHello && !hello_) {
    throw RequestError(Error::CODE_BAD_STATE, "lbm_server: the first request must be Hello");
  }
  switch (request.body_case()) {
    case R::kHello: {
      const auto& h = request.hello();
      if (h.protocol_version() != protocol::kProtocolVersion) {
        throw RequestError(Error::CODE_VERSION_MISMATCH,
                           "lbm_server speaks protocol version " + std::to_string(protocol::kProtocolVersion) +
                               ", the client " + std::to_string(h.protocol_version()));
      }
      hello_ = true;
      auto* out = reply.mutable_hello();
      out->set_protocol_version(protocol::kProtocolVersion);
      out->set_role(v1::ROLE_LBM_SERVER);
      out->set_software_version("bdl lbm_server");
      return true;
    }
    case R::kConfigureLbm: configure(request.configure_lbm(), reply); return true;
    case R::kRegisterShapes: {
      auto& s = need_solver();
      for (const auto& shape : request.register_shapes().shapes()) {
        Shape sh;
        if (shape.has_circle()) {
          sh.radius_m = shape.circle().radius_m();
        } else if (shape.has_polygon()) {
          const auto& poly = shape.polygon();
          if (poly.x_size() != poly.y_size()) {
            throw RequestError(Error::CODE_INVALID_ARGUMENT, "lbm_server: shape " + std::to_string(shape.id()) +
                                                                 " has x and y arrays of different length");
          }
          for (int k = 0; k < poly.x_size(); ++k) sh.vertices.push_back({poly.x(k), poly.y(k)});
        } else {
          throw RequestError(Error::CODE_INVALID_ARGUMENT,
                             "lbm_server: shape " + std::to_string(shape.id()) + " has no geometry");
        }
        try {
          s.register_shape(shape.id(), sh);
        } catch (const std::invalid_argument& e) {
          throw RequestError(Error::CODE_INVALID_ARGUMENT, e.what());
        }
      }
      reply.mutable_ack();
      return true;
    }
    case R::kStep: step(request.step(), reply); return true;
    case R::kAdvance: advance(request.advance(), reply); return true;
    case R::kSetPressure: {
      try {
        need_solver().set_pressure(request.set_pressure().region(), request.set_pressure().pressure_pa());
      } catch (const std::invalid_argument& e) {
        throw RequestError(Error::CODE_INVALID_ARGUMENT, e.what());
      }
      reply.mutable_ack();
      return true;
    }
    case R::kField: field(reply); return true;
    case R::kSaveState: save_state(request.save_state().path(), reply); return true;
    case R::kLoadState: load_state(request.load_state().path(), reply); return true;
    case R::kShutdown:
      reply.mutable_ack();
      spdlog::info("shutdown requested");
      return false;
    case R::BODY_NOT_SET:
      throw RequestError(Error::CODE_MALFORMED, "lbm_server: empty request");
    default:
      break;  // requests for other roles (the DEM side)
  }
  throw RequestError(Error::CODE_INVALID_ARGUMENT,
                     "lbm_server does not serve request field " + std::to_string(request.body_case()) +
                         " (is this the DEM endpoint?)");
}

void Service::configure(const v1::LbmConfig& config, v1::Reply& reply) {
  SolverParams p;
  std::unique_ptr<Solver> s;
  try {
    p = params_from_config(config);
    s = std::make_unique<Solver>(p);
  } catch (const std::invalid_argument& e) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, e.what());
  }
  const Units& u = s->units();
  const double ma = config.expected_velocity_m_s() / u.cs();
  const double re = config.expected_velocity_m_s() * config.characteristic_length_m() / p.viscosity_m2_s;
  spdlog::info("configure: {} x {} cells, h = {:.4g} m, dt_lb = {:.4g} s, c = {:.4g} m/s, tau = {}, {}",
               s->nx(), s->ny(), u.h_m, u.dt_s, u.c(), p.tau,
               p.collision == Collision::trt ? "TRT (Lambda = 3/16)" : "BGK");
  spdlog::info("configure: expected velocity {:.4g} m/s: Ma = {:.4g}, Re = {:.4g} (length {:.4g} m)",
               config.expected_velocity_m_s(), ma, re, config.characteristic_length_m());
  if (ma > 0.1) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT,
                       "lbm_server: expected Mach number " + std::to_string(ma) +
                           " exceeds 0.1 (refine the time step: lower tau or h, or slow the flow)");
  }
  solver_ = std::move(s);
  configured_ = fingerprint(config);
  auto* out = reply.mutable_configured();
  out->set_nx(static_cast<std::uint32_t>(solver_->nx()));
  out->set_ny(static_cast<std::uint32_t>(solver_->ny()));
  out->set_dt_s(u.dt_s);
  out->set_lattice_speed_m_s(u.c());
  out->set_expected_mach(ma);
  out->set_reynolds(re);
}

namespace {
constexpr const char* kStateTag = "bdl lbm_server state";
constexpr std::uint32_t kStateFormat = 1;
}  // namespace

// The configuration a checkpoint must be read back into: the threads do not
// change a result, so a resumed run may use others.
std::string Service::fingerprint(const v1::LbmConfig& config) {
  v1::LbmConfig c = config;
  c.clear_threads();
  return c.SerializeAsString();
}

void Service::save_state(const std::string& path, v1::Reply& reply) {
  const Solver& s = need_solver();
  if (path.empty()) throw RequestError(Error::CODE_INVALID_ARGUMENT, "lbm_server: SaveState.path is empty");
  try {
    archive::Writer out(path, kStateTag, kStateFormat);
    out(configured_);
    s.save(out);
    out.commit();
  } catch (const archive::Error& e) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, std::string("lbm_server: ") + e.what());
  }
  spdlog::info("state of step {} written to {}", s.step_count(), path);
  reply.mutable_ack();
}

void Service::load_state(const std::string& path, v1::Reply& reply) {
  Solver& s = need_solver();
  try {
    archive::Reader in(path, kStateTag, kStateFormat);
    std::string written_for;
    in(written_for);
    if (written_for != configured_)
      throw archive::Error(path + " was written by a lattice configured otherwise (LbmConfig differs)");
    s.load(in);
  } catch (const archive::Error& e) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, std::string("lbm_server: ") + e.what());
  }
  spdlog::info("state of step {} read from {}", s.step_count(), path);
  reply.mutable_ack();
}

void Service::step(const v1::ParticleBatch& b, v1::Reply& reply) {
  auto& s = need_solver();
  const auto t0 = std::chrono::steady_clock::now();
  const int n = b.id_size();
  if (b.shape_size() != n || b.x_size() != n || b.y_size() != n || b.angle_size() != n ||
      b.vx_size() != n || b.vy_size() != n || b.omega_size() != n) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, "lbm_server: particle arrays of different length");
  }
  auto* f = reply.mutable_forces();
  f->mutable_id()->CopyFrom(b.id());
  f->mutable_fx()->Resize(n, 0.0);
  f->mutable_fy()->Resize(n, 0.0);
  f->mutable_torque()->Resize(n, 0.0);
  const auto span_u = [n](const google::protobuf::RepeatedField<std::uint32_t>& r) {
    return std::span<const std::uint32_t>(r.data(), static_cast<std::size_t>(n));
  };
  const auto span_d = [n](const google::protobuf::RepeatedField<double>& r) {
    return std::span<const double>(r.data(), static_cast<std::size_t>(n));
  };
  ParticleView pv{span_u(b.id()), span_u(b.shape()), span_d(b.x()),  span_d(b.y()),
                  span_d(b.angle()), span_d(b.vx()), span_d(b.vy()), span_d(b.omega())};
  const auto un = static_cast<std::size_t>(n);
  ForceView fv{std::span<double>(f->mutable_fx()->mutable_data(), un),
               std::span<double>(f->mutable_fy()->mutable_data(), un),
               std::span<double>(f->mutable_torque()->mutable_data(), un)};
  try {
    s.step(pv, fv);
  } catch (const std::invalid_argument& e) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, e.what());
  }
  f->set_max_mach(s.max_mach());
  f->set_fluid_mass_kg(s.swept_fluid_mass_kg());
  f->set_step(s.step_count());
  f->set_compute_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void Service::advance(const v1::Advance& a, v1::Reply& reply) {
  auto& s = need_solver();
  // The change is measured over the last two steps: D2Q9 carries a staggered
  // mode that flips sign every step (seeded by open-edge pressure lines); it
  // is harmless to the flow but would mask convergence over a single step.
  const std::uint32_t n = a.steps();
  for (std::uint32_t k = 0; k + 2 < n; ++k) s.step();
  double change = 0;
  if (n >= 2) {
    s.velocity_lattice(ux_then_, uy_then_);
    s.step();
    s.step();
    change = s.relative_change_since(ux_then_, uy_then_, 2);
  } else if (n == 1) {
    s.step();
    change = s.relative_change();
  }
  auto* st = reply.mutable_status();
  st->set_step(s.step_count());
  st->set_time_s(s.units().time_to_si(static_cast<double>(s.step_count())));
  st->set_max_mach(s.max_mach());
  st->set_fluid_mass_kg(s.fluid_mass_kg());
  st->set_relative_change(change);
}

void Service::field(v1::Reply& reply) {
  auto& s = need_solver();
  const Fields fl = s.fields();
  auto* out = reply.mutable_field();
  out->set_nx(static_cast<std::uint32_t>(s.nx()));
  out->set_ny(static_cast<std::uint32_t>(s.ny()));
  out->set_spacing_m(s.units().h_m);
  // Cell (i, j) is centred at origin + (i + 1/2, j + 1/2) h (bdl.proto).
  out->mutable_origin_m()->set_x(s.params().domain.x_min);
  out->mutable_origin_m()->set_y(s.params().domain.y_min);
  out->set_step(s.step_count());
  out->set_time_s(s.units().time_to_si(static_cast<double>(s.step_count())));
  out->mutable_density_kg_m3()->Assign(fl.density_kg_m3.begin(), fl.density_kg_m3.end());
  out->mutable_pressure_pa()->Assign(fl.pressure_pa.begin(), fl.pressure_pa.end());
  out->mutable_ux_m_s()->Assign(fl.ux_m_s.begin(), fl.ux_m_s.end());
  out->mutable_uy_m_s()->Assign(fl.uy_m_s.begin(), fl.uy_m_s.end());
  out->mutable_solid_fraction()->Assign(fl.solid_fraction.begin(), fl.solid_fraction.end());
}

}  // namespace bdl::lbm
