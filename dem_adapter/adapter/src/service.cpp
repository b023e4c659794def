#include "bdl/dem_adapter/service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "bdl/dem_adapter/native_backend.hpp"
#include "bdl/protocol/transport.hpp"

namespace bdl::dem_adapter {

using protocol::RequestError;
using v1::Error;

namespace {

// A ring whose diagonals reach 5 % farther (or less far) than its axes is
// visibly square: a TWHC specimen is a cylinder. The study's ring compacted
// at the material's local damping of 0.1 measured 1.155.
constexpr double kOutlineFourfoldWarn = 0.05;

[[noreturn]] void invalid(const std::string& what) { throw RequestError(Error::CODE_INVALID_ARGUMENT, what); }

// Runs a backend call, mapping its exceptions to protocol errors.
template <class F>
auto guarded(F&& f) {
  try {
    return f();
  } catch (const RequestError&) {
    throw;
  } catch (const BadState& e) {
    throw RequestError(Error::CODE_BAD_STATE, e.what());
  } catch (const std::invalid_argument& e) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, e.what());
  } catch (const std::out_of_range& e) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, e.what());
  } catch (const archive::Error& e) {
    throw RequestError(Error::CODE_INVALID_ARGUMENT, std::string("dem_adapter: ") + e.what());
  }
}

constexpr const char* kStateTag = "bdl dem_adapter state";
constexpr std::uint32_t kStateFormat = 1;

// The configuration a checkpoint must be read back into: the threads do not
// change a result, and the LIGGGHTS log may go elsewhere.
std::string fingerprint(const v1::DemConfig& config) {
  v1::DemConfig c = config;
  c.clear_threads();
  c.mutable_liggghts()->clear_log_path();
  return c.SerializeAsString();
}

const char* shape_name(const ParticleSpec& p) {
  switch (p.kind) {
    case ShapeKind::polygon: return "regular polygon";
    case ShapeKind::vertices: return "vertex list";
    case ShapeKind::circle: return "circle";
  }
  return "?";
}

}  // namespace

Config config_from_wire(const v1::DemConfig& c) {
  Config out;
  if (!c.has_material()) invalid("dem_adapter: DemConfig.material is missing");
  if (!c.has_particles()) invalid("dem_adapter: DemConfig.particles is missing");
  out.depth = c.depth_m();
  const auto& m = c.material();
  out.density = m.density_kg_m3();
  out.normal_stiffness = m.normal_stiffness_n_m();
  out.shear_stiffness = m.shear_stiffness_n_m();
  out.friction = m.friction();
  out.local_damping = m.local_damping();
  out.time_step_safety = c.time_step_safety() > 0 ? c.time_step_safety() : 0.2;
  if (c.has_bond()) {
    out.bond = BondSpec{c.bond().tensile_strength_n(), c.bond().shear_strength_n(), BondModel::contact};
    switch (c.bond().model()) {
      case v1::BOND_MODEL_CONTACT:
        break;
      case v1::BOND_MODEL_BEAM:
        out.bond->model = BondModel::beam;
        break;
      default:
        throw std::invalid_argument("dem_adapter: unknown bond model " + std::to_string(c.bond().model()));
    }
    switch (c.bond().shear_law()) {
      case v1::BOND_SHEAR_LAW_CONSTANT:
        break;
      case v1::BOND_SHEAR_LAW_MOHR_COULOMB:
        out.bond->shear_law = BondShearLaw::mohr_coulomb;
        break;
      default:
        throw std::invalid_argument("dem_adapter: unknown bond shear law " + std::to_string(c.bond().shear_law()));
    }
  }
  const auto& p = c.particles();
  switch (p.shape_case()) {
    case v1::DemParticles::kPolygonSides:
      out.particles.kind = ShapeKind::polygon;
      out.particles.sides = static_cast<int>(p.polygon_sides());
      break;
    case v1::DemParticles::kVertices: {
      out.particles.kind = ShapeKind::vertices;
      const auto& v = p.vertices();
      if (v.x_size() != v.y_size()) invalid("dem_adapter: particle vertices have x and y arrays of different length");
      for (int k = 0; k < v.x_size(); ++k) out.particles.vertices.push_back({v.x(k), v.y(k)});
      break;
    }
    case v1::DemParticles::kCircle: out.particles.kind = ShapeKind::circle; break;
    case v1::DemParticles::SHAPE_NOT_SET: invalid("dem_adapter: DemParticles has no shape");
  }
  out.particles.diameter_min = p.diameter_min_m();
  out.particles.diameter_max = p.diameter_max_m();
  out.particles.count = p.count();
  out.seed = c.seed();
  out.threads = c.threads() > 0 ? static_cast<int>(c.threads()) : 1;
  if (c.has_gravity_m_s2()) out.gravity = {c.gravity_m_s2().x(), c.gravity_m_s2().y()};
  if (!std::isfinite(out.gravity.x) || !std::isfinite(out.gravity.y)) invalid("dem_adapter: gravity must be finite");
  out.fluid_density = c.fluid_density_kg_m3();
  if (!(out.fluid_density >= 0) || !std::isfinite(out.fluid_density))
    invalid("dem_adapter: fluid density must be >= 0");
  if (c.has_liggghts()) {
    out.script = c.liggghts().script();
    out.script_name = c.liggghts().script_name();
    out.log_path = c.liggghts().log_path();
  }
  return out;
}

