// bdl::lbm — D2Q9 lattice Boltzmann solver with the immersed moving boundary
// (partially saturated) method of Noble & Torczynski (1998).
//
// Everything that crosses this header is SI (metres, seconds, kilograms,
// newtons, pascals); lattice units stay inside the library. Forces and
// torques are for the whole model depth (`depth_m`).
//
// Particle arrays are structure-of-arrays views: entry k of every span is the
// same particle. Spans must all have the same length.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "bdl/protocol/archive.hpp"
#include "bdl/lbm/units.hpp"

namespace bdl::lbm {

enum class Collision { bgk, trt };
// b1: B = gamma (tau - 1/2) / ((1 - gamma) + (tau - 1/2)); b2: B = gamma.
enum class Weighting { b1, b2 };
// sc1: Noble-Torczynski; sc2: superposition; sc3: u_s bounce-back (Owen et al. 2011).
enum class SolidOperator { sc1, sc2, sc3 };
enum class Side { x_min = 0, x_max = 1, y_min = 2, y_max = 3 };

struct Box {
  double x_min = 0, y_min = 0, x_max = 0, y_max = 0;  // m
};

struct PressureRegion {
  std::string name;
  bool frame = false;  // false: nodes inside `box`; true: nodes outside it
  Box box;
  double pressure_pa = 0;  // gauge, p - c_s^2 rho_0
};

struct SolverParams {
  double spacing_m = 2.0e-4;
  double tau = 0.521;
  double density_kg_m3 = 803;
  double viscosity_m2_s = 3.0e-5;
  Box domain{0, 0, 0.13, 0.13};  // nx = round(width / h), ny = round(height / h)
  Collision collision = Collision::bgk;
  Weighting weighting = Weighting::b1;
  SolidOperator solid_operator = SolidOperator::sc1;
  double hydraulic_radius_multiplier = 0.8;
  std::array<bool, 4> walls{};  // indexed by Side
  bool periodic_x = false;
  bool periodic_y = false;
  std::vector<PressureRegion> pressure_regions;
  std::array<double, 2> body_force_n_m3{0, 0};  // force per unit fluid volume
  double depth_m = 1.0;
  int threads = 1;
};

struct Vec2 {
  double x = 0, y = 0;
};

// A particle shape in its body frame, centroid at the origin. Polygons are
// convex and counter-clockwise; `radius_m > 0` with no vertices is a disc.
struct Shape {
  std::vector<Vec2> vertices;
  double radius_m = 0;
};

struct ParticleView {
  std::span<const std::uint32_t> id;
  std::span<const std::uint32_t> shape;
  std::span<const double> x, y, angle;  // m, m, rad
  std::span<const double> vx, vy;       // m/s
  std::span<const double> omega;        // rad/s
  std::size_t size() const { return id.size(); }
};

struct ForceView {
  std::span<double> fx, fy;  // N
  std::span<double> torque;  // N m
};

// Cell-centred SI fields, row-major, x fastest: index i + nx * j.
struct Fields {
  std::vector<double> density_kg_m3, pressure_pa, ux_m_s, uy_m_s, solid_fraction;
};

class Solver {
 public:
  // Throws std::invalid_argument with a readable message for a bad setup.
  explicit Solver(const SolverParams& params);
  const SolverParams& params() const;
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;

  const Units& units() const;
  int nx() const;
  int ny() const;
  std::uint64_t step_count() const;

  // Shapes are registered once, by id, before batches refer to them.
  void register_shape(std::uint32_t id, const Shape& shape);

  // Maps the particles (solid fraction and surface velocity per cell), does
  // one collide-and-stream step and writes force and torque per particle.
  void step(const ParticleView& particles, const ForceView& out);
  // One step without particles.
  void step();

  void set_pressure(const std::string& region, double pressure_pa);

  // Diagnostics over the current state.
  double max_mach() const;
  double fluid_mass_kg() const;  // whole depth
  // The fluid mass entering the last step's collision (kg, whole depth): a
  // by-product of the sweep, so free, where fluid_mass_kg() reads the lattice.
  double swept_fluid_mass_kg() const;
  // Total fluid momentum (kg m/s, whole depth).
  std::array<double, 2> fluid_momentum() const;
  // max |u(t) - u(t - dt)| / max |u(t)| over the last step.
  double relative_change() const;
  // Velocity of every node, lattice units (for change measures over k steps).
  void velocity_lattice(std::vector<double>& ux, std::vector<double>& uy) const;
  // max |u(t) - u_then| / max |u(t)| divided by steps_since: the mean change
  // per step since the snapshot `u_then` was taken.
  double relative_change_since(const std::vector<double>& ux_then, const std::vector<double>& uy_then,
                               std::uint64_t steps_since) const;
  Fields fields() const;

  // The PSM cells touched in the last step (for tests and benches).
  std::size_t psm_cell_count() const;

  // Checkpoints: the populations, the step count, the pressure regions'
  // values, the last step's sums and the largest shape registered, bit for
  // bit. load() needs a Solver made
  // with the same parameters (it checks the lattice and the regions, and
  // throws archive::Error otherwise) and keeps the shapes registered with it;
  // a step after it is the step the saved Solver would have taken.
  // relative_change() reads 0 until then.
  void save(archive::Writer& out) const;
  void load(archive::Reader& in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bdl::lbm
