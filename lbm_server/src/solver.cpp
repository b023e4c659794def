#include "bdl/lbm/solver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "bdl/lbm/coverage.hpp"
#include "d2q9.hpp"
#include "solver_impl.hpp"

namespace bdl::lbm {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
// For the checks on every exchange: a literal becomes a string only on failure.
void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

Solver::Impl::Impl(const SolverParams& params) : p(params) {
  require(p.spacing_m > 0, "lbm: spacing must be > 0");
  require(p.tau > 0.5, "lbm: tau must be > 1/2 (got " + std::to_string(p.tau) + ")");
  require(p.viscosity_m2_s > 0, "lbm: viscosity must be > 0");
  require(p.density_kg_m3 > 0, "lbm: density must be > 0");
  require(p.depth_m > 0, "lbm: depth must be > 0");
  require(p.hydraulic_radius_multiplier > 0 && p.hydraulic_radius_multiplier <= 1.0,
          "lbm: hydraulic radius multiplier must be in (0, 1]");
  require(p.threads >= 1, "lbm: threads must be >= 1");
  units = Units::from(p.spacing_m, p.tau, p.viscosity_m2_s, p.density_kg_m3, p.depth_m);
  const double wx = (p.domain.x_max - p.domain.x_min) / p.spacing_m;
  const double wy = (p.domain.y_max - p.domain.y_min) / p.spacing_m;
  nx = static_cast<int>(std::lround(wx));
  ny = static_cast<int>(std::lround(wy));
  require(nx >= 3 && ny >= 3, "lbm: the domain must span at least 3 x 3 cells (got " +
                                  std::to_string(nx) + " x " + std::to_string(ny) + ")");
  require(std::abs(wx - nx) < 1e-6 && std::abs(wy - ny) < 1e-6,
          "lbm: the domain size must be a whole number of cells");
  require(static_cast<double>(nx) * ny < 4.0e9, "lbm: lattice too large");
  const auto side = [&](Side s) { return p.walls[static_cast<int>(s)]; };
  require(!(p.periodic_x && (side(Side::x_min) || side(Side::x_max))),
          "lbm: x cannot be periodic and walled");
  require(!(p.periodic_y && (side(Side::y_min) || side(Side::y_max))),
          "lbm: y cannot be periodic and walled");
  n_cells = static_cast<std::size_t>(nx) * ny;

  relax.omega_plus = 1.0 / p.tau;
  if (p.collision == Collision::trt) {
    // Magic parameter Lambda = (tau+ - 1/2)(tau- - 1/2) = 3/16.
    const double tau_minus = 0.5 + (3.0 / 16.0) / (p.tau - 0.5);
    relax.omega_minus = 1.0 / tau_minus;
  } else {
    relax.omega_minus = relax.omega_plus;
  }
  relax.fx = units.force_density_to_lattice(p.body_force_n_m3[0]);
  relax.fy = units.force_density_to_lattice(p.body_force_n_m3[1]);
  has_force = relax.fx != 0.0 || relax.fy != 0.0;

  fa.assign(Q * n_cells, 0.0);
  for (int q = 0; q < Q; ++q) {
    std::fill_n(fa.begin() + static_cast<std::ptrdiff_t>(q * n_cells), n_cells, d2q9::w[q]);
  }
  fb = fa;

  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) {
        ring.push_back(static_cast<std::uint32_t>(i + nx * j));
      }
    }
  }

  const double h = p.spacing_m;
  const double tol = 1e-9 * h;
  for (const auto& r : p.pressure_regions) {
    require(!r.name.empty(), "lbm: a pressure region needs a name");
    PressureNodes pn{r.name, {}, {}, units.gauge_pressure_to_density_lattice(r.pressure_pa)};
    const bool open_x = !p.periodic_x, open_y = !p.periodic_y;
    for (int j = 0; j < ny; ++j) {
      const double y = p.domain.y_min + (j + 0.5) * h;
      for (int i = 0; i < nx; ++i) {
        const double x = p.domain.x_min + (i + 0.5) * h;
        const bool inside = x >= r.box.x_min - tol && x <= r.box.x_max + tol &&
                            y >= r.box.y_min - tol && y <= r.box.y_max + tol;
        if (inside == r.frame) continue;
        const auto n = static_cast<std::uint32_t>(i + nx * j);
        std::uint32_t from = n;
        if (open_x && i == 0 && !side(Side::x_min)) from = n + 1;
        else if (open_x && i == nx - 1 && !side(Side::x_max)) from = n - 1;
        else if (open_y && j == 0 && !side(Side::y_min)) from = n + static_cast<std::uint32_t>(nx);
        else if (open_y && j == ny - 1 && !side(Side::y_max)) from = n - static_cast<std::uint32_t>(nx);
        pn.nodes.push_back(n);
        pn.from.push_back(from);
      }
    }
    require(!pn.nodes.empty(), "lbm: pressure region '" + r.name + "' holds no lattice node");
    pressure.push_back(std::move(pn));
  }
}