PrepareSpec prepare_from_wire(const v1::DemPrepare& q) {
  PrepareSpec s;
  switch (q.specimen_case()) {
    case v1::DemPrepare::kRing:
      s.kind = SpecimenKind::ring;
      s.outer_radius = q.ring().outer_radius_m();
      s.cavity_diameter = q.ring().cavity_diameter_m();
      s.balanced_load = q.ring().balanced_load();
      s.drill_loose = q.ring().drill_loose();
      break;
    case v1::DemPrepare::kRectangle:
      s.kind = SpecimenKind::rectangle;
      s.width = q.rectangle().width_m();
      s.height = q.rectangle().height_m();
      break;
    case v1::DemPrepare::kLayout: {
      s.kind = SpecimenKind::layout;
      const auto& l = q.layout();
      s.layout.x.assign(l.x().begin(), l.x().end());
      s.layout.y.assign(l.y().begin(), l.y().end());
      s.layout.angle.assign(l.angle().begin(), l.angle().end());
      s.layout.diameter.assign(l.diameter_m().begin(), l.diameter_m().end());
      s.layout.has_container = l.has_container();
      if (l.has_container()) {
        s.layout.x_min = l.container().x_min();
        s.layout.y_min = l.container().y_min();
        s.layout.x_max = l.container().x_max();
        s.layout.y_max = l.container().y_max();
      }
      s.layout.fixed = l.fixed();
      s.bond = q.bond();
      s.drill = q.drill();
      return s;  // no compaction
    }
    case v1::DemPrepare::SPECIMEN_NOT_SET:
      invalid("dem_adapter: DemPrepare has no specimen (ring, rectangle or layout)");
  }
  if (!q.has_compaction()) invalid("dem_adapter: DemPrepare.compaction is missing");
  s.compaction_stress = q.compaction().stress_pa();
  s.compaction_friction = q.compaction().friction();
  if (q.compaction().has_local_damping()) {
    const double d = q.compaction().local_damping();
    if (!(d >= 0 && d <= 1)) invalid("dem_adapter: compaction local damping must be in [0, 1]");
    s.compaction_local_damping = d;
  }
  s.target_void_ratio = q.compaction().target_void_ratio();
  s.max_cycles = q.compaction().max_cycles() > 0 ? q.compaction().max_cycles() : 2000000;
  s.bond = q.bond();
  s.drill = q.drill();
  return s;
}

