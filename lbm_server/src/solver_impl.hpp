// Solver::Impl, the lattice's state, shared by solver.cpp (the kernels) and
// solver_checkpoint.cpp (save and load). Internal: included by those two only.
//
// Why a header: the checkpoint code kept in solver.cpp made GCC inline and
// contract multiply-adds into FMAs differently in the kernels, which changed
// every flow field in the last bits. Kept apart, solver.cpp compiles as it did.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "bdl/lbm/coverage.hpp"
#include "bdl/lbm/solver.hpp"
#include "d2q9.hpp"

namespace bdl::lbm {

using d2q9::ex;
using d2q9::ey;
using d2q9::opp;
using d2q9::Q;

// The types below stay in an anonymous namespace, as they were when this was
// all solver.cpp: given external linkage, they made GCC inline (and contract
// into FMAs) differently in solver.cpp. Each of the two files that include
// this sees its own copy of them, and of Solver::Impl's layout, which is the
// same; -Wsubobject-linkage warns of that, and is silenced for this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wsubobject-linkage"
namespace {

struct Entry {
  std::uint32_t cell;      // wrapped lattice index
  std::uint32_t particle;  // position in the batch
  double gamma;            // coverage of this cell by this particle
  double rx, ry;           // lever from the particle centroid to the cell centre, cells
};

struct HydraulicShape {
  std::vector<Point> vertices;  // cells, body frame, scaled by the multiplier
  double radius = 0;            // cells, for discs
};

// Per-step reductions of the sweep.
struct Sums {
  double max_u2 = 0;
  double mass = 0;
};

}  // namespace

struct Solver::Impl {
  SolverParams p;
  Units units;
  int nx = 0, ny = 0;
  std::size_t n_cells = 0;
  std::vector<double> fa, fb;  // q-major: f[q * n_cells + cell], post-collision
  bool a_is_current = true;
  d2q9::Relax relax{};
  bool has_force = false;

  // Immersed boundary state, dense so the kernel can read it by index; only
  // cells stamped with the current epoch hold this exchange's values. gamma
  // and usx/usy are the sums of the shapes' coverage and coverage-weighted
  // velocity; the kernel turns them into B and u_s as it passes (a separate
  // pass over the touched cells, in particle order, cost an eighth of the step).
  std::vector<double> gamma, usx, usy, mom_x, mom_y;
  // stamp[n] == epoch marks the cells touched in this exchange: nothing has
  // to be cleared between exchanges, a new epoch invalidates them all.
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  bool mapped = false;  // the last step carried particles
  // Particles are mapped by vertical strips at least one particle wide:
  // strips of one colour (alternating) touch disjoint cells, so the threads
  // map them without locks, and every cell sums its contributions in the same
  // order whatever the thread count.
  struct Strip {
    std::vector<std::uint32_t> particles;  // batch positions, in batch order
    std::vector<Entry> entries;            // their covered cells
    std::vector<std::uint32_t> touched;    // cells this strip stamped first
    int colour = 0;
  };
  std::vector<Strip> strips;
  std::size_t touched_count = 0;
  struct Scratch {
    std::vector<CellCoverage> coverage;
    std::vector<Point> lab_vertices;
    Rasteriser rasteriser;
  };
  std::vector<Scratch> scratch;
  std::unordered_map<std::uint32_t, HydraulicShape> shapes;
  double max_radius_cells = 0;  // largest bounding radius of a registered shape

  struct PressureNodes {
    std::string name;
    std::vector<std::uint32_t> nodes;
    // Inward neighbour of each node for nodes on an open lattice edge (a
    // channel's inlet or outlet line), or the node itself elsewhere.
    std::vector<std::uint32_t> from;
    double rho_lu;
  };
  std::vector<PressureNodes> pressure;
  std::vector<std::uint32_t> ring;  // cells on the lattice edge: general streaming

  std::uint64_t steps = 0;
  Sums last{};
  // Each row's mass in the last sweep, summed in row order afterwards: a
  // reduction over threads would add them in an order that depends on the
  // thread count, and a resumed run on other threads would differ in the
  // last digit of the fluid mass.
  std::vector<double> row_mass;

  explicit Impl(const SolverParams& params);

  double* current() { return a_is_current ? fa.data() : fb.data(); }
  const double* current() const { return a_is_current ? fa.data() : fb.data(); }
  const double* previous() const { return a_is_current ? fb.data() : fa.data(); }

  void map_particles(const ParticleView& pv);
  void map_strip(const ParticleView& pv, Strip& st, Scratch& sc);
  void clear_particles();
  void sweep(bool psm);
  template <bool kTrt, bool kForce, bool kPsm, d2q9::Op kOp>
  Sums sweep_impl(const double* src, double* dst);
  template <bool kTrt, bool kForce, bool kPsm, d2q9::Op kOp>
  void row_span(const double* src, double* dst, int j, int ia, int ib, Sums& s);
  template <bool kTrt, bool kForce, bool kPsm, d2q9::Op kOp>
  void edge_node(const double* src, double* dst, std::uint32_t n, Sums& s);
  void apply_pressure(double* f);
  void forces(const ParticleView& pv, const ForceView& out) const;
};

#pragma GCC diagnostic pop

}  // namespace bdl::lbm
