// bdl::dem::World — the native 2D DEM of bdl: convex polygon and disc grains,
// linear contact springs with Coulomb friction, breakable cement bonds (Jiang
// et al. style), rigid line walls (fixed, moving or servo-controlled) and
// explicit central-difference integration.
//
// Units: SI throughout (m, s, kg, N, Pa, rad). The model is 2D with an
// out-of-plane thickness `WorldParams::depth`: masses and moments of inertia
// are area * density * depth, and every force (contact, external, wall) is
// the force on the whole depth, in N; torques in N m. Stiffnesses are N/m for
// the whole depth (the study's 200 MN/m); strengths are N.
//
// Grain arrays are structure of arrays: entry k of every span returned below
// is the same grain, grains in ascending id order (ids are assigned by
// add_grain, start at 0 and are never reused). A span stays valid until the
// next add_grain or remove.
//
// The library knows nothing of the fluid or of the wire: hydrodynamic forces
// come in through the external force arrays, which are held (not cleared) from
// step to step until the caller overwrites them.
//
// Determinism: the same calls with the same inputs give bit-identical states,
// for any `threads`. The arithmetic visits the grains in one order, their
// rank: ascending `order` key (add_grain; by default the id), then id. Every
// pair is taken from its lower-ranked grain, and every sum over pairs or
// grains runs in rank order. So the numbering itself changes nothing: grains
// numbered along space (which is what lets threads keep to their own share
// of memory) with their placement order as keys step exactly as grains
// numbered in placement order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "bdl/dem/geometry.hpp"
#include "bdl/protocol/archive.hpp"