Load load_from_wire(const v1::DemLoad& l) {
  Load out;
  switch (l.kind()) {
    case v1::DemLoad::KIND_NONE: out.kind = LoadKind::none; break;
    case v1::DemLoad::KIND_RING_STRESS: out.kind = LoadKind::ring_stress; break;
    case v1::DemLoad::KIND_WALLS: out.kind = LoadKind::walls; break;
    default: invalid("dem_adapter: unknown load kind " + std::to_string(l.kind()));
  }
  out.stress = l.stress_pa();
  out.boundary_speed_limit = l.boundary_speed_limit_m_s();
  for (const auto& w : l.walls()) {
    WallLoad wl;
    switch (w.mode()) {
      case v1::DemWall::MODE_FIXED: wl.mode = WallMode::fixed; break;
      case v1::DemWall::MODE_VELOCITY: wl.mode = WallMode::velocity; break;
      case v1::DemWall::MODE_SERVO: wl.mode = WallMode::servo; break;
      default: invalid("dem_adapter: unknown wall mode " + std::to_string(w.mode()));
    }
    wl.velocity = w.velocity_m_s();
    wl.target_stress = w.target_stress_pa();
    if (w.has_friction()) {
      if (!(w.friction() >= 0)) invalid("dem_adapter: wall friction must be >= 0");
      wl.friction = w.friction();
    }
    out.walls.push_back(wl);
  }
  return out;
}

struct Service::Coupling {
  protocol::Context context;
  std::unique_ptr<protocol::Client> client;
  std::string lbm_version;
  std::uint32_t n_sub = 1;
  double dt_lb = 0, dt_dem = 0;
  v1::Request request;  // its step body is refilled in place every exchange
  // Totals since DemCouple.
  std::uint64_t exchanges = 0, lbm_step = 0;
  double max_mach = 0, fluid_mass = 0;
  double lbm_wall = 0, dem_wall = 0, messaging_wall = 0;
};

Service::Service(std::unique_ptr<Backend> backend, std::function<bool()> stopped)
    : backend_(std::move(backend)), stopped_(std::move(stopped)) {
  if (!backend_) throw std::invalid_argument("dem_adapter: no backend");
}
Service::~Service() = default;

bool Service::handle(const v1::Request& request, v1::Reply& reply) {
  using R = v1::Request;
  if (request.body_case() != R::kHello && !hello_) {
    throw RequestError(Error::CODE_BAD_STATE, "dem_adapter: the first request must be Hello");
  }
  switch (request.body_case()) {
    case R::kHello: {
      const auto& h = request.hello();
      if (h.protocol_version() != protocol::kProtocolVersion) {
        throw RequestError(Error::CODE_VERSION_MISMATCH,
                           "dem_adapter speaks protocol version " + std::to_string(protocol::kProtocolVersion) +
                               ", the client " + std::to_string(h.protocol_version()));
      }
      hello_ = true;
      auto* out = reply.mutable_hello();
      out->set_protocol_version(protocol::kProtocolVersion);
      out->set_role(v1::ROLE_DEM_ADAPTER);
      out->set_software_version(std::string("bdl dem_adapter (") + backend_->name() + ")");
      return true;
    }
    case R::kConfigureDem: configure(request.configure_dem(), reply); return true;
    case R::kPrepareDem: prepare(request.prepare_dem(), reply); return true;
    case R::kRunDem: run(request.run_dem(), reply); return true;
    case R::kDemState: state(request.dem_state().outlines(), reply); return true;
    case R::kRemoveGrains: remove(request.remove_grains(), reply); return true;
    case R::kCoupleDem: couple(request.couple_dem(), reply); return true;
    case R::kSaveState: save_state(request.save_state().path(), reply); return true;
    case R::kLoadState: load_state(request.load_state().path(), reply); return true;
    case R::kShutdown:
      reply.mutable_ack();
      spdlog::info("shutdown requested");
      return false;
    case R::kConfigureLbm:
    case R::kRegisterShapes:
    case R::kStep:
    case R::kAdvance:
    case R::kSetPressure:
    case R::kField:
      throw RequestError(Error::CODE_INVALID_ARGUMENT,
                         "dem_adapter: this is the DEM process; fluid requests go to the lbm_server");
    case R::BODY_NOT_SET: break;
  }
  throw RequestError(Error::CODE_MALFORMED, "dem_adapter: empty request");
}

