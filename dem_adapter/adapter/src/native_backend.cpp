#include "bdl/dem_adapter/native_backend.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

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
  return w;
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
    if (kind == SpecimenKind::ring) return {0, 0};
    const dem::Wall& l = world->wall(walls.index[0]);
    const dem::Wall& b = world->wall(walls.index[2]);
    return {l.point.x + 0.5 * dem::rectangle_width(*world, walls), b.point.y + 0.5 * dem::rectangle_height(*world, walls)};
  }

  double area() const {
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
    ring->apply(*world, stress);
  }

  void update_wall_lengths() {
    const double w = dem::rectangle_width(*world, walls), h = dem::rectangle_height(*world, walls);
    world->wall(walls.index[0]).length = h;
    world->wall(walls.index[1]).length = h;
    world->wall(walls.index[2]).length = w;
    world->wall(walls.index[3]).length = w;
  }
};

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
  if (spec.bond && !c.bond)
    throw std::invalid_argument("dem_adapter: bonding asked for but the configuration has no bond strengths");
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
    r = dem::compact_ring(*n.world, *n.ring, cp);
    out.radius = r.radius;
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
    out.bonds = n.world->bond_all_contacts({c.bond->tensile_strength, c.bond->shear_strength});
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
  switch (load.kind) {
    case LoadKind::ring_stress:
      if (m.kind != SpecimenKind::ring)
        throw std::invalid_argument("dem_adapter: RING_STRESS needs a ring specimen");
      if (!(load.stress >= 0)) throw std::invalid_argument("dem_adapter: ring stress must be >= 0");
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
    case LoadKind::none: {
      auto fx = w.fx_ext(), fy = w.fy_ext();
      std::fill(fx.begin(), fx.end(), 0.0);
      std::fill(fy.begin(), fy.end(), 0.0);
      break;
    }
  }
  m.last_dt = dt;
  for (std::uint64_t k = 0; k < cycles; ++k) {
    if (k % kReloadEvery == 0) {
      if (load.kind == LoadKind::ring_stress) m.reload_ring(load.stress);
      if (m.kind == SpecimenKind::rectangle) m.update_wall_lengths();
    }
    w.step(dt);
  }
  if (m.kind == SpecimenKind::ring) m.ring->detect(w);  // the area follows the grains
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

void NativeBackend::remove(const std::vector<std::uint32_t>& ids) {
  dem::World& w = impl_->need_world();
  std::vector<std::uint32_t> v = ids;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  for (std::uint32_t id : v)
    if (!w.contains(id)) throw std::invalid_argument("dem_adapter: no grain with id " + std::to_string(id));
  impl_->absorb_events();  // events of removed grains keep their place in the counts
  for (std::uint32_t id : v) w.remove(id);
}

Status NativeBackend::status() {
  Impl& m = *impl_;
  dem::World& w = m.need_world();
  m.absorb_events();
  Status s;
  s.cycle = w.cycle();
  s.time = w.time();
  s.kinetic_energy = w.kinetic_energy();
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

}  // namespace bdl::dem_adapter
