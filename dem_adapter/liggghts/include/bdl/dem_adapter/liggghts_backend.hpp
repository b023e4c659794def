// bdl::dem_adapter::LiggghtsBackend — the DEM backend that embeds LIGGGHTS
// (Debian's libliggghts 3.8) through its library interface.
//
// What the case's script does and what the backend does:
//   script  : units si, atom_style granular, the box (from the variables
//             below), the pair style and its material, fix nve/sphere, fix
//             enforce2d for a monolayer, and one `fix ID all couple/lb/onetoone`.
//   backend : the grains. The specimen is prepared by the native DEM with
//             discs of the case's sizes (the same placement, compaction and
//             seed as `--backend native`), then each disc becomes a sphere
//             of its radius at its place; produced grains are deleted from
//             LIGGGHTS (delete_atoms ... compress no). The fluid force and
//             torque, the ring's boundary load and gravity are written into
//             the coupling fix, which adds them at every step until the next
//             exchange overwrites them.
//
// Variables defined before the script runs (SI): bdl_xlo bdl_xhi bdl_ylo
// bdl_yhi (a box that holds the specimen with a margin), bdl_dmax (m, the
// largest diameter), bdl_density (kg/m^3, already times the depth in 2D, see
// below), bdl_kn bdl_kt (N/m, the case's, for the whole depth), bdl_friction,
// bdl_gamman (1/s, normal viscous damping of hooke/stiffness giving the
// damping ratio local_damping / pi, the energy loss per cycle of the
// native's local damping), bdl_depth (m), bdl_equivalent_depth (m, 4/3 of
// the mean radius: a 3D script scales its stiffness by it over the depth).
//
// Mass and force scaling. LIGGGHTS in `dimension 2` gives a sphere the mass
// of a disc 1 m deep (pi r^2 rho) and the disc's inertia m r^2 / 2 (measured
// with LIGGGHTS 3.8); in 3D (a monolayer in a slab) the sphere's own 4/3 pi
// r^3 rho and 2/5 m r^2. Forces from the lattice are for the whole depth D of
// a disc of mass m_disc = pi r^2 rho D. Each grain's force is multiplied by
// s = m_liggghts / m_disc and its torque by I_liggghts / I_disc, so that the
// sphere accelerates exactly as the disc would: in 2D s = 1 (the density is
// set to rho D / 1 m); in 3D s = 4 r / (3 D), the equivalent depth 4r/3, and
// the torque factor 16 r / (15 D). The averaged stress divides LIGGGHTS's
// contact virial by the mean s (exact in 2D).
//
// Not available on this backend (refused with one line): bonds (LIGGGHTS-
// PUBLIC has no breakable bond), shapes other than circles, rectangle
// specimens (biaxial, ucs). LIGGGHTS spheres carry no orientation: the angle
// reported is the integral of the angular velocity sampled once per call.
#pragma once

#include <memory>

#include "bdl/dem_adapter/backend.hpp"

namespace bdl::dem_adapter {

class LiggghtsBackend final : public Backend {
 public:
  LiggghtsBackend();
  ~LiggghtsBackend() override;
  LiggghtsBackend(const LiggghtsBackend&) = delete;
  LiggghtsBackend& operator=(const LiggghtsBackend&) = delete;

  const char* name() const override { return "liggghts"; }
  Configured configure(const Config& config) override;
  Prepared prepare(const PrepareSpec& spec) override;
  void run(std::uint64_t cycles, const Load& load, double time_step) override;
  void state(State& out) const override;
  void outlines(std::vector<std::uint32_t>& offset, std::vector<Point>& points,
                std::vector<double>& radius) const override;
  void remove(const std::vector<std::uint32_t>& ids) override;
  Status status() override;
  void shapes(std::vector<GrainShape>& out) const override;
  void set_hydro(std::span<const double> fx, std::span<const double> fy, std::span<const double> torque) override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bdl::dem_adapter
