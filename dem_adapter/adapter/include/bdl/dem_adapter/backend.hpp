// bdl::dem_adapter::Backend — the seam between the dem_adapter process and a
// DEM engine (the native polygon DEM now, LIGGGHTS later).
//
// Plain structs, SI throughout (m, s, kg, N, Pa, rad); no protocol types: the
// Service converts the wire messages to and from these. Forces and
// stiffnesses are for the whole out-of-plane depth.
//
// The order of calls is configure, prepare, then any number of run / state /
// remove / status. configure may be called again (it discards the specimen);
// prepare builds a fresh specimen each time. A call out of order throws
// BadState; a value the backend refuses throws std::invalid_argument. Both
// carry a message meant for the user.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "bdl/protocol/archive.hpp"

namespace bdl::dem_adapter {

// A call made out of order (e.g. run before prepare).
class BadState : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Point {
  double x = 0, y = 0;  // m
};

enum class ShapeKind { polygon, vertices, circle };

struct ParticleSpec {
  ShapeKind kind = ShapeKind::polygon;
  int sides = 8;                 // polygon: regular n-gon
  std::vector<Point> vertices;   // vertices: body frame, counter-clockwise, convex
  double diameter_min = 2.14e-3; // m, circumscribed-circle diameter, uniform by number
  double diameter_max = 3.56e-3; // m
  std::size_t count = 2000;
};

// How an intact bond acts (bdl/dem/world.hpp, dem::BondModel).
enum class BondModel { contact, beam };
// What an intact bond's shear strength is (dem::BondShearLaw).
enum class BondShearLaw { constant, mohr_coulomb };

struct BondSpec {
  double tensile_strength = 50;  // N
  double shear_strength = 50;    // N (under no compression)
  BondModel model = BondModel::contact;
  BondShearLaw shear_law = BondShearLaw::constant;
};

struct Config {
  double depth = 1.0;               // m
  double density = 3000;            // kg/m^3
  double normal_stiffness = 2.0e8;  // N/m
  double shear_stiffness = 2.0e8;   // N/m
  double friction = 0.6;
  double local_damping = 0.1;
  double time_step_safety = 0.2;    // dt_dem0 = safety * sqrt(m_min / max(k_n, k_s))
  std::optional<BondSpec> bond;     // none: prepare cannot bond
  ParticleSpec particles;
  std::uint64_t seed = 42;
  int threads = 1;
  Point gravity;                    // m/s^2, on every grain
  // kg/m^3; > 0: a fluid at rest surrounds the grains, which then feel
  // gravity times (1 - fluid_density / density) (buoyancy; the lattice has
  // no hydrostatic pressure gradient to supply it).
  double fluid_density = 0;
  // The liggghts backend's input script (its text) and log; native ignores them.
  std::string script, script_name, log_path;
};

struct Configured {
  std::size_t grains = 0;
  double dt_dem0 = 0;     // s
  double mass_min = 0;    // kg
  double solid_area = 0;  // m^2
};

enum class SpecimenKind { ring, rectangle, layout };

// Grains at given places: entry k of every vector is grain k (layout).
struct Layout {
  std::vector<double> x, y, angle;  // m, m, rad (angle empty = all 0)
  std::vector<double> diameter;     // m, circumscribed
  bool has_container = false;       // fixed walls on the four sides of the box
  double x_min = 0, y_min = 0, x_max = 0, y_max = 0;  // m
  bool fixed = false;               // the grains never move
};

struct PrepareSpec {
  SpecimenKind kind = SpecimenKind::ring;
  double outer_radius = 0.060;     // m, ring (the reached radius is reported)
  double cavity_diameter = 0.020;  // m, ring
  bool balanced_load = false;      // ring, after compaction: dem::RingBoundary::set_balanced
  bool drill_loose = false;        // ring, drilling: also the bondless grains at the face (needs bonds)
  double width = 0.05, height = 0.1;  // m, rectangle: the aspect of the placement region
  double compaction_stress = 12.5e3;  // Pa
  double compaction_friction = 0.0;
  double compaction_local_damping = -1;  // while compacting and locking; < 0: the material's
  double target_void_ratio = 0.20;
  std::uint64_t max_cycles = 2000000;
  bool bond = false;   // bond every contact after compaction
  bool drill = false;  // ring: remove the grains centred inside the cavity
  Layout layout;       // layout: no compaction, bonding or drilling
};

struct Prepared {
  std::size_t grains = 0;  // after drilling
  double void_ratio = 0;
  double radius = 0;              // m, ring: radius of the disc of the reached area
  // Ring, once compacted: the farthest grain point per 10-degree sector, its
  // least and largest (m), and the diagonals' mean over the axes' (1: round;
  // bdl::dem::ring_outline).
  double outline_reach_min = 0, outline_reach_max = 0, outline_fourfold = 0;
  double width = 0, height = 0;   // m, rectangle
  std::uint64_t cycles = 0;
  double wall_time = 0;           // s
  bool settled = false;
  bool within_tolerance = false;
  std::size_t bonds = 0;         // created
  std::size_t bonds_intact = 0;  // after drilling
  std::size_t drilled_loose = 0;  // of the drilled, the loose grains at the face (drill_loose)
  std::size_t drilled = 0;
  double dt_dem0 = 0;             // s
};

enum class WallMode { fixed, velocity, servo };

struct WallLoad {
  WallMode mode = WallMode::fixed;
  double velocity = 0;       // m/s along the wall normal, towards the grains
  double target_stress = 0;  // Pa, servo
  double friction = -1;      // Coulomb coefficient against grains; < 0: the material's
};

enum class LoadKind { none, ring_stress, walls };

struct Load {
  LoadKind kind = LoadKind::none;
  double stress = 0;            // Pa, ring_stress
  // m/s, ring_stress, an extension (0 = none, DESIGN.md 7): a boundary grain
  // that its load drives and whose surface moves faster than this is not
  // loaded until it is slower (dem::limit_load_speed).
  double boundary_speed_limit = 0;
  std::vector<WallLoad> walls;  // walls: left, right, bottom, top
};

enum class BreakType { tensile, shear };

struct BondBreakEvent {
  std::uint64_t cycle = 0;
  std::uint32_t grain = 0;  // the lower id of the pair
  double x = 0, y = 0;      // m
  BreakType type = BreakType::tensile;
};

struct Status {
  std::uint64_t cycle = 0;
  double time = 0;            // s
  double kinetic_energy = 0;  // J
  double sxx = 0, syy = 0, sxy = 0, mean_stress = 0;  // Pa, compression positive
  std::size_t bonds_intact = 0, bonds_broken_tensile = 0, bonds_broken_shear = 0;
  double r_tensile = 0, r_shear = 0;  // m, 0 while none broke
  std::size_t grains = 0;
  std::vector<BondBreakEvent> events;  // since the previous status()
  double area = 0;       // m^2, the stress's area
  double time_step = 0;  // s, of the last run
  // Grain-cycles in which Load::boundary_speed_limit left a boundary grain
  // unloaded, since the previous status().
  std::uint64_t boundary_unloaded = 0;
};

// A grain's shape for the fluid side: a disc or a convex polygon.
struct GrainShape {
  std::uint32_t id = 0;
  double radius = 0;            // m, a disc when > 0
  std::vector<Point> vertices;  // m, body frame about the centroid, counter-clockwise
};

struct State {
  std::uint64_t cycle = 0;
  double time = 0;
  std::vector<std::uint32_t> id;
  std::vector<double> x, y, angle, vx, vy, omega, broken_bond_fraction;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual const char* name() const = 0;