void Solver::Impl::clear_particles() {
  for (auto& st : strips) {
    st.particles.clear();
    st.entries.clear();
    st.touched.clear();
  }
  touched_count = 0;
  mapped = false;
  if (++epoch == 0) {  // wrapped after 2^32 exchanges: old stamps could match again
    std::fill(stamp.begin(), stamp.end(), 0u);
    epoch = 1;
  }
}

void Solver::Impl::map_particles(const ParticleView& pv) {
  if (gamma.empty()) {
    for (auto* v : {&gamma, &usx, &usy, &mom_x, &mom_y}) v->assign(n_cells, 0.0);
    stamp.assign(n_cells, 0u);
    scratch.resize(static_cast<std::size_t>(p.threads));
  }
  clear_particles();
  const double h = p.spacing_m;
  const double x0 = p.domain.x_min;

  // Strips wider than a particle's bounding box (plus a cell of rounding):
  // a particle centred in strip k touches at most strips k - 1 .. k + 1.
  const int min_width = static_cast<int>(std::ceil(2.0 * max_radius_cells)) + 2;
  // The partition depends on geometry only, never on the thread count.
  int n_strips = std::max(1, nx / min_width);
  if (n_strips < 4) n_strips = 1;
  if (static_cast<int>(strips.size()) != n_strips) strips.assign(static_cast<std::size_t>(n_strips), Strip{});
  for (int k = 0; k < n_strips; ++k) {
    // With an odd count on a periodic axis the last strip borders strip 0.
    strips[static_cast<std::size_t>(k)].colour = (p.periodic_x && n_strips % 2 == 1 && k == n_strips - 1) ? 2 : k % 2;
  }
  const double strip_width = static_cast<double>(nx) / n_strips;
  for (std::size_t k = 0; k < pv.size(); ++k) {
    if (!shapes.count(pv.shape[k])) {
      throw std::invalid_argument("lbm: particle " + std::to_string(pv.id[k]) +
                                  " refers to unregistered shape " + std::to_string(pv.shape[k]));
    }
    double xc = (pv.x[k] - x0) / h;
    if (p.periodic_x) xc -= nx * std::floor(xc / nx);
    const int sidx = static_cast<int>(std::clamp(xc / strip_width, 0.0, n_strips - 1.0));
    strips[static_cast<std::size_t>(sidx)].particles.push_back(static_cast<std::uint32_t>(k));
  }

  const int threads = p.threads;
  for (int colour = 0; colour < 3; ++colour) {
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1 && n_strips > 1)
    for (int k = 0; k < n_strips; ++k) {
      Strip& st = strips[static_cast<std::size_t>(k)];
      if (st.colour != colour) continue;
#ifdef _OPENMP
      Scratch& sc = scratch[static_cast<std::size_t>(omp_get_thread_num())];
#else
      Scratch& sc = scratch[0];
#endif
      map_strip(pv, st, sc);
    }
  }

  for (const auto& st : strips) touched_count += st.touched.size();
}

namespace {

// B and u_s of a touched cell from its sums. Overlapping shapes share a cell:
// their coverage-weighted mean velocity moves the solid (and each gets the
// share of the force of its coverage, in forces()).
struct SolidCell {
  double B, ux, uy;
};
inline SolidCell solid_cell(double gamma_sum, double usx_sum, double usy_sum, bool b1, double tm) {
  const double g = std::min(gamma_sum, 1.0);
  return {b1 ? g * tm / ((1.0 - g) + tm) : g, usx_sum / gamma_sum, usy_sum / gamma_sum};
}

}  // namespace