void Service::configure(const v1::DemConfig& wire, v1::Reply& reply) {
  const Config c = config_from_wire(wire);
  const Configured r = guarded([&] { return backend_->configure(c); });
  configured_ = fingerprint(wire);
  spdlog::info("configure ({} backend): {} grains, {}{}, diameters {:.4g}-{:.4g} m, depth {:.4g} m, seed {}, {} thread(s)",
               backend_->name(), r.grains, shape_name(c.particles),
               c.particles.kind == ShapeKind::polygon ? " of " + std::to_string(c.particles.sides) + " sides" : std::string{},
               c.particles.diameter_min, c.particles.diameter_max, c.depth, c.seed, c.threads);
  spdlog::info("configure: density {:.4g} kg/m3, k_n {:.4g} N/m, k_s {:.4g} N/m, friction {:.3g}, local damping {:.3g}, "
               "bond {}",
               c.density, c.normal_stiffness, c.shear_stiffness, c.friction, c.local_damping,
               c.bond ? fmt::format("tensile {:.4g} N, shear {:.4g} N{}, model {}", c.bond->tensile_strength,
                                    c.bond->shear_strength,
                                    c.bond->shear_law == BondShearLaw::mohr_coulomb ? " + friction * F_n" : "",
                                    c.bond->model == BondModel::beam ? "beam" : "contact")
                      : std::string("none"));
  spdlog::info("configure: m_min = {:.4g} kg, dt_dem0 = {:.3g} * sqrt(m_min / k) = {:.4g} s, solid area {:.4g} m2",
               r.mass_min, c.time_step_safety, r.dt_dem0, r.solid_area);
  auto* out = reply.mutable_dem_configured();
  out->set_grains(static_cast<std::uint32_t>(r.grains));
  out->set_dt_dem0_s(r.dt_dem0);
  out->set_mass_min_kg(r.mass_min);
  out->set_solid_area_m2(r.solid_area);
}

void Service::prepare(const v1::DemPrepare& wire, v1::Reply& reply) {
  const PrepareSpec s = prepare_from_wire(wire);
  if (s.kind != SpecimenKind::layout)
    spdlog::info("prepare: {} specimen, compaction at {:.4g} Pa, friction {:.3g}, target void ratio {:.3g}",
                 s.kind == SpecimenKind::ring ? "ring" : "rectangle", s.compaction_stress, s.compaction_friction,
                 s.target_void_ratio);
  const Prepared r = guarded([&] { return backend_->prepare(s); });
  dt_dem0_ = r.dt_dem0;
  coupling_.reset();  // the shapes registered with an lbm_server are the old specimen's
  if (s.kind == SpecimenKind::layout) {
    spdlog::info("prepare: {} grains at given places{}{}, dt_dem0 {:.4g} s", r.grains,
                 s.layout.fixed ? ", fixed" : "", s.layout.has_container ? ", in a walled box" : "", r.dt_dem0);
  } else if (s.kind == SpecimenKind::ring) {
    spdlog::info("prepare: void ratio {:.4f} after {} cycles ({}), radius {:.4g} m, {} bonds, {} grains drilled, "
                 "{} grains left, {:.2f} s",
                 r.void_ratio, r.cycles, r.settled ? "settled" : "not settled", r.radius, r.bonds, r.drilled, r.grains,
                 r.wall_time);
    spdlog::info("prepare: outer reach per 10-degree sector {:.4g}-{:.4g} m, diagonals over axes {:.3f}",
                 r.outline_reach_min, r.outline_reach_max, r.outline_fourfold);
    if (std::abs(r.outline_fourfold - 1) > kOutlineFourfoldWarn)
      spdlog::warn("prepare: the ring is not round: its diagonals reach {:.3f} times as far as its axes "
                   "(local damping while compacting presses a ring towards a square; dem_adapter/README.md)",
                   r.outline_fourfold);
    if (s.outer_radius > 0 && std::abs(r.radius - s.outer_radius) > 0.25 * s.outer_radius)
      spdlog::warn("prepare: reached radius {:.4g} m is far from the requested outer radius {:.4g} m "
                   "(the grain count sets the size)",
                   r.radius, s.outer_radius);
  } else {
    spdlog::info("prepare: void ratio {:.4f} after {} cycles ({}), {:.4g} x {:.4g} m, {} bonds, {:.2f} s",
                 r.void_ratio, r.cycles, r.settled ? "settled" : "not settled", r.width, r.height, r.bonds,
                 r.wall_time);
  }
  if (!r.within_tolerance && s.kind != SpecimenKind::layout)
    spdlog::warn("prepare: void ratio {:.4f} is not within 0.02 of the target {:.4f}", r.void_ratio,
                 s.target_void_ratio);
  auto* out = reply.mutable_dem_prepared();
  out->set_grains(static_cast<std::uint32_t>(r.grains));
  out->set_void_ratio(r.void_ratio);
  out->set_radius_m(r.radius);
  out->set_outline_reach_min_m(r.outline_reach_min);
  out->set_outline_reach_max_m(r.outline_reach_max);
  out->set_outline_fourfold(r.outline_fourfold);
  out->set_width_m(r.width);
  out->set_height_m(r.height);
  out->set_cycles(r.cycles);
  out->set_wall_time_s(r.wall_time);
  out->set_settled(r.settled);
  out->set_within_tolerance(r.within_tolerance);
  out->set_bonds(static_cast<std::uint32_t>(r.bonds));
  out->set_drilled(static_cast<std::uint32_t>(r.drilled));
  out->set_dt_dem0_s(r.dt_dem0);
  out->set_bonds_intact(static_cast<std::uint32_t>(r.bonds_intact));
  out->set_drilled_loose(static_cast<std::uint32_t>(r.drilled_loose));
}

