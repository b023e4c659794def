#include "bdl/dem_adapter/native_backend.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>

#include "bdl/dem/specimen.hpp"
#include "bdl/dem/world.hpp"

namespace bdl::dem_adapter {

namespace dem = bdl::dem;

namespace {

// Cycles between re-detections of the ring's boundary grains (and updates of
// the rectangle's wall lengths) while running; the compaction's default.
constexpr std::uint64_t kReloadEvery = 500;
constexpr double kTolerance = 0.02;

dem::PlacementParams placement_params(const Config& c) {
  dem::PlacementParams p;
  p.count = c.particles.count;
  p.seed = c.seed;
  p.sizes.diameter_min = c.particles.diameter_min;
  p.sizes.diameter_max = c.particles.diameter_max;
  // Vertex lists are placed by their circumscribed circles, drawn as discs.
  p.sizes.sides = c.particles.kind == ShapeKind::polygon ? c.particles.sides : 0;
  return p;
}

// The configured vertex list, centred on its centroid and scaled so that its
// circumscribed radius about the centroid is `radius`.
dem::Shape scaled_vertices(const std::vector<Point>& vertices, double radius) {
  std::vector<dem::Vec2> v;
  v.reserve(vertices.size());
  for (const Point& p : vertices) v.push_back({p.x, p.y});
  const dem::Shape unit = dem::Shape::polygon(v);  // throws std::invalid_argument with the reason
  const double s = radius / unit.bounding_radius();
  v.assign(unit.vertices().begin(), unit.vertices().end());
  for (auto& q : v) q = s * q;
  return dem::Shape::polygon(v);
}

std::vector<dem::Shape> final_shapes(const Config& c, std::vector<dem::Shape> drawn) {
  if (c.particles.kind != ShapeKind::vertices) return drawn;
  for (auto& s : drawn) s = scaled_vertices(c.particles.vertices, s.bounding_radius());
  return drawn;
}

dem::WorldParams world_params(const Config& c) {
  dem::WorldParams w;
  w.depth = c.depth;
  w.material.density = c.density;
  w.material.normal_stiffness = c.normal_stiffness;
  w.material.shear_stiffness = c.shear_stiffness;
  w.material.friction = c.friction;
  w.material.local_damping = c.local_damping;
  w.threads = std::max(1, c.threads);
  const double reduced = c.fluid_density > 0 ? 1.0 - c.fluid_density / c.density : 1.0;
  w.gravity = {reduced * c.gravity.x, reduced * c.gravity.y};
  return w;
}

// The configured shape at a given circumscribed diameter.
dem::Shape shape_of(const Config& c, double diameter) {
  switch (c.particles.kind) {
    case ShapeKind::polygon: return dem::Shape::regular_polygon(c.particles.sides, diameter);
    case ShapeKind::vertices: return scaled_vertices(c.particles.vertices, 0.5 * diameter);
    case ShapeKind::circle: break;
  }
  return dem::Shape::disc(diameter);
}

}  // namespace

struct NativeBackend::Impl {
  std::optional<Config> config;
  double dt0 = 0;
  double mean_diameter = 0;

  // The specimen (after prepare).
  std::unique_ptr<dem::World> world;
  SpecimenKind kind = SpecimenKind::ring;
  std::optional<dem::RingBoundary> ring;
  dem::RectangleWalls walls;
  double cavity_radius = 0;  // m, once drilled
  double last_dt = 0;

  // The world's external loads are the sum of two parts kept here by grain
  // index: the specimen boundary's (ring loading) and the fluid's (held
  // between coupling exchanges).
  std::vector<double> boundary_fx, boundary_fy;
  std::vector<double> hydro_fx, hydro_fy, hydro_t;
  std::vector<std::size_t> loaded;  // indices of the grains with a boundary part
  bool limited = false;             // the last run held the boundary to a speed limit
  // Grain-cycles unloaded by the limit since status() last reported them. Not
  // part of a checkpoint: the service reports a status after every run,
  // before any save.
  std::uint64_t unloaded_since_status = 0;
  std::uint64_t reloaded_at = 0;
  bool reload_due = true;
  std::optional<double> ring_stress;  // of the last run, when it loaded the ring