void Solver::Impl::map_strip(const ParticleView& pv, Strip& st, Scratch& sc) {
  const double h = p.spacing_m;
  const double x0 = p.domain.x_min, y0 = p.domain.y_min;
  const double inv_c = 1.0 / units.c();
  for (const std::uint32_t k : st.particles) {
    const HydraulicShape& s = shapes.find(pv.shape[k])->second;
    double xc = (pv.x[k] - x0) / h, yc = (pv.y[k] - y0) / h;
    // Periodic images fold into the lattice; a shape wholly outside a
    // bounded axis touches nothing (and never reaches the integer casts).
    if (p.periodic_x) xc -= nx * std::floor(xc / nx);
    if (p.periodic_y) yc -= ny * std::floor(yc / ny);
    const double reach = max_radius_cells + 1.0;
    if (xc < -reach || yc < -reach || xc > nx + reach || yc > ny + reach) continue;
    sc.coverage.clear();
    if (s.vertices.empty()) {
      sc.rasteriser.disc(xc, yc, s.radius, sc.coverage);
    } else {
      const double c = std::cos(pv.angle[k]), sn = std::sin(pv.angle[k]);
      sc.lab_vertices.resize(s.vertices.size());
      for (std::size_t v = 0; v < s.vertices.size(); ++v) {
        const Point b = s.vertices[v];
        sc.lab_vertices[v] = {xc + c * b.x - sn * b.y, yc + sn * b.x + c * b.y};
      }
      sc.rasteriser.polygon(sc.lab_vertices, sc.coverage);
    }
    for (const auto& cc : sc.coverage) {
      int i = cc.i, j = cc.j;
      if (p.periodic_x) i = i < 0 ? i + nx : (i >= nx ? i - nx : i);  // a shape spans less than the lattice
      if (p.periodic_y) j = j < 0 ? j + ny : (j >= ny ? j - ny : j);
      if (i < 0 || j < 0 || i >= nx || j >= ny) continue;
      const auto n = static_cast<std::uint32_t>(i + nx * j);
      const double rx = cc.i + 0.5 - xc, ry = cc.j + 0.5 - yc;
      // Surface velocity u_s = v + omega x r at the cell centre, lattice units.
      const double ux = (pv.vx[k] - pv.omega[k] * ry * h) * inv_c;
      const double uy = (pv.vy[k] + pv.omega[k] * rx * h) * inv_c;
      if (stamp[n] != epoch) {
        stamp[n] = epoch;
        st.touched.push_back(n);
        gamma[n] = usx[n] = usy[n] = 0.0;
      }
      gamma[n] += cc.fraction;
      usx[n] += cc.fraction * ux;
      usy[n] += cc.fraction * uy;
      st.entries.push_back({n, k, cc.fraction, rx, ry});
    }
  }
}

template <bool kTrt, bool kForce, bool kPsm, d2q9::Op kOp>
void Solver::Impl::row_span(const double* src, double* dst, int j, int ia, int ib, Sums& s) {
  const std::ptrdiff_t N = static_cast<std::ptrdiff_t>(n_cells);
  const double* sq[Q];
  double* dq[Q];
  for (int q = 0; q < Q; ++q) {
    sq[q] = src + q * N - (ex[q] + static_cast<std::ptrdiff_t>(nx) * ey[q]);
    dq[q] = dst + q * N;
  }
  const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(nx) * j;
  const double* G = gamma.data();
  const bool b1 = p.weighting == Weighting::b1;
  const double tm = p.tau - 0.5;
  const double* ux_s = usx.data();
  const double* uy_s = usy.data();
  double* mx = mom_x.data();
  double* my = mom_y.data();
  double max_u2 = s.max_u2, mass = s.mass;
#pragma omp simd reduction(max : max_u2) reduction(+ : mass)
  for (int i = ia; i < ib; ++i) {
    const std::ptrdiff_t n = row + i;
    double f[Q];
    for (int q = 0; q < Q; ++q) f[q] = sq[q][n];
    d2q9::NodeOut o;
    if constexpr (kPsm) {
      const SolidCell sc = solid_cell(G[n], ux_s[n], uy_s[n], b1, tm);
      o = d2q9::collide<kTrt, kForce, true, kOp>(f, relax, sc.B, sc.ux, sc.uy);
      mx[n] = o.mx;
      my[n] = o.my;
    } else {
      o = d2q9::collide<kTrt, kForce, false, kOp>(f, relax, 0.0, 0.0, 0.0);
    }
    for (int q = 0; q < Q; ++q) dq[q][n] = f[q];
    max_u2 = std::max(max_u2, o.ux * o.ux + o.uy * o.uy);
    mass += o.rho;
  }
  s.max_u2 = max_u2;
  s.mass = mass;
}