void Service::save_state(const std::string& path, v1::Reply& reply) {
  if (dt_dem0_ <= 0) throw RequestError(Error::CODE_BAD_STATE, "dem_adapter: no specimen yet (send DemPrepare first)");
  if (path.empty()) invalid("dem_adapter: SaveState.path is empty");
  guarded([&] {
    archive::Writer out(path, kStateTag, kStateFormat);
    out(configured_);
    backend_->save(out);
    out.commit();
    return 0;
  });
  spdlog::info("state written to {}", path);
  reply.mutable_ack();
}

void Service::load_state(const std::string& path, v1::Reply& reply) {
  if (configured_.empty()) throw RequestError(Error::CODE_BAD_STATE, "dem_adapter: not configured yet (send DemConfig first)");
  const Prepared r = guarded([&] {
    archive::Reader in(path, kStateTag, kStateFormat);
    std::string written_for;
    in(written_for);
    if (written_for != configured_)
      throw archive::Error(path + " was written by a DEM configured otherwise (DemConfig differs)");
    return backend_->load(in);
  });
  dt_dem0_ = r.dt_dem0;
  coupling_.reset();  // DemCouple registers the grains read back
  spdlog::info("state read from {}: {} grains at cycle {}, {} bonds intact", path, r.grains, r.cycles, r.bonds_intact);
  auto* out = reply.mutable_dem_prepared();
  out->set_grains(static_cast<std::uint32_t>(r.grains));
  out->set_dt_dem0_s(r.dt_dem0);
  out->set_cycles(r.cycles);
  out->set_bonds_intact(static_cast<std::uint32_t>(r.bonds_intact));
}