  virtual Configured configure(const Config& config) = 0;
  virtual Prepared prepare(const PrepareSpec& spec) = 0;
  // Advances `cycles` DEM steps of `time_step` (0: dt_dem0) under `load`;
  // cycles = 0 changes nothing (the load is not applied).
  virtual void run(std::uint64_t cycles, const Load& load, double time_step) = 0;
  // Fills `out` (reused, so that steady queries do not reallocate).
  virtual void state(State& out) const = 0;
  // Each live grain's outline in the lab frame, ascending id: polygon k is
  // points[offset[k] .. offset[k + 1]); a disc has none and radius[k] > 0.
  virtual void outlines(std::vector<std::uint32_t>& offset, std::vector<Point>& points,
                        std::vector<double>& radius) const = 0;
  // Throws std::invalid_argument, removing nothing, if an id is unknown.
  virtual void remove(const std::vector<std::uint32_t>& ids) = 0;
  // The diagnostics now; hands over the bond-break events since the last call.
  virtual Status status() = 0;

  // ---- coupling ---------------------------------------------------------
  // Every live grain's shape, ascending id (registered once with the LBM).
  virtual void shapes(std::vector<GrainShape>& out) const = 0;
  // Hydrodynamic force (N) and torque (N m) on each grain, whole depth, in
  // the order of the last state(); held over the following run() calls
  // until set again. remove() clears them.
  virtual void set_hydro(std::span<const double> fx, std::span<const double> fy, std::span<const double> torque) = 0;

  // ---- checkpoints ------------------------------------------------------
  // The specimen's whole state (after prepare), so that a backend configured
  // the same way and given it by load() runs on as this one would have.
  // load() replaces prepare() and answers grains, dt_dem0, cycles and
  // bonds_intact (the preparation's other figures are the caller's to keep);
  // its Status events start after those handed out before the save. An engine that cannot throws BadState (the default).
  virtual void save(archive::Writer& out) const {
    (void)out;
    throw BadState(std::string("dem_adapter: the ") + name() + " backend cannot write checkpoints");
  }
  virtual Prepared load(archive::Reader& in) {
    (void)in;
    throw BadState(std::string("dem_adapter: the ") + name() + " backend cannot read checkpoints");
  }
};

}  // namespace bdl::dem_adapter