template <bool kTrt, bool kForce, bool kPsm, d2q9::Op kOp>
void Solver::Impl::edge_node(const double* src, double* dst, std::uint32_t n, Sums& s) {
  const int i = static_cast<int>(n % nx), j = static_cast<int>(n / nx);
  const auto& w = p.walls;
  double f[Q];
  for (int q = 0; q < Q; ++q) {
    int si = i - ex[q], sj = j - ey[q];
    const bool out_lo_x = si < 0, out_hi_x = si >= nx, out_lo_y = sj < 0, out_hi_y = sj >= ny;
    // Half-way bounce-back: what left towards a wall comes back reversed.
    if ((out_lo_x && w[0]) || (out_hi_x && w[1]) || (out_lo_y && w[2]) || (out_hi_y && w[3])) {
      f[q] = src[opp[q] * n_cells + n];
      continue;
    }
    bool open = false;
    if (out_lo_x || out_hi_x) {
      if (p.periodic_x) si = (si + nx) % nx; else open = true;
    }
    if (out_lo_y || out_hi_y) {
      if (p.periodic_y) sj = (sj + ny) % ny; else open = true;
    }
    // An open side (neither wall nor periodic) copies the node's own
    // population: zero gradient, meant to lie under a pressure region.
    const std::size_t from = open ? n : static_cast<std::size_t>(si + nx * sj);
    f[q] = src[q * n_cells + from];
  }
  d2q9::NodeOut o;
  if (kPsm && stamp[n] == epoch) {
    const SolidCell sc = solid_cell(gamma[n], usx[n], usy[n], p.weighting == Weighting::b1, p.tau - 0.5);
    o = d2q9::collide<kTrt, kForce, true, kOp>(f, relax, sc.B, sc.ux, sc.uy);
    mom_x[n] = o.mx;
    mom_y[n] = o.my;
  } else {
    o = d2q9::collide<kTrt, kForce, false, kOp>(f, relax, 0.0, 0.0, 0.0);
  }
  for (int q = 0; q < Q; ++q) dst[q * n_cells + n] = f[q];
  s.max_u2 = std::max(s.max_u2, o.ux * o.ux + o.uy * o.uy);
  s.mass += o.rho;
}

template <bool kTrt, bool kForce, bool kPsm, d2q9::Op kOp>
Sums Solver::Impl::sweep_impl(const double* src, double* dst) {
  double max_u2 = 0, mass = 0;
  const int threads = p.threads;
  row_mass.resize(static_cast<std::size_t>(ny));
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1) reduction(max : max_u2)
  for (int j = 1; j < ny - 1; ++j) {
    Sums s{};
    if constexpr (kPsm) {
      // Split the row into runs of fluid and of particle-touched cells so
      // that only touched cells carry the solid term.
      const std::uint32_t* m = stamp.data() + static_cast<std::size_t>(nx) * j;
      const std::uint32_t now = epoch;
      int i = 1;
      while (i < nx - 1) {
        int e = i;
        const bool kind = m[i] == now;
        while (e < nx - 1 && (m[e] == now) == kind) ++e;
        if (kind) {
          row_span<kTrt, kForce, true, kOp>(src, dst, j, i, e, s);
        } else {
          row_span<kTrt, kForce, false, kOp>(src, dst, j, i, e, s);
        }
        i = e;
      }
    } else {
      row_span<kTrt, kForce, false, kOp>(src, dst, j, 1, nx - 1, s);
    }
    max_u2 = std::max(max_u2, s.max_u2);
    row_mass[static_cast<std::size_t>(j)] = s.mass;
  }
  for (int j = 1; j < ny - 1; ++j) mass += row_mass[static_cast<std::size_t>(j)];
  Sums s{max_u2, mass};
  for (auto n : ring) edge_node<kTrt, kForce, kPsm, kOp>(src, dst, n, s);
  return s;
}