void Service::run(const v1::DemRun& wire, v1::Reply& reply) {
  const Load load = wire.has_load() ? load_from_wire(wire.load()) : Load{};
  if (wire.time_step_s() < 0 || !std::isfinite(wire.time_step_s()))
    invalid("dem_adapter: DemRun.time_step_s must be >= 0 (0 = dt_dem0)");
  const auto t0 = std::chrono::steady_clock::now();
  if (wire.coupled()) {
    if (!coupling_) throw RequestError(Error::CODE_BAD_STATE, "dem_adapter: a coupled run needs DemCouple first");
    const std::uint64_t n = coupling_->n_sub;
    const std::uint64_t exchanges = (wire.cycles() + n - 1) / n;
    const double limit = wire.stop_above_mach();
    if (!(limit >= 0) || !std::isfinite(limit)) invalid("dem_adapter: DemRun.stop_above_mach must be >= 0 (0 = never)");
    coupling_->max_mach = 0;  // the largest of this run's exchanges
    for (std::uint64_t e = 0; e < exchanges; ++e) {
      if (stopped_ && stopped_())
        throw RequestError(Error::CODE_BAD_STATE, "dem_adapter: stopped by a signal after " + std::to_string(e) +
                                                      " of " + std::to_string(exchanges) + " exchanges");
      exchange(load, wire.frozen());
      if (limit > 0 && coupling_->max_mach > limit) break;
    }
  } else {
    guarded([&] {
      backend_->run(wire.cycles(), load, wire.time_step_s());
      return 0;
    });
  }
  const Status st = guarded([&] { return backend_->status(); });
  spdlog::debug("run: {} cycles in {:.3f} s, cycle {}, mean stress {:.4g} Pa, {} bonds broken",
                wire.cycles(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), st.cycle,
                st.mean_stress, st.events.size());
  auto* out = reply.mutable_dem_status();
  out->Clear();  // the reply is reused: keep the arrays' capacity, drop their contents
  out->set_cycle(st.cycle);
  out->set_time_s(st.time);
  out->set_kinetic_energy_j(st.kinetic_energy);
  out->set_sxx_pa(st.sxx);
  out->set_syy_pa(st.syy);
  out->set_sxy_pa(st.sxy);
  out->set_mean_stress_pa(st.mean_stress);
  out->set_bonds_intact(static_cast<std::uint32_t>(st.bonds_intact));
  out->set_bonds_broken_tensile(static_cast<std::uint32_t>(st.bonds_broken_tensile));
  out->set_bonds_broken_shear(static_cast<std::uint32_t>(st.bonds_broken_shear));
  out->set_r_tensile_m(st.r_tensile);
  out->set_r_shear_m(st.r_shear);
  out->set_grains(static_cast<std::uint32_t>(st.grains));
  for (const auto& e : st.events) {
    out->add_event_cycle(e.cycle);
    out->add_event_grain(e.grain);
    out->add_event_x(e.x);
    out->add_event_y(e.y);
    out->add_event_type(e.type == BreakType::tensile ? v1::BOND_BREAK_TENSILE : v1::BOND_BREAK_SHEAR);
  }
  out->set_area_m2(st.area);
  out->set_time_step_s(st.time_step);
  out->set_boundary_unloaded(st.boundary_unloaded);
  if (coupling_) {
    const Coupling& c = *coupling_;
    out->set_exchanges(c.exchanges);
    out->set_max_mach(c.max_mach);
    out->set_fluid_mass_kg(c.fluid_mass);
    out->set_lbm_step(c.lbm_step);
    out->set_lbm_wall_s(c.lbm_wall);
    out->set_dem_wall_s(c.dem_wall);
    out->set_messaging_wall_s(c.messaging_wall);
  }
}