  // Bond bookkeeping: bonds made per grain id (dense: ids start at 0), and the
  // broken ones, from the world's event list read up to `absorbed`.
  std::vector<std::uint32_t> bonds_made, bonds_broken;
  std::size_t absorbed = 0;
  double r_sum[2] = {0, 0};
  std::size_t r_count[2] = {0, 0};
  std::size_t reported = 0;  // events handed out by status()

  const Config& need_config() const {
    if (!config) throw BadState("dem_adapter: not configured yet (send DemConfig first)");
    return *config;
  }
  dem::World& need_world() const {
    if (!world) throw BadState("dem_adapter: no specimen yet (send DemPrepare first)");
    return *world;
  }

  dem::Vec2 centre() const {
    if (kind != SpecimenKind::rectangle) return {0, 0};
    const dem::Wall& l = world->wall(walls.index[0]);
    const dem::Wall& b = world->wall(walls.index[2]);
    return {l.point.x + 0.5 * dem::rectangle_width(*world, walls), b.point.y + 0.5 * dem::rectangle_height(*world, walls)};
  }

  double area() const {
    if (kind == SpecimenKind::layout) return 0;  // no specimen boundary: no averaged stress
    if (kind == SpecimenKind::ring) {
      return ring->area(*world) - std::numbers::pi * cavity_radius * cavity_radius;
    }
    return dem::rectangle_width(*world, walls) * dem::rectangle_height(*world, walls);
  }

  void absorb_events() {
    const auto ev = world->events();
    const dem::Vec2 c = centre();
    for (; absorbed < ev.size(); ++absorbed) {
      const dem::BondBreak& e = ev[absorbed];
      for (std::uint32_t g : {e.a, e.b})
        if (g < bonds_broken.size()) ++bonds_broken[g];
      const int t = e.type == dem::BreakType::tensile ? 0 : 1;
      r_sum[t] += std::hypot(e.point.x - c.x, e.point.y - c.y);
      ++r_count[t];
    }
  }

  void reload_ring(double stress) {
    ring->detect(*world);
    ring->apply(*world, stress);  // writes the boundary part into the world's arrays
    boundary_fx.assign(world->fx_ext().begin(), world->fx_ext().end());
    boundary_fy.assign(world->fy_ext().begin(), world->fy_ext().end());
    reloaded_at = world->cycle();
    reload_due = false;
    compose_loads();
  }

  void clear_boundary() {
    boundary_fx.assign(world->size(), 0.0);
    boundary_fy.assign(world->size(), 0.0);
    compose_loads();
  }

  void compose_loads() {
    const std::size_t n = world->size();
    boundary_fx.resize(n, 0.0);
    boundary_fy.resize(n, 0.0);
    hydro_fx.resize(n, 0.0);
    hydro_fy.resize(n, 0.0);
    hydro_t.resize(n, 0.0);
    auto fx = world->fx_ext(), fy = world->fy_ext(), t = world->torque_ext();
    for (std::size_t k = 0; k < n; ++k) {
      fx[k] = boundary_fx[k] + hydro_fx[k];
      fy[k] = boundary_fy[k] + hydro_fy[k];
      t[k] = hydro_t[k];
    }
    find_loaded();
  }

  void find_loaded() {
    loaded.clear();
    const std::size_t n = std::min({boundary_fx.size(), boundary_fy.size(), world ? world->size() : 0});
    for (std::size_t k = 0; k < n; ++k)
      if (boundary_fx[k] != 0 || boundary_fy[k] != 0) loaded.push_back(k);
  }

  // Load::boundary_speed_limit: the boundary part of each loaded grain that
  // does not outrun it (the external forces are composed again every step).
  void limit_load_speed(double speed) {
    unloaded_since_status += dem::limit_load_speed(*world, {boundary_fx, boundary_fy, hydro_fx, hydro_fy}, loaded, speed);
  }