void Solver::Impl::sweep(bool psm) {
  const double* src = current();
  double* dst = a_is_current ? fb.data() : fa.data();
  const bool trt = p.collision == Collision::trt;
  using d2q9::Op;
  auto run = [&]<bool kTrt, bool kForce>() {
    if (!psm) return sweep_impl<kTrt, kForce, false, Op::sc1>(src, dst);
    switch (p.solid_operator) {
      case SolidOperator::sc2: return sweep_impl<kTrt, kForce, true, Op::sc2>(src, dst);
      case SolidOperator::sc3: return sweep_impl<kTrt, kForce, true, Op::sc3>(src, dst);
      case SolidOperator::sc1: break;
    }
    return sweep_impl<kTrt, kForce, true, Op::sc1>(src, dst);
  };
  if (trt) {
    last = has_force ? run.template operator()<true, true>() : run.template operator()<true, false>();
  } else {
    last = has_force ? run.template operator()<false, true>() : run.template operator()<false, false>();
  }
  apply_pressure(dst);
  a_is_current = !a_is_current;
  ++steps;
}

void Solver::Impl::apply_pressure(double* f) {
  const std::size_t N = n_cells;
  for (const auto& region : pressure) {
    for (std::size_t k = 0; k < region.nodes.size(); ++k) {
      const std::size_t n = region.nodes[k], m = region.from[k];
      double rho, jx, jy;
      d2q9::moments(f, N, m, rho, jx, jy);
      const double ux = jx / rho, uy = jy / rho;
      double feq[Q];
      d2q9::equilibrium(region.rho_lu, ux, uy, feq);
      if (m == n) {
        // Inside the lattice (a reservoir such as the TWHC cavity or frame):
        // the equilibrium of the prescribed density and the local velocity.
        for (int q = 0; q < Q; ++q) f[q * N + n] = feq[q];
      } else {
        // On an open edge the equilibrium alone is first order and shifts the
        // pressure seen inside; the non-equilibrium extrapolation of Guo,
        // Zheng & Shi (2002) adds the neighbour's non-equilibrium part and
        // takes its velocity, which is second order.
        double feq_m[Q];
        d2q9::equilibrium(rho, ux, uy, feq_m);
        for (int q = 0; q < Q; ++q) f[q * N + n] = feq[q] + (f[q * N + m] - feq_m[q]);
      }
    }
  }
}

void Solver::Impl::forces(const ParticleView& pv, const ForceView& out) const {
  std::fill(out.fx.begin(), out.fx.end(), 0.0);
  std::fill(out.fy.begin(), out.fy.end(), 0.0);
  std::fill(out.torque.begin(), out.torque.end(), 0.0);
  const int threads = p.threads;
  const int n_strips = static_cast<int>(strips.size());
  // Each particle belongs to one strip: strips write disjoint outputs.
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1 && n_strips > 1)
  for (int k = 0; k < n_strips; ++k) {
    // Lattice units first; one conversion per particle at the end. A
    // particle's entries are consecutive: sum them locally, store once (the
    // outputs of neighbouring strips share cache lines).
    const auto& entries = strips[static_cast<std::size_t>(k)].entries;
    std::size_t e0 = 0;
    while (e0 < entries.size()) {
      const std::uint32_t particle = entries[e0].particle;
      double fx = 0, fy = 0, t = 0;
      std::size_t e1 = e0;
      for (; e1 < entries.size() && entries[e1].particle == particle; ++e1) {
        const Entry& e = entries[e1];
        const double share = e.gamma / gamma[e.cell];
        // The particle receives minus the momentum the solid term gave the fluid.
        const double cx = -share * mom_x[e.cell], cy = -share * mom_y[e.cell];
        fx += cx;
        fy += cy;
        t += e.rx * cy - e.ry * cx;
      }
      out.fx[particle] = fx;
      out.fy[particle] = fy;
      out.torque[particle] = t;
      e0 = e1;
    }
  }
  for (std::size_t k = 0; k < pv.size(); ++k) {
    out.fx[k] = units.node_force_to_si(out.fx[k]);
    out.fy[k] = units.node_force_to_si(out.fy[k]);
    out.torque[k] = units.node_torque_to_si(out.torque[k]);
  }
}