void Service::couple(const v1::DemCouple& wire, v1::Reply& reply) {
  if (dt_dem0_ <= 0) throw RequestError(Error::CODE_BAD_STATE, "dem_adapter: no specimen yet (send DemPrepare first)");
  if (wire.lbm_endpoint().empty()) invalid("dem_adapter: DemCouple.lbm_endpoint is empty");
  if (!(wire.lbm_time_step_s() > 0) || !std::isfinite(wire.lbm_time_step_s()))
    invalid("dem_adapter: DemCouple.lbm_time_step_s must be > 0");
  coupling_.reset();
  auto c = std::make_unique<Coupling>();
  protocol::ClientOptions co;
  co.peer_name = "lbm_server";
  co.timeout = std::chrono::milliseconds(wire.timeout_ms() > 0 ? wire.timeout_ms() : 30000);
  co.interrupted = stopped_;
  // Eqs. 16-17 of the study: whole DEM steps per LBM step, no larger than dt_dem0.
  c->dt_lb = wire.lbm_time_step_s();
  const double ratio = c->dt_lb / dt_dem0_;
  if (ratio > 1e7) invalid("dem_adapter: dt_lb / dt_dem0 = " + std::to_string(ratio) + " sub-steps is not sensible");
  c->n_sub = static_cast<std::uint32_t>(std::max(1.0, std::ceil(ratio * (1 - 1e-12))));
  c->dt_dem = c->dt_lb / c->n_sub;
  std::vector<GrainShape> shapes;
  guarded([&] {
    backend_->shapes(shapes);
    return 0;
  });
  try {
    c->client = std::make_unique<protocol::Client>(c->context, wire.lbm_endpoint(), co);
    c->lbm_version = c->client->handshake(v1::ROLE_DEM_ADAPTER, v1::ROLE_LBM_SERVER).software_version();
    v1::Request req;
    auto* reg = req.mutable_register_shapes();
    for (const auto& g : shapes) {
      auto* sh = reg->add_shapes();
      sh->set_id(g.id);
      if (g.radius > 0) {
        sh->mutable_circle()->set_radius_m(g.radius);
      } else {
        auto* poly = sh->mutable_polygon();
        for (const auto& v : g.vertices) {
          poly->add_x(v.x);
          poly->add_y(v.y);
        }
      }
    }
    v1::Reply rep;
    c->client->call(req, rep);
  } catch (const protocol::TransportError& e) {
    // The orchestrator gets the reason in one line, with the peer named.
    throw RequestError(Error::CODE_BAD_STATE, std::string("dem_adapter: coupling to ") + wire.lbm_endpoint() +
                                                  " failed: " + e.what());
  }
  spdlog::info("coupled to lbm_server at {} ({}): {} shapes, dt_lb {:.4g} s, dt_dem0 {:.4g} s, n_sub = {}, "
               "dt_dem {:.4g} s",
               wire.lbm_endpoint(), c->lbm_version, shapes.size(), c->dt_lb, dt_dem0_, c->n_sub, c->dt_dem);
  auto* out = reply.mutable_dem_coupled();
  out->set_sub_steps(c->n_sub);
  out->set_dt_dem_s(c->dt_dem);
  out->set_shapes(static_cast<std::uint32_t>(shapes.size()));
  out->set_lbm_software_version(c->lbm_version);
  coupling_ = std::move(c);
}