namespace bdl::dem {

struct MaterialParams {
  double density = 3000;             // kg/m^3
  double normal_stiffness = 2.0e8;   // k_n, N/m
  double shear_stiffness = 2.0e8;    // k_s, N/m
  double friction = 0.6;             // Coulomb coefficient between grains (and walls unless a wall says otherwise)
  double local_damping = 0.1;        // Cundall non-viscous damping coefficient, 0..1
  // Viscous contact dashpots, as fractions of the critical damping
  // 2 sqrt(m_eff k) of the contact (0 = none), m_eff the mass the contact
  // meets along the dashpot's direction (both grains' translation and
  // rotation). The shear dashpot acts only while the contact sticks.
  double normal_viscous_damping = 0;
  double shear_viscous_damping = 0;
};

// How a bond acts while it holds (both break the same way, on the tension
// or the |shear force| reaching its strength).
enum class BondModel {
  // DESIGN.md §7 as written: while the grains overlap, the ordinary contact
  // geometry (area/chord) in both directions and an uncapped shear spring;
  // once apart, the anchors' gap along the last normal.
  contact,
  // A short beam between the anchors, overlapping or not: normal and shear
  // springs at the anchors' midpoint along the bonding normal turned with the
  // pair's mean rotation, and a bending moment k_n width^2 / 12 times the
  // grains' relative turn since bonding (width = the smaller grain's
  // equivalent diameter: the 2D parallel bond of Potyondy & Cundall 2004 with
  // radius multiplier 1, without the moment's share in the strength). It does not feed energy into an
  // assembly at rest, as the area/chord law does, and needs no clipping.
  beam,
};

constexpr const char* to_string(BondModel m) { return m == BondModel::beam ? "beam" : "contact"; }

// What an intact bond's shear strength is (either model).
enum class BondShearLaw {
  // DESIGN.md §7 as written: |F_s| > shear_strength breaks it, whatever the
  // normal force. A bond under compression is then weaker in shear than the
  // frictional contact it leaves behind (friction * F_n), and breaking it
  // costs the contact nothing.
  constant,
  // Cohesion plus friction: |F_s| > shear_strength + friction * max(F_n, 0)
  // breaks it, and the shear force then drops to the frictional cap
  // friction * F_n. The bond of Jiang, Yu & Leroueil (2007), which the study
  // names as its model ("the strength of the contact abruptly drops to the
  // residual frictional strength"); also YADE's CohFrict law.
  mohr_coulomb,
};

constexpr const char* to_string(BondShearLaw l) { return l == BondShearLaw::mohr_coulomb ? "mohr_coulomb" : "constant"; }

struct BondParams {
  double tensile_strength = 50;  // N, largest tensile normal force a bond carries
  double shear_strength = 50;    // N, largest |shear force| a bond carries (under no compression)
  BondModel model = BondModel::contact;
  BondShearLaw shear_law = BondShearLaw::constant;
};

struct WorldParams {
  double depth = 1.0;  // m, out-of-plane thickness
  MaterialParams material;
  Vec2 gravity;        // m/s^2
  // Verlet skin of the neighbour list (m); 0 = a tenth of the mean bounding
  // diameter of the grains present at the first build. The list is rebuilt
  // when a grain has moved more than skin/2 since the last build.
  double verlet_skin = 0;
  int threads = 1;  // OpenMP threads of the contact loop (results do not depend on it)
  // Below this many candidate pairs a step runs on one thread whatever
  // `threads` says: starting the threads would cost more than they save.
  // Tests set 0 to run the threaded path on small assemblies.
  std::size_t parallel_min_pairs = 512;
};

// Pose of a grain: its centroid and the rotation of its body frame.
struct Pose {
  double x = 0, y = 0;  // m
  double angle = 0;     // rad, counter-clockwise
};

enum class WallMode {
  fixed,     // does not move
  velocity,  // moves at `velocity`
  servo,     // moves along its normal to hold `target_stress`
};

// An infinite straight wall. The solid side is {x : dot(x - point, normal) < 0};
// grains live on the side `normal` points to.
struct Wall {
  Vec2 point;          // m, a point of the line; moves with the wall
  Vec2 normal{0, 1};   // unit (add_wall normalises it), from the wall towards the grains
  double length = 1;   // m, loaded length: stress = normal force / (length * depth)
  WallMode mode = WallMode::fixed;
  Vec2 velocity;       // m/s; velocity mode: prescribed; servo: the servo's current velocity
  double target_stress = 0;  // Pa, servo: compressive stress to hold
  // Servo: fraction of the force error corrected per step, assuming every
  // wall contact is a spring k_n in parallel (0..1).
  double servo_gain = 0.5;
  double max_speed = 1.0;    // m/s, servo: cap on |velocity|
  double friction = -1;      // Coulomb coefficient against grains; < 0: the material's
};

// A grain-grain contact or bond as of the last force computation.
struct Contact {
  std::uint32_t a = 0, b = 0;  // grain ids, a < b
  Vec2 point;                  // m, contact point (bond separated: midpoint of the anchors)
  Vec2 normal;                 // unit, from a to b
  Vec2 branch;                 // m, centroid of b minus centroid of a
  double overlap = 0;          // m, normal overlap; negative: the gap of a bonded pair
  double normal_force = 0;     // N, on b along normal: > 0 compression, < 0 bond tension
  double shear_force = 0;      // N, on b along perp(normal) (normal turned +90 degrees)
  bool bonded = false;
  bool sliding = false;        // Coulomb limit reached in this step
  bool fallback = false;       // geometry fallback (see contact.hpp)
};

struct WallContact {
  std::uint32_t wall = 0;   // wall index
  std::uint32_t grain = 0;  // grain id
  Vec2 point;               // m
  Vec2 normal;              // unit, the wall's normal (from the wall to the grain)
  double overlap = 0;       // m
  double normal_force = 0;  // N, on the grain along normal
  double shear_force = 0;   // N, on the grain along perp(normal)
  bool sliding = false;
};

enum class BreakType { tensile, shear };

struct BondBreak {
  std::uint64_t cycle = 0;     // cycle() when the step that broke it began
  std::uint32_t a = 0, b = 0;  // grain ids, a < b
  Vec2 point;                  // m, where the bond was
  BreakType type = BreakType::tensile;
};

// Averaged stress tensor (Pa), compression positive: s_ij = (1/(A depth)) sum_c f_i l_j.
struct Stress {
  double xx = 0, xy = 0, yx = 0, yy = 0;
  double mean() const { return 0.5 * (xx + yy); }
};

class World {
 public:
  // Throws std::invalid_argument for a non-positive depth, density or stiffness,
  // negative friction or damping outside 0..1.
  explicit World(const WorldParams& params);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  const WorldParams& params() const;
  // Replaces the material (e.g. the compaction friction, then the test's).
  // Masses follow a new density.
  void set_material(const MaterialParams& material);
  // Changes the number of threads between steps (>= 1; std::invalid_argument
  // otherwise). The states stay the same to the bit (see Determinism above),
  // so a benchmark can time one and two threads on one trajectory.
  void set_threads(int threads);

  // ---- grains -------------------------------------------------------------
  // Adds a grain with its centroid at (pose.x, pose.y); returns its id.
  // `order` is its rank key (Determinism above); none: its id.
  std::uint32_t add_grain(const Shape& shape, const Pose& pose, Vec2 velocity = {}, double omega = 0,
                          std::optional<std::uint64_t> order = std::nullopt);
  // Removes a grain (its contacts and bonds go with it, without a break event).
  // Throws std::out_of_range for an unknown id.
  void remove(std::uint32_t id);
  std::size_t size() const;
  std::uint32_t next_id() const;  // the id the next add_grain gives
  // The grains' indices in rank order (Determinism above): a sum over the
  // grains in this order comes out the same for any numbering.
  std::span<const std::uint32_t> rank_order() const;
  bool contains(std::uint32_t id) const;
  std::size_t index_of(std::uint32_t id) const;  // throws std::out_of_range