// ------------------------------------------------------------------ Solver

Solver::Solver(const SolverParams& params) : impl_(std::make_unique<Impl>(params)) {}
Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

const Units& Solver::units() const { return impl_->units; }
int Solver::nx() const { return impl_->nx; }
int Solver::ny() const { return impl_->ny; }
std::uint64_t Solver::step_count() const { return impl_->steps; }
std::size_t Solver::psm_cell_count() const { return impl_->touched_count; }

void Solver::register_shape(std::uint32_t id, const Shape& shape) {
  const double scale = impl_->p.hydraulic_radius_multiplier / impl_->p.spacing_m;
  HydraulicShape hs;
  if (shape.vertices.empty()) {
    require(shape.radius_m > 0, "lbm: shape " + std::to_string(id) + " has no vertices and no radius");
    hs.radius = shape.radius_m * scale;
    impl_->max_radius_cells = std::max(impl_->max_radius_cells, hs.radius);
  } else {
    const auto& v = shape.vertices;
    require(v.size() >= 3, "lbm: shape " + std::to_string(id) + " needs at least 3 vertices");
    for (std::size_t k = 0; k < v.size(); ++k) {
      const Vec2 a = v[k], b = v[(k + 1) % v.size()], c = v[(k + 2) % v.size()];
      const double cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
      require(cross > 0, "lbm: shape " + std::to_string(id) +
                             " is not a convex counter-clockwise polygon (vertex " +
                             std::to_string((k + 1) % v.size()) + ")");
    }
    for (const auto& p : v) {
      hs.vertices.push_back({p.x * scale, p.y * scale});
      impl_->max_radius_cells = std::max(impl_->max_radius_cells, std::hypot(p.x, p.y) * scale);
    }
  }
  impl_->shapes[id] = std::move(hs);
}

void Solver::step(const ParticleView& particles, const ForceView& out) {
  const std::size_t n = particles.size();
  require(particles.shape.size() == n && particles.x.size() == n && particles.y.size() == n &&
              particles.angle.size() == n && particles.vx.size() == n && particles.vy.size() == n &&
              particles.omega.size() == n,
          "lbm: particle arrays differ in length");
  require(out.fx.size() == n && out.fy.size() == n && out.torque.size() == n,
          "lbm: force arrays differ in length from the particle arrays");
  for (std::size_t k = 0; k < n; ++k) {
    const bool finite = std::isfinite(particles.x[k]) && std::isfinite(particles.y[k]) &&
                        std::isfinite(particles.angle[k]) && std::isfinite(particles.vx[k]) &&
                        std::isfinite(particles.vy[k]) && std::isfinite(particles.omega[k]);
    // The message is built only on failure: this loop runs every exchange.
    if (!finite) require(false, "lbm: particle " + std::to_string(particles.id[k]) + " has a non-finite pose or velocity");
  }
  impl_->map_particles(particles);
  impl_->mapped = impl_->touched_count > 0;
  impl_->sweep(impl_->mapped);
  impl_->forces(particles, out);
}

void Solver::step() {
  if (impl_->mapped) impl_->clear_particles();
  impl_->sweep(false);
}

void Solver::set_pressure(const std::string& region, double pressure_pa) {
  for (auto& r : impl_->pressure) {
    if (r.name == region) {
      r.rho_lu = impl_->units.gauge_pressure_to_density_lattice(pressure_pa);
      return;
    }
  }
  throw std::invalid_argument("lbm: no pressure region named '" + region + "'");
}

double Solver::max_mach() const { return std::sqrt(3.0 * impl_->last.max_u2); }

const SolverParams& Solver::params() const { return impl_->p; }

double Solver::swept_fluid_mass_kg() const { return impl_->units.node_mass_to_si(impl_->last.mass); }