void Service::exchange(const Load& load, bool frozen) {
  Coupling& c = *coupling_;
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  guarded([&] {
    backend_->state(state_);
    return 0;
  });
  auto* b = c.request.mutable_step();
  b->mutable_id()->Assign(state_.id.begin(), state_.id.end());
  b->mutable_shape()->Assign(state_.id.begin(), state_.id.end());  // each grain is registered under its id
  b->mutable_x()->Assign(state_.x.begin(), state_.x.end());
  b->mutable_y()->Assign(state_.y.begin(), state_.y.end());
  b->mutable_angle()->Assign(state_.angle.begin(), state_.angle.end());
  b->mutable_vx()->Assign(state_.vx.begin(), state_.vx.end());
  b->mutable_vy()->Assign(state_.vy.begin(), state_.vy.end());
  b->mutable_omega()->Assign(state_.omega.begin(), state_.omega.end());
  if (frozen) {
    std::fill(b->mutable_vx()->begin(), b->mutable_vx()->end(), 0.0);
    std::fill(b->mutable_vy()->begin(), b->mutable_vy()->end(), 0.0);
    std::fill(b->mutable_omega()->begin(), b->mutable_omega()->end(), 0.0);
  }
  const v1::Reply* rep = nullptr;
  try {
    rep = &c.client->exchange(c.request);
  } catch (const protocol::TransportError& e) {
    throw RequestError(Error::CODE_BAD_STATE, std::string("dem_adapter: exchange ") + std::to_string(c.exchanges + 1) +
                                                  " failed: " + e.what());
  }
  if (!rep->has_forces()) throw RequestError(Error::CODE_INTERNAL, "dem_adapter: lbm_server answered a step with something else");
  const auto& f = rep->forces();
  const auto n = static_cast<int>(state_.id.size());
  if (f.id_size() != n || f.fx_size() != n || f.fy_size() != n || f.torque_size() != n)
    throw RequestError(Error::CODE_INTERNAL, "dem_adapter: lbm_server returned forces for " +
                                                 std::to_string(f.fx_size()) + " of " + std::to_string(n) + " grains");
  for (int k = 0; k < n; ++k) {
    if (f.id(k) != state_.id[static_cast<std::size_t>(k)])
      throw RequestError(Error::CODE_INTERNAL, "dem_adapter: lbm_server returned the forces out of order (entry " +
                                                   std::to_string(k) + " is grain " + std::to_string(f.id(k)) +
                                                   ", expected " + std::to_string(state_.id[static_cast<std::size_t>(k)]) + ")");
  }
  const auto un = static_cast<std::size_t>(n);
  guarded([&] {
    backend_->set_hydro({f.fx().data(), un}, {f.fy().data(), un}, {f.torque().data(), un});
    return 0;
  });
  c.max_mach = std::max(c.max_mach, f.max_mach());
  c.fluid_mass = f.fluid_mass_kg();
  c.lbm_step = f.step();
  const double compute = f.compute_s();
  const auto t1 = clock::now();
  if (!frozen) {
    guarded([&] {
      backend_->run(c.n_sub, load, c.dt_dem);
      return 0;
    });
  }
  const auto t2 = clock::now();
  ++c.exchanges;
  c.lbm_wall += compute;
  c.messaging_wall += std::chrono::duration<double>(t1 - t0).count() - compute;
  c.dem_wall += std::chrono::duration<double>(t2 - t1).count();
}

void Service::state(bool outlines, v1::Reply& reply) {
  guarded([&] {
    backend_->state(state_);
    return 0;
  });
  auto* out = reply.mutable_dem_state();
  out->set_cycle(state_.cycle);
  out->set_time_s(state_.time);
  out->mutable_id()->Assign(state_.id.begin(), state_.id.end());
  out->mutable_x()->Assign(state_.x.begin(), state_.x.end());
  out->mutable_y()->Assign(state_.y.begin(), state_.y.end());
  out->mutable_angle()->Assign(state_.angle.begin(), state_.angle.end());
  out->mutable_vx()->Assign(state_.vx.begin(), state_.vx.end());
  out->mutable_vy()->Assign(state_.vy.begin(), state_.vy.end());
  out->mutable_omega()->Assign(state_.omega.begin(), state_.omega.end());
  out->mutable_broken_bond_fraction()->Assign(state_.broken_bond_fraction.begin(),
                                              state_.broken_bond_fraction.end());
  out->clear_outline_offset();
  out->clear_outline_x();
  out->clear_outline_y();
  out->clear_radius();
  if (outlines) {
    std::vector<std::uint32_t> offset;
    std::vector<Point> points;
    std::vector<double> radius;
    guarded([&] {
      backend_->outlines(offset, points, radius);
      return 0;
    });
    out->mutable_outline_offset()->Assign(offset.begin(), offset.end());
    for (const Point& q : points) {
      out->add_outline_x(q.x);
      out->add_outline_y(q.y);
    }
    out->mutable_radius()->Assign(radius.begin(), radius.end());
  }
}

void Service::remove(const v1::RemoveGrains& wire, v1::Reply& reply) {
  const std::vector<std::uint32_t> ids(wire.id().begin(), wire.id().end());
  guarded([&] {
    backend_->remove(ids);
    return 0;
  });
  spdlog::debug("removed {} grain(s)", ids.size());
  reply.mutable_ack();
}

}  // namespace bdl::dem_adapter