  std::span<const std::uint32_t> ids() const;
  std::span<const double> x() const;      // m, centroid
  std::span<const double> y() const;      // m
  std::span<const double> angle() const;  // rad
  std::span<const double> vx() const;     // m/s (central difference: at the last half step)
  std::span<const double> vy() const;     // m/s
  std::span<const double> omega() const;  // rad/s
  std::span<const double> mass() const;     // kg
  std::span<const double> inertia() const;  // kg m^2, about the centroid
  // External loads (N, N, N m), whole depth, at the centroid; kept until overwritten.
  std::span<double> fx_ext();
  std::span<double> fy_ext();
  std::span<double> torque_ext();
  std::span<const double> fx_ext() const;
  std::span<const double> fy_ext() const;
  std::span<const double> torque_ext() const;
  // Resultant of the contact forces (grains and walls) of the last step.
  std::span<const double> fx_contact() const;
  std::span<const double> fy_contact() const;
  std::span<const double> torque_contact() const;

  const Shape& shape(std::size_t index) const;
  // The grain's vertices in the world frame (empty for a disc).
  std::span<const Vec2> world_vertices(std::size_t index) const;

  void set_pose(std::uint32_t id, const Pose& pose);
  void set_velocity(std::uint32_t id, Vec2 velocity, double omega);
  // A driven grain keeps the velocity it is given (set_velocity) whatever the
  // forces: it moves kinematically. Off by default.
  void set_driven(std::uint32_t id, bool driven);
  bool driven(std::size_t index) const;

  // ---- walls --------------------------------------------------------------
  std::size_t add_wall(const Wall& wall);  // returns its index
  std::size_t wall_count() const;
  Wall& wall(std::size_t index);
  const Wall& wall(std::size_t index) const;
  double wall_normal_force(std::size_t index) const;  // N, pushed by the grains, last step
  double wall_stress(std::size_t index) const;        // Pa, normal force / (length * depth)
  Vec2 wall_force(std::size_t index) const;           // N, total force on the wall

  // ---- time ---------------------------------------------------------------
  // safety * sqrt(m_min / max(k_n, k_s)); 0 without grains.
  double stable_time_step(double safety) const;
  // One cycle: contact detection and forces at the current poses, then
  // v += F/m dt, x += v dt (and the same for rotation), walls moved.
  void step(double dt);
  std::uint64_t cycle() const;  // steps done
  double time() const;          // s, sum of dt

  // ---- contacts and bonds ---------------------------------------------------
  // In the pairs' order of the last step: by the index of the lower-ranked
  // grain, then of the other (with ids in placement order, as with add_grain's
  // default keys, ascending (a, b)).
  std::span<const Contact> contacts() const;
  std::span<const WallContact> wall_contacts() const;  // by wall, then grain rank
  // Bonds every grain-grain contact present at the current poses (walls are
  // never bonded) and returns how many bonds were created. The anchors sit on
  // each grain's surface on the contact normal through the contact point:
  // point +- normal * overlap/2, in the body frames, so the anchor-to-anchor
  // distance along the normal is the signed overlap.
  std::size_t bond_all_contacts(const BondParams& bond);
  std::size_t bonds_intact() const;
  std::size_t bonds_broken(BreakType type) const;
  std::span<const BondBreak> events() const;

  // ---- diagnostics ----------------------------------------------------------
  // Love-Weber average over the grain-grain contacts of the last step,
  // f = force on b, l = branch vector, divided by area (m^2) * depth.
  Stress stress(double area) const;
  double kinetic_energy() const;  // J, translation and rotation
  // 2 * (contacts and bonds) / grains.
  double coordination_number() const;
  // Mean |contact + external + gravity force| over the grains that are not
  // driven, divided by the mean |contact force| over all contacts (grain and
  // wall) of the last step: near 0 in static equilibrium; 1 without contacts.
  double unbalanced_force_ratio() const;
  std::uint64_t neighbour_list_builds() const;
  double verlet_skin() const;  // m, the skin in use

  // ---- checkpoints ------------------------------------------------------------
  // The whole state a later step reads: parameters, grains (shapes, poses,
  // velocities, orientation cosines, external loads, rank keys), walls,
  // contacts with their shear springs and bonds, the break events, the
  // neighbour list and its reference positions, cycle and time. load() gives
  // a World that steps on to the bit as this one would; only the per-step
  // work arrays are rebuilt, and none of them changes a result.
  void save(archive::Writer& out) const;
  // Throws archive::Error for a file that is not a World's state.
  static World load(archive::Reader& in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bdl::dem