double Solver::fluid_mass_kg() const {
  const double* f = impl_->current();
  double m = 0;
  for (std::size_t k = 0; k < Q * impl_->n_cells; ++k) m += f[k];
  return impl_->units.node_mass_to_si(m);
}

std::array<double, 2> Solver::fluid_momentum() const {
  const double* f = impl_->current();
  const std::size_t N = impl_->n_cells;
  double px = 0, py = 0;
  for (int q = 0; q < Q; ++q) {
    double s = 0;
    for (std::size_t n = 0; n < N; ++n) s += f[q * N + n];
    px += ex[q] * s;
    py += ey[q] * s;
  }
  return {impl_->units.node_momentum_to_si(px), impl_->units.node_momentum_to_si(py)};
}

void Solver::velocity_lattice(std::vector<double>& ux, std::vector<double>& uy) const {
  const double* f = impl_->current();
  const std::size_t N = impl_->n_cells;
  ux.resize(N);
  uy.resize(N);
  for (std::size_t n = 0; n < N; ++n) {
    double rho, jx, jy;
    d2q9::moments(f, N, n, rho, jx, jy);
    ux[n] = jx / rho;
    uy[n] = jy / rho;
  }
}

double Solver::relative_change_since(const std::vector<double>& ux, const std::vector<double>& uy,
                                     std::uint64_t steps_since) const {
  std::vector<double> nx_, ny_;
  velocity_lattice(nx_, ny_);
  double max_du2 = 0, max_u2 = 0;
  for (std::size_t n = 0; n < nx_.size(); ++n) {
    const double dx = nx_[n] - ux[n], dy = ny_[n] - uy[n];
    max_du2 = std::max(max_du2, dx * dx + dy * dy);
    max_u2 = std::max(max_u2, nx_[n] * nx_[n] + ny_[n] * ny_[n]);
  }
  if (max_u2 == 0.0) return max_du2 == 0.0 ? 0.0 : 1.0;
  return std::sqrt(max_du2 / max_u2) / static_cast<double>(std::max<std::uint64_t>(steps_since, 1));
}

double Solver::relative_change() const {
  const double* a = impl_->current();
  const double* b = impl_->previous();
  const std::size_t N = impl_->n_cells;
  double max_du2 = 0, max_u2 = 0;
  for (std::size_t n = 0; n < N; ++n) {
    double ra, xa, ya, rb, xb, yb;
    d2q9::moments(a, N, n, ra, xa, ya);
    d2q9::moments(b, N, n, rb, xb, yb);
    const double uxa = xa / ra, uya = ya / ra, dx = uxa - xb / rb, dy = uya - yb / rb;
    max_du2 = std::max(max_du2, dx * dx + dy * dy);
    max_u2 = std::max(max_u2, uxa * uxa + uya * uya);
  }
  if (max_u2 == 0.0) return max_du2 == 0.0 ? 0.0 : 1.0;
  return std::sqrt(max_du2 / max_u2);
}

Fields Solver::fields() const {
  const auto& I = *impl_;
  const double* f = I.current();
  const std::size_t N = I.n_cells;
  Fields out;
  for (auto* v : {&out.density_kg_m3, &out.pressure_pa, &out.ux_m_s, &out.uy_m_s, &out.solid_fraction}) {
    v->resize(N);
  }
  const double fx = I.has_force ? 0.5 * I.relax.fx : 0.0, fy = I.has_force ? 0.5 * I.relax.fy : 0.0;
  for (std::size_t n = 0; n < N; ++n) {
    double rho, jx, jy;
    d2q9::moments(f, N, n, rho, jx, jy);
    // With Guo forcing the stored populations are post-collision, whose
    // momentum already holds the whole step's force: the physical velocity
    // is half a step back.
    out.density_kg_m3[n] = I.units.density_to_si(rho);
    out.pressure_pa[n] = I.units.density_lattice_to_gauge_pressure(rho);
    out.ux_m_s[n] = I.units.velocity_to_si((jx - fx) / rho);
    out.uy_m_s[n] = I.units.velocity_to_si((jy - fy) / rho);
    out.solid_fraction[n] = I.mapped && I.stamp[n] == I.epoch ? std::min(1.0, I.gamma[n]) : 0.0;
  }
  return out;
}

}  // namespace bdl::lbm
