// bdl::dem specimen preparation: random placement of grains, compaction by
// the specimen boundary to a planar void ratio, drilling of the cavity.
//
// Units: SI (m, Pa, N). The planar void ratio is void area / solid area of
// the region the specimen boundary encloses.
//
// Randomness: every choice comes from std::mt19937_64 seeded with `seed`,
// turned into doubles by taking the top 53 bits (so the same seed gives the
// same specimen with any standard library).
//
// Rectangle (biaxial, ucs): grains are placed in a width x height rectangle;
// four servo walls on its sides hold the compaction stress while the
// specimen is compacted.
//
// Ring (sand production): grains are placed in a disc; its boundary is loaded
// through the boundary grains: the outermost grain (largest centroid distance
// from the centre) of each angular sector, sectors about one mean diameter
// wide, gets the force sigma * (its share of the boundary length) * depth
// towards the centre, the share being the sector angle times the grain's
// outer radius (centroid distance + equivalent radius). The boundary grains
// are detected again every `CompactionParams::check_every` cycles. The
// specimen's area is that of the polygon through the boundary grains' outer
// points (centroid pushed out by the equivalent radius), in sector order.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bdl/dem/geometry.hpp"
#include "bdl/dem/world.hpp"

namespace bdl::dem {

struct GrainSizes {
  int sides = 8;                  // regular n-gon; 0 = disc
  double diameter_min = 2.14e-3;  // m, circumscribed diameter, drawn uniform by number
  double diameter_max = 3.56e-3;  // m
};

struct PlacementParams {
  std::size_t count = 2000;
  GrainSizes sizes;
  std::uint64_t seed = 42;
  // The region is sized so that the grains' bounding circles cover this
  // fraction of it (random sequential placement jams near 0.55).
  double placement_fraction = 0.45;
  std::size_t max_attempts_per_grain = 100000;
};

struct PlacedGrain {
  Shape shape;
  Pose pose;
};

struct Placement {
  std::vector<PlacedGrain> grains;  // no two bounding circles overlap
  double solid_area = 0;            // m^2, sum of the grain areas
  // Region used: disc of `radius` about `centre`, or the rectangle
  // [lower_left, lower_left + (width, height)].
  Vec2 centre, lower_left;
  double radius = 0, width = 0, height = 0;
};

// The grains' shapes, largest first (drawn from the seed). Throws
// std::invalid_argument for a bad size range or count.
std::vector<Shape> draw_grains(const PlacementParams& params);
// Random placement in a disc about `centre`, its radius from the fraction.
Placement place_in_disc(const PlacementParams& params, Vec2 centre);
// Random placement in a rectangle of the given aspect (height / width) whose
// lower left corner is `lower_left`, its size from the fraction.
Placement place_in_rectangle(const PlacementParams& params, double aspect, Vec2 lower_left);
// Adds the placed grains to the world (at rest), numbered along space, and
// returns their ids in placement order (ids[k] is placement grain k). Their
// rank keys keep the placement order, after the grains already there (keys
// from their ids, World's default).
std::vector<std::uint32_t> add_grains(World& world, const Placement& placement);

// Compaction runs in two stages, both under `stress`, in chunks of
// `check_every` cycles:
//  1. compaction with `friction` (and `local_damping`) until the void ratio
//     has stopped changing (the densest this friction and stress give:
//     settled as below), or has fallen to `target_void_ratio - tolerance`;
//  2. locking: every grain is stopped (velocities set to zero), the friction
//     becomes `lock_friction` and the assembly settles: the void ratio
//     changed by less than settle_change over each of the last three check
//     intervals and the unbalanced force ratio
//     (World::unbalanced_force_ratio) is below max_unbalanced; or the void
//     ratio has stayed that still for twenty intervals whatever the balance.
//     Then every grain is stopped again: the rattlers (caged grains without
//     contacts) keep the speed of their last knock, as nothing damps a free
//     flight, and would hit the bonded assembly or fly into the cavity.
// Why: frictionless polygons compact densely but never come to rest (the
// area/chord contact law is not conservative, see the README), and a
// frictional compaction of a large assembly jams loose in its outer layer;
// compacting frictionless until the void ratio settles and then locking
// the structure with friction gives a dense, even packing at rest. The material
// (friction, damping) is restored at the end.
struct CompactionParams {
  double stress = 12.5e3;          // Pa, boundary stress
  double friction = 0.0;           // grain friction while compacting (stage 1)
  double target_void_ratio = 0.20; // the void ratio asked for: stage 1 settles, or stops at target - tolerance
  double tolerance = 0.02;         // "near the target": |e - target| <= tolerance
  double local_damping = -1;       // while compacting and locking; < 0: the material's
  double time_step_safety = 0.2;   // dt = safety * sqrt(m_min / k)
  std::uint64_t max_cycles = 2000000;  // both stages together
  std::uint64_t check_every = 500;  // cycles between void ratio checks (and boundary re-detection)
  double settle_change = 1e-3;
  double max_unbalanced = 0.05;
  double wall_max_speed = 0.5;     // m/s, rectangle: the servo walls' speed cap (the longer side's pair)
  double lock_friction = -1;       // grain friction while locking (stage 2); < 0: the material's
  double lock_local_damping = -1;  // local damping while locking; < 0: as in stage 1
};

struct CompactionResult {
  double void_ratio = 0;
  std::uint64_t cycles = 0;
  bool settled = false;           // stage 2 ended settled (not stopped by max_cycles)
  bool reached_target = false;    // stage 1 ended at target - tolerance (not settled at its densest)
  std::uint64_t compaction_cycles = 0;  // cycles of stage 1 (`cycles` counts both stages)
  double compaction_void_ratio = 0;     // at the end of stage 1
  double kinetic_energy = 0;      // J, World::kinetic_energy before the grains are stopped
  bool balanced = false;          // unbalanced force ratio below max_unbalanced at the end
  double unbalanced = 0;          // World::unbalanced_force_ratio at the end
  bool within_tolerance = false;  // |void_ratio - target| <= tolerance
  double width = 0, height = 0;   // m, rectangle: reached size
  double radius = 0;              // m, ring: radius of the disc of the reached area
  double area = 0;                // m^2, reached specimen area
  double boundary_stress = 0;     // Pa, mean of what the boundary applies at the end
};

// ---- rectangle ----------------------------------------------------------------
struct RectangleWalls {
  std::array<std::size_t, 4> index{};  // left, right, bottom, top
};
// Four servo walls on the sides of the rectangle, holding `stress`.
RectangleWalls add_rectangle_walls(World& world, Vec2 lower_left, double width, double height, double stress,
                                   double max_speed = 0.5);
double rectangle_width(const World& world, const RectangleWalls& walls);
double rectangle_height(const World& world, const RectangleWalls& walls);
// (enclosed area - solid area) / solid area.
double rectangle_void_ratio(const World& world, const RectangleWalls& walls);
// Compacts by the walls until the void ratio settles; the walls stay servo
// at `params.stress` afterwards, their lengths kept equal to the current sides.
CompactionResult compact_rectangle(World& world, const RectangleWalls& walls, const CompactionParams& params);

// ---- ring -------------------------------------------------------------------------
// The grains a ring boundary is found among, for engines other than World
// (the LIGGGHTS backend's spheres): entry k of every span is one grain, ids
// ascending.
struct RingGrains {
  std::span<const std::uint32_t> id;
  std::span<const double> x, y;       // m, centroid
  std::span<const double> reach;      // m, bounding radius (how far out the grain reaches)
  std::span<const double> half_size;  // m, half the equivalent diameter (the share's radius)
  std::span<const char> touching;     // 1: touches or is bonded to another grain; empty: not known
};

class RingBoundary {
 public:
  // sector_width (m): arc length of a sector at the boundary, about one mean diameter.
  RingBoundary(Vec2 centre, double sector_width);
  // Finds the outermost grain of each sector; with prefer_touching, the
  // outermost of those touching or bonded to another grain (World::contacts
  // of the last step), the outermost grain only where no grain of the sector
  // touches one.
  void detect(const World& world);
  void detect(const RingGrains& grains);
  // Off on construction and while compact_ring compacts (in a loose or
  // vibrating assembly the outermost grains are often in flight); turned on
  // by compact_ring once the assembly has settled, and left on. A loose
  // grain outside a dense assembly, loaded, would cross the gap ever faster
  // and hit it (hard enough to break bonds).
  void set_prefer_touching(bool on) { prefer_touching_ = on; }
  bool prefer_touching() const { return prefer_touching_; }
  // Balanced (off by default: DESIGN.md's loads are unbalanced): each
  // boundary grain's load less an equal part of the loads' resultant, so that
  // they add up to no net force, as a uniform pressure on a closed boundary
  // does. Unbalanced, the sectors' shares leave
  // a resultant of about one grain's load, which grows as the ring moves off
  // the centre: a spring that rocks the whole ring about the centre (measured:
  // a 500-grain ring 0.13 mm off, swinging with a period of about 1e5 cycles,
  // nearly all of its kinetic energy in a hold, hardly damped).
  // compact_ring compacts unbalanced (the resultant holds the loose assembly
  // about the centre) and leaves the choice as it found it.
  void set_balanced(bool on) { balanced_ = on; }
  bool balanced() const { return balanced_; }
  // Sets the external force of every grain: sigma * share * depth towards the
  // centre for the boundary grains (balanced: less the common part of the
  // resultant), zero for the others (torques untouched).
  void apply(World& world, double stress) const;
  // The same forces (N, for `depth` m) into fx, fy by entry of `grains`;
  // boundary grains no longer among them are skipped.
  void forces(const RingGrains& grains, double stress, double depth, std::span<double> fx,
              std::span<double> fy) const;
  std::span<const std::uint32_t> grains() const { return ids_; }  // boundary grain ids, sector order
  // Area inside the polygon through the boundary grains' outer points (m^2).
  double area(const World& world) const;
  double area(const RingGrains& grains) const;
  double total_share() const;  // m, sum of the shares (about the perimeter)
  Vec2 centre() const { return centre_; }

