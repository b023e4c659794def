#include "bdl/dem/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace bdl::dem {

namespace {

constexpr double kPi = std::numbers::pi;

// Uniform in [0, 1) from the top 53 bits: the same on every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

void check_placement(const PlacementParams& p) {
  if (p.count == 0) throw std::invalid_argument("placement: count must be > 0");
  if (!(p.sizes.diameter_min > 0) || !(p.sizes.diameter_max >= p.sizes.diameter_min))
    throw std::invalid_argument("placement: need 0 < diameter.min <= diameter.max");
  if (p.sizes.sides != 0 && p.sizes.sides < 3)
    throw std::invalid_argument("placement: sides must be 0 (disc) or >= 3, got " + std::to_string(p.sizes.sides));
  if (!(p.placement_fraction > 0 && p.placement_fraction < 0.6))
    throw std::invalid_argument("placement: placement_fraction must lie in (0, 0.6)");
}

// Uniform grid of the placed bounding circles, to test a candidate against its neighbours.
struct PlacementGrid {
  double x0, y0, h;
  std::size_t nx, ny;
  std::vector<std::vector<std::size_t>> cells;
  PlacementGrid(double xmin, double ymin, double w, double hgt, double cell)
      : x0(xmin), y0(ymin), h(cell), nx(static_cast<std::size_t>(w / cell) + 1),
        ny(static_cast<std::size_t>(hgt / cell) + 1), cells(nx * ny) {}
  std::size_t cx(double x) const {
    return std::min(nx - 1, static_cast<std::size_t>(std::max(0.0, (x - x0) / h)));
  }
  std::size_t cy(double y) const {
    return std::min(ny - 1, static_cast<std::size_t>(std::max(0.0, (y - y0) / h)));
  }
};

template <class Sample>
Placement place(const PlacementParams& p, Placement out, double xmin, double ymin, double w, double hgt,
                std::mt19937_64& rng, const std::vector<Shape>& shapes, Sample sample) {
  double r_max = 0;
  for (const auto& s : shapes) r_max = std::max(r_max, s.bounding_radius());
  PlacementGrid grid(xmin, ymin, w, hgt, 2 * r_max);
  std::vector<Vec2> pos;
  std::vector<double> rad;
  pos.reserve(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const double r = shapes[k].bounding_radius();
    bool placed = false;
    for (std::size_t attempt = 0; attempt < p.max_attempts_per_grain && !placed; ++attempt) {
      const Vec2 c = sample(r);
      const double angle = 2 * kPi * uniform01(rng);
      const std::size_t gx = grid.cx(c.x), gy = grid.cy(c.y);
      bool free = true;
      for (std::size_t jy = gy > 0 ? gy - 1 : 0; jy <= std::min(grid.ny - 1, gy + 1) && free; ++jy)
        for (std::size_t jx = gx > 0 ? gx - 1 : 0; jx <= std::min(grid.nx - 1, gx + 1) && free; ++jx)
          for (std::size_t q : grid.cells[jy * grid.nx + jx]) {
            const Vec2 d = c - pos[q];
            const double rr = r + rad[q];
            if (dot(d, d) < rr * rr) {
              free = false;
              break;
            }
          }
      if (!free) continue;
      grid.cells[gy * grid.nx + gx].push_back(pos.size());
      pos.push_back(c);
      rad.push_back(r);
      out.grains.push_back({shapes[k], {c.x, c.y, angle}});
      out.solid_area += shapes[k].area();
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("placement: grain " + std::to_string(k + 1) + " of " + std::to_string(shapes.size()) +
                               " found no free place in " + std::to_string(p.max_attempts_per_grain) +
                               " attempts; lower placement_fraction");
  }
  return out;
}

double circle_area(const std::vector<Shape>& shapes) {
  double a = 0;
  for (const auto& s : shapes) a += kPi * s.bounding_radius() * s.bounding_radius();
  return a;
}

double solid_area(const World& world) {
  double a = 0;
  for (const std::uint32_t i : world.rank_order()) a += world.shape(i).area();  // (whatever the numbering)
  return a;
}

// The loop shared by both boundaries, in two stages of chunks of
// check_every steps (before_chunk runs before each chunk):
//  1. compaction, with the compaction friction and damping, until the void
//     ratio reaches the target or stops changing (the densest this friction
//     gives);
//  2. locking: the grains are stopped, the friction is raised to the lock
//     friction and the assembly settles under the same boundary stress until
//     the void ratio is still and the forces balance.
template <class BeforeChunk, class VoidRatio>
CompactionResult run_compaction(World& world, const CompactionParams& p, BeforeChunk before_chunk,
                                VoidRatio void_ratio) {
  if (!(p.stress > 0)) throw std::invalid_argument("compaction: stress must be > 0");
  if (p.check_every == 0) throw std::invalid_argument("compaction: check_every must be > 0");
  if (world.size() == 0) throw std::invalid_argument("compaction: no grains");
  if (p.friction < 0) throw std::invalid_argument("compaction: friction must be >= 0");
  const MaterialParams saved = world.params().material;
  MaterialParams m = saved;
  m.friction = p.friction;
  if (p.local_damping >= 0) m.local_damping = p.local_damping;
  world.set_material(m);
  const double dt = world.stable_time_step(p.time_step_safety);
  CompactionResult r;
  double e_prev = void_ratio();
  int quiet = 0;
  // A chunk of steps; updates e_prev, quiet and the balance.
  auto chunk = [&] {
    before_chunk();
    for (std::uint64_t k = 0; k < p.check_every; ++k) world.step(dt);
    r.cycles += p.check_every;
    const double e = void_ratio();
    r.unbalanced = world.unbalanced_force_ratio();
    quiet = std::abs(e - e_prev) < p.settle_change ? quiet + 1 : 0;
    e_prev = e;
    r.balanced = r.unbalanced < p.max_unbalanced;
    return e;
  };
  // Stage 1: compaction, until the void ratio settles (DESIGN.md 7: "until
  // the planar void ratio settles within 0.02 of the target"), or falls to
  // the bottom of that band (denser would be out of it). Stopping as soon as
  // it first reaches the target, as this did before, stopped a ring that
  // the boundary compacts from outside in with its core still loose: in the
  // study's 2000-grain ring 36 % of the grains within 20 mm of the centre
  // had no contact when bonded, and 16 of the 36 at the drilled face no
  // bond (dem_adapter/README.md).
  while (r.cycles < p.max_cycles) {
    const double e = chunk();
    if (e <= p.target_void_ratio - p.tolerance) {
      r.reached_target = true;
      break;
    }
    if ((quiet >= 3 && r.balanced) || quiet >= 20) break;
  }
  r.compaction_cycles = r.cycles;
  r.compaction_void_ratio = e_prev;
  // Stage 2: locking.
  for (std::size_t i = 0; i < world.size(); ++i) world.set_velocity(world.ids()[i], {0, 0}, 0);
  m.friction = p.lock_friction >= 0 ? p.lock_friction : saved.friction;
  if (p.lock_local_damping >= 0) m.local_damping = p.lock_local_damping;
  world.set_material(m);
  quiet = 0;
  while (r.cycles < p.max_cycles) {
    (void)chunk();
    if ((quiet >= 3 && r.balanced) || quiet >= 20) {
      r.settled = true;
      break;
    }
  }
  r.kinetic_energy = world.kinetic_energy();
  // Rattlers (grains caged without contacts) keep the speed of their last
  // knock: nothing damps a free flight. Left moving, they hit the bonded
  // assembly or fly into a drilled cavity; the specimen is handed over at rest.
  for (std::size_t i = 0; i < world.size(); ++i) world.set_velocity(world.ids()[i], {0, 0}, 0);
  world.set_material(saved);
  r.void_ratio = e_prev;
  r.within_tolerance = std::abs(r.void_ratio - p.target_void_ratio) <= p.tolerance;
  return r;
}

}  // namespace

std::vector<Shape> draw_grains(const PlacementParams& p) {
  check_placement(p);
  std::mt19937_64 rng(p.seed);
  std::vector<double> d(p.count);
  for (auto& v : d) v = p.sizes.diameter_min + (p.sizes.diameter_max - p.sizes.diameter_min) * uniform01(rng);
  std::stable_sort(d.begin(), d.end(), [](double a, double b) { return a > b; });
  std::vector<Shape> shapes;
  shapes.reserve(d.size());
  for (double v : d) shapes.push_back(p.sizes.sides == 0 ? Shape::disc(v) : Shape::regular_polygon(p.sizes.sides, v));
  return shapes;
}

Placement place_in_disc(const PlacementParams& p, Vec2 centre) {
  const std::vector<Shape> shapes = draw_grains(p);
  // Positions from a stream of their own, so that the sizes do not depend on the region.
  std::mt19937_64 rng(p.seed ^ 0x9e3779b97f4a7c15ull);
  Placement out;
  out.centre = centre;
  out.radius = std::sqrt(circle_area(shapes) / p.placement_fraction / kPi);
  const double radius = out.radius;
  auto sample = [&](double r) {
    const double rr = (radius - r) * std::sqrt(uniform01(rng));
    const double a = 2 * kPi * uniform01(rng);
    return Vec2{centre.x + rr * std::cos(a), centre.y + rr * std::sin(a)};
  };
  return place(p, out, centre.x - radius, centre.y - radius, 2 * radius, 2 * radius, rng, shapes, sample);
}

Placement place_in_rectangle(const PlacementParams& p, double aspect, Vec2 lower_left) {
  if (!(aspect > 0)) throw std::invalid_argument("placement: aspect must be > 0");
  const std::vector<Shape> shapes = draw_grains(p);
  std::mt19937_64 rng(p.seed ^ 0x9e3779b97f4a7c15ull);
  Placement out;
  out.lower_left = lower_left;
  out.width = std::sqrt(circle_area(shapes) / p.placement_fraction / aspect);
  out.height = aspect * out.width;
  const double w = out.width, h = out.height;
  auto sample = [&](double r) {
    const double x = lower_left.x + r + (w - 2 * r) * uniform01(rng);
    const double y = lower_left.y + r + (h - 2 * r) * uniform01(rng);
    return Vec2{x, y};
  };
  return place(p, out, lower_left.x, lower_left.y, w, h, rng, shapes, sample);
}

std::vector<std::uint32_t> add_grains(World& world, const Placement& placement) {
  const auto& grains = placement.grains;
  // Numbered along space: row by row (up y) of square blocks two largest
  // diameters wide, each row along x, in placement order within a block.
  // Neighbours then have near indices, and a range of indices is a band of
  // the specimen, so the World's threads each keep to their own share of
  // memory. Each grain's rank key is its place in the placement, so the
  // stepping is the same, to the bit, as with the grains numbered in
  // placement order (World's header, "Determinism").
  double block = 0;
  for (const auto& g : grains) block = std::max(block, 4 * g.shape.bounding_radius());
  std::vector<std::pair<double, double>> key(grains.size());
  for (std::size_t k = 0; k < grains.size(); ++k)
    key[k] = {std::floor(grains[k].pose.y / block), std::floor(grains[k].pose.x / block)};
  std::vector<std::size_t> order(grains.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  // The keys are the ids placement order would give: after those of the
  // grains already there (their ids by default, or an earlier placement's).
  const std::uint64_t base = world.next_id();
  std::vector<std::uint32_t> ids(grains.size());
  for (std::size_t k : order) ids[k] = world.add_grain(grains[k].shape, grains[k].pose, {}, 0, base + k);
  return ids;
}

// ---- rectangle ---------------------------------------------------------------------

RectangleWalls add_rectangle_walls(World& world, Vec2 lower_left, double width, double height, double stress,
                                   double max_speed) {
  auto make = [&](Vec2 point, Vec2 normal, double length) {
    Wall w;
    w.point = point;
    w.normal = normal;
    w.length = length;
    w.mode = WallMode::servo;
    w.target_stress = stress;
    w.max_speed = max_speed;
    return world.add_wall(w);
  };
  RectangleWalls r;
  r.index[0] = make(lower_left, {1, 0}, height);
  r.index[1] = make({lower_left.x + width, lower_left.y}, {-1, 0}, height);
  r.index[2] = make(lower_left, {0, 1}, width);
  r.index[3] = make({lower_left.x, lower_left.y + height}, {0, -1}, width);
  return r;
}

double rectangle_width(const World& world, const RectangleWalls& walls) {
  const Wall& l = world.wall(walls.index[0]);
  return dot(world.wall(walls.index[1]).point - l.point, l.normal);
}

double rectangle_height(const World& world, const RectangleWalls& walls) {
  const Wall& b = world.wall(walls.index[2]);
  return dot(world.wall(walls.index[3]).point - b.point, b.normal);
}

double rectangle_void_ratio(const World& world, const RectangleWalls& walls) {
  const double s = solid_area(world);
  return (rectangle_width(world, walls) * rectangle_height(world, walls) - s) / s;
}

CompactionResult compact_rectangle(World& world, const RectangleWalls& walls, const CompactionParams& p) {
  for (std::size_t i : walls.index) {
    Wall& w = world.wall(i);
    w.mode = WallMode::servo;
    w.target_stress = p.stress;
    w.max_speed = p.wall_max_speed;
  }
  auto lengths = [&] {
    const double w = rectangle_width(world, walls), h = rectangle_height(world, walls);
    world.wall(walls.index[0]).length = h;
    world.wall(walls.index[1]).length = h;
    world.wall(walls.index[2]).length = w;
    world.wall(walls.index[3]).length = w;
  };
  // While the walls close in at their speed cap (the loose start), equal caps
  // would shrink both sides by the same amount, and the shorter one would
  // jam first: the specimen would come out narrower than the placement's
  // aspect. The caps are in proportion to the sides instead, so that the
  // rectangle shrinks about its centre keeping its aspect.
  auto lengths_and_caps = [&] {
    lengths();
    const double w = rectangle_width(world, walls), h = rectangle_height(world, walls);
    const double side_x = w >= h ? 1.0 : w / h, side_y = h >= w ? 1.0 : h / w;
    world.wall(walls.index[0]).max_speed = p.wall_max_speed * side_x;
    world.wall(walls.index[1]).max_speed = p.wall_max_speed * side_x;
    world.wall(walls.index[2]).max_speed = p.wall_max_speed * side_y;
    world.wall(walls.index[3]).max_speed = p.wall_max_speed * side_y;
  };
  CompactionResult r =
      run_compaction(world, p, lengths_and_caps, [&] { return rectangle_void_ratio(world, walls); });
  lengths();
  for (std::size_t i : walls.index) world.wall(i).max_speed = p.wall_max_speed;
  r.width = rectangle_width(world, walls);
  r.height = rectangle_height(world, walls);
  r.area = r.width * r.height;
  double s = 0;
  for (std::size_t i : walls.index) s += world.wall_stress(i);
  r.boundary_stress = 0.25 * s;
  return r;
}

// ---- ring -------------------------------------------------------------------------------

RingBoundary::RingBoundary(Vec2 centre, double sector_width) : centre_(centre), sector_width_(sector_width) {
  if (!(sector_width > 0)) throw std::invalid_argument("ring boundary: sector width must be > 0");
}

void RingBoundary::save(archive::Writer& out) const {
  out(centre_);
  out(sector_width_);
  out(sectors_);
  out(prefer_touching_);
  out(balanced_);
  out(ids_);
  out(share_);
}

RingBoundary RingBoundary::load(archive::Reader& in) {
  Vec2 centre;
  double width = 0;
  in(centre);
  in(width);
  RingBoundary b(centre, width);
  in(b.sectors_);
  in(b.prefer_touching_);
  in(b.balanced_);
  in(b.ids_);
  in(b.share_);
  if (b.ids_.size() != b.share_.size())
    throw archive::Error(in.path().string() + ": a ring boundary with " + std::to_string(b.ids_.size()) +
                         " grains and " + std::to_string(b.share_.size()) + " shares");
  return b;
}

namespace {
// Entry of `id` in ascending `ids`, or -1.
std::ptrdiff_t entry_of(std::span<const std::uint32_t> ids, std::uint32_t id) {
  const auto it = std::lower_bound(ids.begin(), ids.end(), id);
  return it != ids.end() && *it == id ? it - ids.begin() : -1;
}
}  // namespace

const RingGrains& RingBoundary::view(const World& world, bool with_touching) const {
  const std::size_t n = world.size();
  reach_.resize(n);
  half_size_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    reach_[i] = world.shape(i).bounding_radius();
    half_size_[i] = 0.5 * world.shape(i).equivalent_diameter();
  }
  touching_.assign(with_touching ? n : 0, 0);
  if (with_touching)
    for (const Contact& c : world.contacts()) {
      touching_[world.index_of(c.a)] = 1;
      touching_[world.index_of(c.b)] = 1;
    }
  view_ = {world.ids(), world.x(), world.y(), reach_, half_size_, touching_};
  return view_;
}

void RingBoundary::detect(const World& world) { detect(view(world, prefer_touching_)); }

void RingBoundary::detect(const RingGrains& g) {
  ids_.clear();
  share_.clear();
  const std::size_t n = g.id.size();
  if (n == 0) return;
  double r_out = 0;
  for (std::size_t i = 0; i < n; ++i)
    r_out = std::max(r_out, std::hypot(g.x[i] - centre_.x, g.y[i] - centre_.y) + g.reach[i]);
  sectors_ = std::max(8, static_cast<int>(std::lround(2 * kPi * r_out / sector_width_)));
  const bool prefer = prefer_touching_ && g.touching.size() == n;
  // Per sector: the outermost (touching) grain, else the outermost grain. A
  // loose grain lying outside the assembly is left unloaded: loaded, it
  // would cross the gap at an ever higher speed and hit the assembly (with
  // bonds, hard enough to break them).
  const auto ns = static_cast<std::size_t>(sectors_);
  // Member buffers, reassigned: a steady run's re-detections do not allocate.
  auto& best = best_;
  auto& best_loose = best_loose_;
  auto& best_r = best_r_;
  auto& best_loose_r = best_loose_r_;
  best.assign(ns, -1);
  best_loose.assign(ns, -1);
  best_r.assign(ns, -1);
  best_loose_r.assign(ns, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = g.x[i] - centre_.x, dy = g.y[i] - centre_.y;
    const double r = std::hypot(dx, dy);
    double a = std::atan2(dy, dx);
    if (a < 0) a += 2 * kPi;
    const auto s = std::min(ns - 1, static_cast<std::size_t>(a / (2 * kPi) * sectors_));
    const bool touching = !prefer || g.touching[i];
    auto& b = touching ? best : best_loose;
    auto& br = touching ? best_r : best_loose_r;
    if (r > br[s]) {
      br[s] = r;
      b[s] = static_cast<std::int64_t>(i);
    }
  }
  for (std::size_t s = 0; s < ns; ++s)
    if (best[s] < 0) {
      best[s] = best_loose[s];
      best_r[s] = best_loose_r[s];
    }
  const double dtheta = 2 * kPi / sectors_;
  for (std::size_t s = 0; s < best.size(); ++s) {
    if (best[s] < 0) continue;
    const auto i = static_cast<std::size_t>(best[s]);
    ids_.push_back(g.id[i]);
    share_.push_back(dtheta * (best_r[s] + g.half_size[i]));
  }
}

void RingBoundary::apply(World& world, double stress) const {
  auto fx = world.fx_ext();
  auto fy = world.fy_ext();
  forces(view(world, false), stress, world.params().depth, fx, fy);
}

void RingBoundary::forces(const RingGrains& g, double stress, double depth, std::span<double> fx,
                          std::span<double> fy) const {
  std::fill(fx.begin(), fx.end(), 0.0);
  std::fill(fy.begin(), fy.end(), 0.0);
  double sum_x = 0, sum_y = 0;
  std::size_t loaded = 0;
  for (std::size_t k = 0; k < ids_.size(); ++k) {
    const std::ptrdiff_t e = entry_of(g.id, ids_[k]);
    if (e < 0) continue;
    const auto i = static_cast<std::size_t>(e);
    const Vec2 d{g.x[i] - centre_.x, g.y[i] - centre_.y};
    const double r = norm(d);
    if (!(r > 0)) continue;
    const double f = stress * share_[k] * depth;
    fx[i] = -f * d.x / r;
    fy[i] = -f * d.y / r;
    sum_x += fx[i];
    sum_y += fy[i];
    ++loaded;
  }
  // Balanced (see the header): each loaded grain gives back an equal part
  // of the resultant.
  if (!balanced_ || loaded == 0) return;
  const double bx = sum_x / static_cast<double>(loaded), by = sum_y / static_cast<double>(loaded);
  // The loaded grains are those with a load (the arrays were zeroed above).
  for (std::size_t i = 0; i < fx.size(); ++i) {
    if (fx[i] == 0 && fy[i] == 0) continue;
    fx[i] -= bx;
    fy[i] -= by;
  }
}

double RingBoundary::area(const World& world) const { return area(view(world, false)); }

double RingBoundary::area(const RingGrains& g) const {
  // The shoelace sum over the outer points as they come (no buffer: the
  // status of every exchange asks for it), closed by the last-to-first term.
  std::size_t count = 0;
  Vec2 first, prev;
  double a2 = 0;
  for (std::uint32_t gid : ids_) {
    const std::ptrdiff_t e = entry_of(g.id, gid);
    if (e < 0) continue;
    const auto i = static_cast<std::size_t>(e);
    const Vec2 d{g.x[i] - centre_.x, g.y[i] - centre_.y};
    const double r = norm(d);
    if (!(r > 0)) continue;
    const Vec2 p = centre_ + ((r + g.half_size[i]) / r) * d;
    if (count == 0) {
      first = p;
    } else {
      a2 += cross(prev - centre_, p - centre_);
    }
    prev = p;
    ++count;
  }
  if (count < 3) return 0;
  a2 += cross(prev - centre_, first - centre_);
  return 0.5 * a2;
}

double RingBoundary::total_share() const {
  double s = 0;
  for (double v : share_) s += v;
  return s;
}

std::size_t limit_load_speed(World& world, const LoadParts& p, std::span<const std::size_t> loaded, double speed) {
  if (!(speed > 0) || !std::isfinite(speed))
    throw std::invalid_argument("load speed limit: the speed must be > 0 m/s, not " + std::to_string(speed));
  const std::size_t n = world.size();
  if (p.boundary_fx.size() < n || p.boundary_fy.size() < n || p.other_fx.size() < n || p.other_fy.size() < n)
    throw std::invalid_argument("load speed limit: load parts for fewer grains than the world's " + std::to_string(n));
  auto fx = world.fx_ext();
  auto fy = world.fy_ext();
  const auto vx = world.vx(), vy = world.vy(), omega = world.omega();
  std::size_t unloaded = 0;
  for (const std::size_t i : loaded) {
    if (i >= n) throw std::invalid_argument("load speed limit: grain index " + std::to_string(i) + " out of range");
    const double bx = p.boundary_fx[i], by = p.boundary_fy[i];
    // Only a load that drives its grain (v . f > 0) is withheld: one that
    // brakes it stays, so a grain thrown back by its own contacts' energy
    // when unloaded is loaded again at once (without this, at a limit below
    // that throw, F / sqrt(k m), the unloading spread over the whole ring).
    const bool driven = vx[i] * bx + vy[i] * by > 0;
    const double surface = std::hypot(vx[i], vy[i]) + std::abs(omega[i]) * world.shape(i).bounding_radius();
    const bool outruns = driven && surface > speed;
    fx[i] = outruns ? p.other_fx[i] : bx + p.other_fx[i];
    fy[i] = outruns ? p.other_fy[i] : by + p.other_fy[i];
    unloaded += outruns ? 1 : 0;
  }
  return unloaded;
}

double ring_void_ratio(const World& world, const RingBoundary& boundary) {
  const double s = solid_area(world);
  return (boundary.area(world) - s) / s;
}

CompactionResult compact_ring(World& world, RingBoundary& boundary, const CompactionParams& p) {
  auto reload = [&] {
    boundary.detect(world);
    boundary.apply(world, p.stress);
  };
  // The compaction loads unbalanced: their resultant holds the loose
  // assembly about the centre, where the cavity will be drilled. The
  // caller's choice applies once it is compacted.
  const bool balanced = boundary.balanced();
  boundary.set_balanced(false);
  reload();
  boundary.set_prefer_touching(false);
  CompactionResult r = run_compaction(world, p, reload, [&] { return ring_void_ratio(world, boundary); });
  // The assembly is at rest and dense: from now on a loose grain outside it is left unloaded.
  boundary.set_prefer_touching(true);
  boundary.set_balanced(balanced);
  reload();
  r.void_ratio = ring_void_ratio(world, boundary);
  r.within_tolerance = std::abs(r.void_ratio - p.target_void_ratio) <= p.tolerance;
  r.area = boundary.area(world);
  r.radius = std::sqrt(r.area / kPi);
  r.boundary_stress = p.stress;
  return r;
}

RingOutline ring_outline(const World& world, Vec2 centre, int sectors) {
  // A multiple of 4, so that the four quadrants are classified alike.
  if (sectors < 8 || sectors % 4 != 0) throw std::invalid_argument("ring outline: the sector count must be a multiple of 4");
  if (world.size() == 0) throw std::invalid_argument("ring outline: no grains");
  const auto ns = static_cast<std::size_t>(sectors);
  std::vector<double> reach(ns, 0.0);
  const auto sector_of = [&](Vec2 d) {
    const double a = std::atan2(d.y, d.x) + kPi;  // 0 .. 2 pi
    return std::min(ns - 1, static_cast<std::size_t>(a / (2 * kPi) * sectors));
  };
  const auto take = [&](Vec2 p) {
    const Vec2 d = p - centre;
    auto& r = reach[sector_of(d)];
    r = std::max(r, norm(d));
  };
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Shape& s = world.shape(i);
    if (!s.is_disc()) {
      for (const Vec2& v : world.world_vertices(i)) take(v);
      continue;
    }
    const Vec2 c{world.x()[i], world.y()[i]};
    const Vec2 d = c - centre;
    const double l = norm(d);
    take(l > 0 ? c + (s.radius() / l) * d : c + Vec2{s.radius(), 0});
  }
  RingOutline o;
  o.reach_min = std::numeric_limits<double>::max();
  double diag = 0, axis = 0;
  int held = 0, n_diag = 0, n_axis = 0;
  for (std::size_t k = 0; k < ns; ++k) {
    if (!(reach[k] > 0)) continue;
    ++held;
    o.reach_min = std::min(o.reach_min, reach[k]);
    o.reach_max = std::max(o.reach_max, reach[k]);
    const double mid_deg = -180.0 + (static_cast<double>(k) + 0.5) * 360.0 / sectors;
    // Half-open bounds between sector middles: no middle lies on one.
    const double m = std::fmod(mid_deg + 360.0, 90.0);  // 0 .. 90 from the last axis
    if (std::abs(m - 45.0) < 12.5) {
      diag += reach[k];
      ++n_diag;
    } else if (m < 12.5 || m > 77.5) {
      axis += reach[k];
      ++n_axis;
    }
  }
  if (held == 0) throw std::invalid_argument("ring outline: no grain reaches out of the centre");
  if (n_diag == 0 || n_axis == 0)
    throw std::invalid_argument("ring outline: " + std::to_string(sectors) +
                                " sectors leave no sector near an axis or a diagonal");
  o.fourfold = (diag / n_diag) / (axis / n_axis);
  return o;
}

std::vector<std::uint32_t> remove_inside(World& world, Vec2 centre, double radius) {
  std::vector<std::uint32_t> gone;
  for (std::size_t i = 0; i < world.size(); ++i)
    if (std::hypot(world.x()[i] - centre.x, world.y()[i] - centre.y) < radius) gone.push_back(world.ids()[i]);
  for (std::uint32_t gid : gone) world.remove(gid);
  return gone;
}

std::vector<std::uint32_t> remove_loose_at_face(World& world, Vec2 centre, double radius, double reach) {
  // One pass is enough: a grain without a bond takes none with it.
  std::vector<char> held(world.size(), 0);
  for (const Contact& c : world.contacts())
    if (c.bonded) held[world.index_of(c.a)] = held[world.index_of(c.b)] = 1;
  std::vector<std::uint32_t> gone;
  const double r = radius + reach;
  for (std::size_t i = 0; i < world.size(); ++i)
    if (!held[i] && std::hypot(world.x()[i] - centre.x, world.y()[i] - centre.y) < r) gone.push_back(world.ids()[i]);
  for (std::uint32_t gid : gone) world.remove(gid);
  return gone;
}

}  // namespace bdl::dem