  void update_wall_lengths() {
    const double w = dem::rectangle_width(*world, walls), h = dem::rectangle_height(*world, walls);
    world->wall(walls.index[0]).length = h;
    world->wall(walls.index[1]).length = h;
    world->wall(walls.index[2]).length = w;
    world->wall(walls.index[3]).length = w;
  }
};

namespace {

// Grains where the layout puts them, in a box of fixed walls when asked.
Prepared prepare_layout(NativeBackend::Impl& m, const Config& c, const Layout& l) {
  const std::size_t n = l.x.size();
  if (n == 0) throw std::invalid_argument("dem_adapter: the layout has no grains");
  if (l.y.size() != n || l.diameter.size() != n || (!l.angle.empty() && l.angle.size() != n))
    throw std::invalid_argument("dem_adapter: layout arrays of different length");
  if (l.has_container && !(l.x_max > l.x_min && l.y_max > l.y_min))
    throw std::invalid_argument("dem_adapter: the layout's container is empty");
  NativeBackend::Impl fresh;
  fresh.config = c;
  fresh.kind = SpecimenKind::layout;
  fresh.world = std::make_unique<dem::World>(world_params(c));
  dem::World& w = *fresh.world;
  for (std::size_t k = 0; k < n; ++k) {
    if (!(l.diameter[k] > 0) || !std::isfinite(l.x[k]) || !std::isfinite(l.y[k]))
      throw std::invalid_argument("dem_adapter: layout grain " + std::to_string(k) +
                                  " needs a finite position and a diameter > 0");
    const dem::Pose pose{l.x[k], l.y[k], l.angle.empty() ? 0.0 : l.angle[k]};
    if (l.has_container) {
      const double r = 0.5 * l.diameter[k];
      if (pose.x - r < l.x_min || pose.x + r > l.x_max || pose.y - r < l.y_min || pose.y + r > l.y_max)
        throw std::invalid_argument("dem_adapter: layout grain " + std::to_string(k) +
                                    " does not fit inside the container");
    }
    const std::uint32_t id = w.add_grain(shape_of(c, l.diameter[k]), pose);
    if (l.fixed) w.set_driven(id, true);  // at rest for good
  }
  if (l.has_container) {
    const auto wall = [&](dem::Vec2 point, dem::Vec2 normal, double length) {
      dem::Wall x;
      x.point = point;
      x.normal = normal;
      x.length = length;
      w.add_wall(x);
    };
    const double width = l.x_max - l.x_min, height = l.y_max - l.y_min;
    wall({l.x_min, l.y_min}, {1, 0}, height);
    wall({l.x_max, l.y_min}, {-1, 0}, height);
    wall({l.x_min, l.y_min}, {0, 1}, width);
    wall({l.x_min, l.y_max}, {0, -1}, width);
  }
  fresh.dt0 = w.stable_time_step(c.time_step_safety);
  fresh.last_dt = fresh.dt0;
  fresh.mean_diameter = m.mean_diameter;
  Prepared out;
  out.grains = w.size();
  out.settled = true;
  out.within_tolerance = true;
  out.dt_dem0 = fresh.dt0;
  if (l.has_container) {
    out.width = l.x_max - l.x_min;
    out.height = l.y_max - l.y_min;
  }
  m = std::move(fresh);
  return out;
}

}  // namespace

NativeBackend::NativeBackend() : impl_(std::make_unique<Impl>()) {}
NativeBackend::~NativeBackend() = default;

Configured NativeBackend::configure(const Config& config) {
  if (!(config.time_step_safety > 0 && config.time_step_safety <= 1))
    throw std::invalid_argument("dem_adapter: time_step_safety must lie in (0, 1]");
  if (config.particles.kind == ShapeKind::polygon && config.particles.sides < 3)
    throw std::invalid_argument("dem_adapter: a regular polygon needs at least 3 sides");
  if (config.particles.kind == ShapeKind::vertices && config.particles.vertices.size() < 3)
    throw std::invalid_argument("dem_adapter: a vertex list needs at least 3 vertices");
  if (config.bond && !(config.bond->tensile_strength > 0 && config.bond->shear_strength > 0))
    throw std::invalid_argument("dem_adapter: bond strengths must be > 0");
  const dem::WorldParams wp = world_params(config);
  { dem::World check(wp); }  // validates depth, density, stiffness, friction, damping
  const auto shapes = final_shapes(config, dem::draw_grains(placement_params(config)));
  Configured out;
  out.grains = shapes.size();
  out.mass_min = std::numeric_limits<double>::infinity();
  for (const auto& s : shapes) {
    out.mass_min = std::min(out.mass_min, s.area() * config.density * config.depth);
    out.solid_area += s.area();
  }
  out.dt_dem0 = config.time_step_safety *
                std::sqrt(out.mass_min / std::max(config.normal_stiffness, config.shear_stiffness));
  *impl_ = Impl{};
  impl_->config = config;
  impl_->dt0 = out.dt_dem0;
  impl_->mean_diameter = 0.5 * (config.particles.diameter_min + config.particles.diameter_max);
  return out;
}

Prepared NativeBackend::prepare(const PrepareSpec& spec) {
  Impl& m = *impl_;
  const Config& c = m.need_config();
  const auto t0 = std::chrono::steady_clock::now();
  if (spec.kind == SpecimenKind::layout) {
    if (spec.bond || spec.drill) throw std::invalid_argument("dem_adapter: a layout is neither bonded nor drilled");
    Prepared out = prepare_layout(m, c, spec.layout);
    out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  if (spec.bond && !c.bond)
    throw std::invalid_argument("dem_adapter: bonding asked for but the configuration has no bond strengths");
  if (spec.drill_loose && !(spec.bond && spec.drill && spec.kind == SpecimenKind::ring))
    throw std::invalid_argument("dem_adapter: drill_loose needs a bonded ring that is drilled");
  if (spec.drill && spec.kind != SpecimenKind::ring)
    throw std::invalid_argument("dem_adapter: only a ring specimen can be drilled");
  if (!(spec.compaction_stress > 0)) throw std::invalid_argument("dem_adapter: compaction stress must be > 0");
  if (spec.compaction_friction < 0) throw std::invalid_argument("dem_adapter: compaction friction must be >= 0");
  if (spec.kind == SpecimenKind::rectangle && !(spec.width > 0 && spec.height > 0))
    throw std::invalid_argument("dem_adapter: rectangle width and height must be > 0");
  if (spec.kind == SpecimenKind::ring && spec.drill && !(spec.cavity_diameter > 0))
    throw std::invalid_argument("dem_adapter: cavity diameter must be > 0 to drill");

  const dem::PlacementParams pp = placement_params(c);
  dem::Placement pl = spec.kind == SpecimenKind::ring
                          ? dem::place_in_disc(pp, {0, 0})
                          : dem::place_in_rectangle(pp, spec.height / spec.width, {0, 0});
  if (c.particles.kind == ShapeKind::vertices) {
    for (auto& g : pl.grains) g.shape = scaled_vertices(c.particles.vertices, g.shape.bounding_radius());
  }

  // A fresh specimen, built aside: the previous one stays if anything below throws.
  Impl n;
  n.config = c;
  n.dt0 = m.dt0;
  n.mean_diameter = m.mean_diameter;
  n.world = std::make_unique<dem::World>(world_params(c));
  dem::add_grains(*n.world, pl);

  dem::CompactionParams cp;
  cp.stress = spec.compaction_stress;
  cp.friction = spec.compaction_friction;
  cp.local_damping = spec.compaction_local_damping;
  cp.target_void_ratio = spec.target_void_ratio;
  cp.tolerance = kTolerance;
  cp.time_step_safety = c.time_step_safety;
  cp.max_cycles = spec.max_cycles > 0 ? spec.max_cycles : 2000000;
  cp.check_every = kReloadEvery;

  Prepared out;
  dem::CompactionResult r;
  n.kind = spec.kind;
  if (spec.kind == SpecimenKind::ring) {
    n.ring.emplace(dem::Vec2{0, 0}, n.mean_diameter);
    n.ring->set_balanced(spec.balanced_load);  // compact_ring applies it once compacted
    r = dem::compact_ring(*n.world, *n.ring, cp);
    out.radius = r.radius;
    const dem::RingOutline o = dem::ring_outline(*n.world, {0, 0});
    out.outline_reach_min = o.reach_min;
    out.outline_reach_max = o.reach_max;
    out.outline_fourfold = o.fourfold;
  } else {
    n.walls = dem::add_rectangle_walls(*n.world, {0, 0}, pl.width, pl.height, spec.compaction_stress);
    r = dem::compact_rectangle(*n.world, n.walls, cp);
    out.width = r.width;
    out.height = r.height;
  }
  out.void_ratio = r.void_ratio;
  out.cycles = r.cycles;
  out.settled = r.settled;
  out.within_tolerance = r.within_tolerance;
  n.last_dt = n.world->stable_time_step(c.time_step_safety);

  if (spec.bond) {
    out.bonds = n.world->bond_all_contacts(
        {c.bond->tensile_strength, c.bond->shear_strength,
         c.bond->model == BondModel::beam ? dem::BondModel::beam : dem::BondModel::contact,
         c.bond->shear_law == BondShearLaw::mohr_coulomb ? dem::BondShearLaw::mohr_coulomb
                                                         : dem::BondShearLaw::constant});
    const auto ids = n.world->ids();
    const std::uint32_t top = ids.empty() ? 0 : ids.back() + 1;
    n.bonds_made.assign(top, 0);
    n.bonds_broken.assign(top, 0);
    for (const auto& ct : n.world->contacts()) {
      if (!ct.bonded) continue;
      ++n.bonds_made[ct.a];
      ++n.bonds_made[ct.b];
    }
  }
  if (spec.drill) {
    if (spec.cavity_diameter >= 2 * r.radius)
      throw std::invalid_argument("dem_adapter: cavity diameter " + std::to_string(spec.cavity_diameter) +
                                  " m is not smaller than the specimen (radius " + std::to_string(r.radius) + " m)");
    n.cavity_radius = 0.5 * spec.cavity_diameter;
    out.drilled = dem::remove_inside(*n.world, {0, 0}, n.cavity_radius).size();
    if (spec.drill_loose) {
      out.drilled_loose =
          dem::remove_loose_at_face(*n.world, {0, 0}, n.cavity_radius, c.particles.diameter_max).size();
      out.drilled += out.drilled_loose;
    }
    // The boundary keeps loading the outer grains at the compaction stress.
    n.reload_ring(spec.compaction_stress);
  }
  out.grains = n.world->size();
  out.bonds_intact = n.world->bonds_intact();
  out.dt_dem0 = n.dt0;
  m = std::move(n);
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void NativeBackend::run(std::uint64_t cycles, const Load& load, double time_step) {
  Impl& m = *impl_;
  dem::World& w = m.need_world();
  const double dt = time_step > 0 ? time_step : m.dt0;
  if (!std::isfinite(dt) || !(dt > 0)) throw std::invalid_argument("dem_adapter: time step must be > 0");
  if (cycles == 0) return;  // a status query: loads and walls are left as they are
  if (load.kind != LoadKind::ring_stress && load.boundary_speed_limit != 0)
    throw std::invalid_argument("dem_adapter: a boundary speed limit needs a RING_STRESS load");
  switch (load.kind) {
    case LoadKind::ring_stress:
      if (m.kind != SpecimenKind::ring)
        throw std::invalid_argument("dem_adapter: RING_STRESS needs a ring specimen");
      if (!(load.stress >= 0)) throw std::invalid_argument("dem_adapter: ring stress must be >= 0");
      if (!(load.boundary_speed_limit >= 0) || !std::isfinite(load.boundary_speed_limit))
        throw std::invalid_argument("dem_adapter: the boundary speed limit must be >= 0 m/s (0: none)");
      break;
    case LoadKind::walls:
      if (m.kind != SpecimenKind::rectangle)
        throw std::invalid_argument("dem_adapter: WALLS needs a rectangle specimen");
      if (load.walls.size() != 4)
        throw std::invalid_argument("dem_adapter: WALLS needs 4 walls (left, right, bottom, top), got " +
                                    std::to_string(load.walls.size()));
      for (std::size_t k = 0; k < 4; ++k) {
        dem::Wall& wall = w.wall(m.walls.index[k]);
        const WallLoad& l = load.walls[k];
        wall.mode = l.mode == WallMode::servo      ? dem::WallMode::servo
                    : l.mode == WallMode::velocity ? dem::WallMode::velocity
                                                   : dem::WallMode::fixed;
        wall.velocity = l.mode == WallMode::velocity ? l.velocity * wall.normal : dem::Vec2{};
        wall.target_stress = l.target_stress;
        wall.friction = l.friction;
      }
      break;
    case LoadKind::none: break;
  }
  if (load.kind != LoadKind::ring_stress) {
    m.clear_boundary();
  } else if (!m.ring_stress || *m.ring_stress != load.stress) {
    m.reload_due = true;
  }
  m.ring_stress = load.kind == LoadKind::ring_stress ? std::optional<double>(load.stress) : std::nullopt;
  m.last_dt = dt;
  const double speed_limit = load.kind == LoadKind::ring_stress ? load.boundary_speed_limit : 0.0;
  // A run without the limit after one with it: the world's external forces
  // may still lack the boundary part of the grains unloaded last.
  if (speed_limit == 0 && m.limited) m.compose_loads();
  m.limited = speed_limit > 0;
  // Re-detection runs on the world's cycle count, so that a coupled run's
  // short calls (n_sub cycles each) keep the same rhythm as one long call.
  for (std::uint64_t k = 0; k < cycles; ++k) {
    const bool due = m.reload_due || w.cycle() - m.reloaded_at >= kReloadEvery;
    if (due) {
      if (load.kind == LoadKind::ring_stress) m.reload_ring(load.stress);
      if (m.kind == SpecimenKind::rectangle) {
        m.update_wall_lengths();
        m.reloaded_at = w.cycle();
        m.reload_due = false;
      }
      if (m.kind == SpecimenKind::layout) {
        m.reloaded_at = w.cycle();
        m.reload_due = false;
      }
    }
    if (speed_limit > 0) m.limit_load_speed(speed_limit);
    w.step(dt);
  }
}

void NativeBackend::state(State& out) const {
  const Impl& m = *impl_;
  const dem::World& w = m.need_world();
  const_cast<Impl&>(m).absorb_events();
  out.cycle = w.cycle();
  out.time = w.time();
  out.id.assign(w.ids().begin(), w.ids().end());
  out.x.assign(w.x().begin(), w.x().end());
  out.y.assign(w.y().begin(), w.y().end());
  out.angle.assign(w.angle().begin(), w.angle().end());
  out.vx.assign(w.vx().begin(), w.vx().end());
  out.vy.assign(w.vy().begin(), w.vy().end());
  out.omega.assign(w.omega().begin(), w.omega().end());
  out.broken_bond_fraction.resize(out.id.size());
  for (std::size_t k = 0; k < out.id.size(); ++k) {
    const std::uint32_t g = out.id[k];
    const std::uint32_t made = g < m.bonds_made.size() ? m.bonds_made[g] : 0;
    out.broken_bond_fraction[k] = made > 0 ? static_cast<double>(m.bonds_broken[g]) / made : 0.0;
  }
}

void NativeBackend::outlines(std::vector<std::uint32_t>& offset, std::vector<Point>& points,
                             std::vector<double>& radius) const {
  const dem::World& w = impl_->need_world();
  offset.assign(1, 0);
  points.clear();
  radius.clear();
  for (std::size_t k = 0; k < w.size(); ++k) {
    const dem::Shape& sh = w.shape(k);
    radius.push_back(sh.is_disc() ? sh.radius() : 0.0);
    for (const auto& v : w.world_vertices(k)) points.push_back({v.x, v.y});
    offset.push_back(static_cast<std::uint32_t>(points.size()));
  }
}

void NativeBackend::remove(const std::vector<std::uint32_t>& ids) {
  dem::World& w = impl_->need_world();
  std::vector<std::uint32_t> v = ids;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  for (std::uint32_t id : v)
    if (!w.contains(id)) throw std::invalid_argument("dem_adapter: no grain with id " + std::to_string(id));
  Impl& m = *impl_;
  m.absorb_events();  // events of removed grains keep their place in the counts
  // The boundary part follows its grains; the fluid part is cleared (the
  // next exchange sets it for the grains left).
  m.boundary_fx.resize(w.size(), 0.0);
  m.boundary_fy.resize(w.size(), 0.0);
  std::vector<std::size_t> gone;
  gone.reserve(v.size());
  for (std::uint32_t id : v) gone.push_back(w.index_of(id));
  std::sort(gone.rbegin(), gone.rend());
  for (std::size_t k : gone) {
    m.boundary_fx.erase(m.boundary_fx.begin() + static_cast<std::ptrdiff_t>(k));
    m.boundary_fy.erase(m.boundary_fy.begin() + static_cast<std::ptrdiff_t>(k));
  }
  for (std::uint32_t id : v) w.remove(id);
  m.hydro_fx.assign(w.size(), 0.0);
  m.hydro_fy.assign(w.size(), 0.0);
  m.hydro_t.assign(w.size(), 0.0);
  m.compose_loads();
}

void NativeBackend::shapes(std::vector<GrainShape>& out) const {
  const dem::World& w = impl_->need_world();
  out.resize(w.size());
  const auto ids = w.ids();
  for (std::size_t k = 0; k < w.size(); ++k) {
    const dem::Shape& sh = w.shape(k);
    GrainShape& g = out[k];
    g.id = ids[k];
    g.radius = sh.is_disc() ? sh.radius() : 0.0;
    g.vertices.clear();
    for (const auto& q : sh.vertices()) g.vertices.push_back({q.x, q.y});
  }
}

void NativeBackend::set_hydro(std::span<const double> fx, std::span<const double> fy, std::span<const double> torque) {
  Impl& m = *impl_;
  const dem::World& w = m.need_world();
  if (fx.size() != w.size() || fy.size() != w.size() || torque.size() != w.size())
    throw std::invalid_argument("dem_adapter: hydrodynamic loads for " + std::to_string(fx.size()) + " grains, " +
                                std::to_string(w.size()) + " present");
  m.hydro_fx.assign(fx.begin(), fx.end());
  m.hydro_fy.assign(fy.begin(), fy.end());
  m.hydro_t.assign(torque.begin(), torque.end());
  m.compose_loads();
}

Status NativeBackend::status() {
  Impl& m = *impl_;
  dem::World& w = m.need_world();
  m.absorb_events();
  Status s;
  s.cycle = w.cycle();
  s.time = w.time();
  s.kinetic_energy = w.kinetic_energy();
  // The area follows the grains: the boundary is found again for it here,
  // once per report, rather than after every (coupled: every exchange's) run.
  if (m.kind == SpecimenKind::ring) m.ring->detect(w);
  s.area = m.area();
  if (s.area > 0) {
    const dem::Stress st = w.stress(s.area);
    s.sxx = st.xx;
    s.syy = st.yy;
    s.sxy = 0.5 * (st.xy + st.yx);
    s.mean_stress = st.mean();
  }
  s.bonds_intact = w.bonds_intact();
  s.bonds_broken_tensile = w.bonds_broken(dem::BreakType::tensile);
  s.bonds_broken_shear = w.bonds_broken(dem::BreakType::shear);
  s.r_tensile = m.r_count[0] ? m.r_sum[0] / static_cast<double>(m.r_count[0]) : 0.0;
  s.r_shear = m.r_count[1] ? m.r_sum[1] / static_cast<double>(m.r_count[1]) : 0.0;
  s.grains = w.size();
  s.boundary_unloaded = std::exchange(m.unloaded_since_status, 0);
  const auto ev = w.events();
  s.events.reserve(ev.size() - m.reported);
  for (; m.reported < ev.size(); ++m.reported) {
    const dem::BondBreak& e = ev[m.reported];
    s.events.push_back({e.cycle, e.a, e.point.x, e.point.y,
                        e.type == dem::BreakType::tensile ? BreakType::tensile : BreakType::shear});
  }
  s.time_step = m.last_dt;
  return s;
}

namespace {
constexpr const char* kBackendTag = "bdl::dem_adapter::NativeBackend";
constexpr std::uint32_t kBackendFormat = 1;

// The backend's own fields, in the checkpoint's order (the World and the
// ring boundary are written by their own save()). Self is const when writing.
template <class Self, class A>
void visit_backend(Self& m, A& a) {
  a(m.dt0);
  a(m.mean_diameter);
  a(m.kind);
  a(m.walls);
  a(m.cavity_radius);
  a(m.last_dt);
  for (auto* v : {&m.boundary_fx, &m.boundary_fy, &m.hydro_fx, &m.hydro_fy, &m.hydro_t}) a(*v);
  a(m.reloaded_at);
  a(m.reload_due);
  a(m.ring_stress);
  a(m.bonds_made);
  a(m.bonds_broken);
  a(m.absorbed);
  a(m.r_sum);
  a(m.r_count);
  a(m.reported);
}
}  // namespace

void NativeBackend::save(archive::Writer& out) const {
  const Impl& m = *impl_;
  (void)m.need_world();
  out(std::string(kBackendTag));
  out(kBackendFormat);
  visit_backend(m, out);
  out(m.ring.has_value());
  if (m.ring) m.ring->save(out);
  m.world->save(out);
}

Prepared NativeBackend::load(archive::Reader& in) {
  Impl& m = *impl_;
  const Config& c = m.need_config();
  std::string tag;
  std::uint32_t format = 0;
  in(tag);
  in(format);
  if (tag != kBackendTag || format != kBackendFormat)
    throw archive::Error(in.path().string() + ": not a native DEM checkpoint of this build ('" + tag + "', format " +
                         std::to_string(format) + ")");
  // Read aside: the current specimen stays if the file is refused.
  Impl n;
  n.config = c;
  visit_backend(n, in);
  bool has_ring = false;
  in(has_ring);
  if (has_ring) n.ring.emplace(dem::RingBoundary::load(in));
  n.world = std::make_unique<dem::World>(dem::World::load(in));
  in.finish();
  n.world->set_threads(std::max(1, c.threads));  // the threads do not change the results
  if (n.dt0 != m.dt0)
    throw archive::Error(in.path().string() + ": written for a DEM time step of " + std::to_string(n.dt0) +
                         " s, configured " + std::to_string(m.dt0) + " s: another configuration");
  if (n.kind == SpecimenKind::ring && !n.ring) throw archive::Error(in.path().string() + ": a ring without its boundary");
  if (n.absorbed > n.world->events().size() || n.reported > n.world->events().size())
    throw archive::Error(in.path().string() + ": event counts beyond the events");
  n.find_loaded();  // the world's external forces are read back as they were written
  n.limited = true;  // they may lack an unloaded grain's part: a run without a limit composes them first
  Prepared out;
  out.grains = n.world->size();
  out.dt_dem0 = n.dt0;
  out.cycles = n.world->cycle();
  out.bonds_intact = n.world->bonds_intact();
  out.settled = true;
  out.within_tolerance = true;
  m = std::move(n);
  return out;
}

}  // namespace bdl::dem_adapter