  // Checkpoints: the boundary as detected last (its grains and shares), so
  // that a run read back loads the same grains until its next detect().
  void save(archive::Writer& out) const;
  static RingBoundary load(archive::Reader& in);

 private:
  // A World seen as RingGrains; the buffers are kept so that re-detection
  // in a steady run does not allocate.
  const RingGrains& view(const World& world, bool with_touching) const;

  Vec2 centre_;
  double sector_width_;
  int sectors_ = 0;
  bool prefer_touching_ = false;
  bool balanced_ = false;
  std::vector<std::uint32_t> ids_;
  // detect()'s per-sector scratch.
  std::vector<std::int64_t> best_, best_loose_;
  std::vector<double> best_r_, best_loose_r_;
  std::vector<double> share_;
  mutable std::vector<double> reach_, half_size_;
  mutable std::vector<char> touching_;
  mutable RingGrains view_;
};

// A speed limit on the ring's load (an extension: DESIGN.md 7 loads the
// boundary grains whatever they do). The load of a boundary grain, sigma *
// share * depth, is some 2e4 times its weight: when the grains in front of
// it give way (its bonds broken, a gap opening), nothing in a force applied
// to one grain stops it, and it is driven in at metres per second, where the
// membrane of a real test would lag and spread the load over its neighbours
// (the rectangle's servo walls are capped likewise, WallSpec::max_speed).
// The same holds for a grain that rolls or slides off its seat: pressed
// onto one neighbour, its load turns it about the contact, and it spins up
// and runs across its load (at B1H20's loaded edge, a grain with a single
// contact reached 1 m/s and 900 rad/s while moving along its load at 0.13
// m/s). So the limit bounds the fastest point of the grain's surface,
// |v| + |omega| r_b, however it moves, but withholds only a load that drives
// its grain (v . f > 0): a load that brakes a grain stays. A grain unloaded
// is thrown back by its compressed contacts at about F / sqrt(k m) (5 cm/s
// for a 17 g grain under 100 N); were that throw's sideways part to keep it
// unloaded, the unloading would spread round the ring. A driven grain
// faster than the limit is not loaded until it is slower again.
struct LoadParts {
  std::span<const double> boundary_fx, boundary_fy;  // N, the boundary's part, by world index
  std::span<const double> other_fx, other_fy;        // N, the rest (the fluid's), by world index
};
// Writes the world's external force of each grain of `loaded` (world
// indices): boundary + other, or other alone where the boundary force f
// drives the grain (v . f > 0) and its surface speed |v| + |omega| *
// bounding radius exceeds `speed` (m/s, > 0). Returns how many grains were
// left unloaded. Throws std::invalid_argument for a speed that
// is not > 0, or parts shorter than the world.
std::size_t limit_load_speed(World& world, const LoadParts& parts, std::span<const std::size_t> loaded, double speed);

double ring_void_ratio(const World& world, const RingBoundary& boundary);
// Compacts by boundary-grain loading until the void ratio settles. The
// boundary's loads stay applied afterwards (they are external forces).
CompactionResult compact_ring(World& world, RingBoundary& boundary, const CompactionParams& params);

// How round a ring specimen is, seen from `centre`: per angular sector of
// 360 / sectors degrees (sector k from -180 + k * 360 / sectors), the
// farthest point of any grain (a vertex, or a disc's edge). DESIGN.md 7's
// local damping acts on each Cartesian component, so it is not rotation
// invariant, and a ring compacted with it is pressed towards a square with
// its corners on the diagonals: `fourfold` measures that.
struct RingOutline {
  double reach_min = 0, reach_max = 0;  // m, over the sectors that hold a grain
  // Mean reach of the sectors whose middle lies less than 12.5 degrees from a
  // diagonal over that of the sectors whose middle lies less than 12.5
  // degrees from an axis (with 36 sectors: the three around each diagonal,
  // the two either side of each axis). 1 for a circle; about 1.3 for an
  // axis-aligned square.
  double fourfold = 0;
};
// Throws std::invalid_argument for no grains, or for a sector count that is
// not a multiple of 4 or leaves either group empty (8, 12 or 16 do).
RingOutline ring_outline(const World& world, Vec2 centre, int sectors = 36);

// Removes the grains whose centroids lie within `radius` of `centre` (the
// cavity) and returns their ids.
std::vector<std::uint32_t> remove_inside(World& world, Vec2 centre, double radius);

// Removes the grains without an intact bond whose centroids lie within
// `radius + reach` of `centre` (the cavity's face, reach about one largest
// diameter) and returns their ids (ascending). After
// drilling, such a grain is loose at the face: kicked by the release of the
// drilled grains' contacts, nothing holds it, and it drifts into the
// cavity in free flight (which local damping does not slow). In a drilled
// specimen it would fall out with the drilling.
std::vector<std::uint32_t> remove_loose_at_face(World& world, Vec2 centre, double radius, double reach);

}  // namespace bdl::dem
