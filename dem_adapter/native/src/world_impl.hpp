// World::Impl, the native DEM's state and step, shared by world.cpp (the
// stepping) and world_checkpoint.cpp (save and load). Internal: included by
// those two only.
//
// Why a header: the checkpoint code kept in world.cpp made GCC inline
// differently elsewhere in that file, and a different inlining contracts
// other multiply-adds into FMAs, which changed every trajectory in the last
// bits (and, the DEM being chaotic, every specimen). Kept apart, world.cpp
// compiles as it did.
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bdl/dem/contact.hpp"
#include "bdl/dem/world.hpp"

namespace bdl::dem {

// The types below stay in an anonymous namespace, as they were when this was
// all world.cpp: given external linkage, they made GCC inline (and contract
// into FMAs) differently in world.cpp. Each of the two files that include
// this sees its own copy of them, and of World::Impl's layout, which is the
// same; -Wsubobject-linkage warns of that, and is silenced for this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wsubobject-linkage"
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
// Separating-axis witnesses of a neighbour pair (World::Impl::witness).
constexpr std::uint8_t kNoWitness = 255;
constexpr std::uint8_t kEdgeOfB = 128;
// World::Impl::of_grain: the grain is the candidate's second.
constexpr std::uint32_t kSecond = 0x80000000u;

// Without branches: the signs of the grains' velocities are not predictable.
double sgn(double v) { return static_cast<double>((v > 0) - (v < 0)); }

void check_material(const MaterialParams& m) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("dem material: " + what); };
  if (!(m.density > 0) || !std::isfinite(m.density)) bad("density must be > 0");
  if (!(m.normal_stiffness > 0) || !std::isfinite(m.normal_stiffness)) bad("normal_stiffness must be > 0");
  if (!(m.shear_stiffness >= 0) || !std::isfinite(m.shear_stiffness)) bad("shear_stiffness must be >= 0");
  if (!(m.friction >= 0) || !std::isfinite(m.friction)) bad("friction must be >= 0");
  if (!(m.local_damping >= 0 && m.local_damping <= 1)) bad("local_damping must lie in 0..1");
  if (!(m.normal_viscous_damping >= 0) || !std::isfinite(m.normal_viscous_damping))
    bad("normal_viscous_damping must be >= 0");
  if (!(m.shear_viscous_damping >= 0) || !std::isfinite(m.shear_viscous_damping))
    bad("shear_viscous_damping must be >= 0");
}

// Coulomb limit on an incremental shear force: caps `fs` at `cap` (and marks
// the contact sliding), returns the total shear force, which carries the
// dashpot force `damping` only while the contact sticks.
inline double coulomb_shear(double& fs, double cap, double damping, bool& sliding) {
  if (std::abs(fs) > cap) {
    fs = sgn(fs) * cap;
    sliding = true;
    return fs;
  }
  return fs - damping;
}

// Contact history: what a contact carries from one step to the next.
struct History {
  std::uint32_t ia = 0, ib = 0;  // grain indices (grain-grain) or wall index and grain index
  double fs = 0;                 // N, shear spring force along perp(normal)
  // The last normal; for an intact beam bond the bonding normal in a's body
  // frame (and normal_b in b's).
  Vec2 normal;
  Vec2 anchor_a, anchor_b;       // body frames
  Vec2 normal_b;
  double width = 0;              // m, a beam bond's width; 0 for a contact bond
  double tensile_strength = 0, shear_strength = 0;
  bool bonded = false;
  bool shear_friction = false;   // the bond's shear strength grows with friction * F_n (BondShearLaw)
};

bool pair_less(std::uint32_t a0, std::uint32_t b0, std::uint32_t a1, std::uint32_t b1) {
  return a0 < a1 || (a0 == a1 && b0 < b1);
}

// The same contact seen from its other grain, so that a record names its
// grains in ascending id whatever order the arithmetic took them in: the
// normal and branch turn round, and the force on the new b (minus the old)
// has the same components along the turned normal and its perpendicular.
void flip(Contact& c) {
  std::swap(c.a, c.b);
  c.normal = -c.normal;
  c.branch = -c.branch;
}

// The outcome of one candidate pair in one step.
struct Result {
  bool exists = false;
  bool broke = false;
  BreakType type = BreakType::tensile;
  Contact rec;
  History hist;
  Vec2 force;  // on b
  double torque_a = 0, torque_b = 0;
};

}  // namespace

struct World::Impl {
  WorldParams params;

  // Grain arrays (structure of arrays, ascending id).
  std::vector<std::uint32_t> id;
  std::vector<double> x, y, angle, vx, vy, omega, mass, inertia, bound;
  // cos and sin of the orientation: exact from `angle` when a pose is set,
  // then turned step by step (integrate_one). All geometry uses these, so
  // vertices and bond anchors agree; `angle` is the accumulated angle for
  // output.
  std::vector<double> rot_c, rot_s;
  std::vector<double> fx_ext, fy_ext, t_ext, fx_c, fy_c, t_c;
  std::vector<char> driven;
  // The order in which the arithmetic visits the grains (World's header,
  // "Determinism"): grain i's place is rank[i], ascending (order_key, id);
  // by_rank lists the grains in that order. Kept up to date by add_grain and
  // remove_index.
  std::vector<std::uint64_t> order_key;
  std::vector<std::uint32_t> rank, by_rank;
  std::vector<Shape> shapes;
  std::vector<std::size_t> vert_offset;  // into wv, per grain
  std::vector<Vec2> wv;                  // world vertices
  std::vector<double> ext2;              // polygon_extent2 of each grain's world vertices
  std::uint32_t next_id = 0;

  std::vector<Wall> walls;
  std::vector<double> wall_fn;   // N, normal force on the wall
  std::vector<Vec2> wall_f;      // N, total force on the wall
  std::vector<int> wall_nc;      // contacts

  // Contacts, parallel vectors in ascending (ia, ib).
  std::vector<Contact> contacts;
  std::vector<History> hist;
  std::vector<WallContact> wcontacts;
  std::vector<History> whist;
  // The next step's history and wall records are built here and swapped in,
  // so that a step reuses the previous one's storage instead of allocating.
  std::vector<History> hist_next, whist_next;
  std::vector<WallContact> wrecs_next;
  std::vector<std::uint32_t> near_wall;  // wall_contacts' scratch
  std::vector<BondBreak> events;
  std::size_t broken_tensile = 0, broken_shear = 0;

  // Neighbour list.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  // Per neighbour pair, the separating axis that last rejected it
  // (kNoWitness, or an edge: A's k, or kEdgeOfB + B's k). Neighbours that
  // are not touching usually stay apart for many steps along the same edge
  // line, so that one line is tried before the full test.
  std::vector<std::uint8_t> witness;
  // Per neighbour pair, the crossing edges of its last contact (contact.hpp).
  std::vector<CrossingEdges> crossings;
  std::vector<double> x_build, y_build;
  bool dirty = true;
  double skin = 0;
  std::uint64_t builds = 0;
  std::vector<std::size_t> cell_start, cell_items;

  // Per-step work arrays.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> cand;
  std::vector<std::int64_t> cand_prev;
  std::vector<std::int64_t> cand_pair;  // the candidate's entry in `pairs`, or -1 (a bond only)
  // The candidates' entries in the history the step wrote (or -1), and
  // whether the next step has the same candidates: no neighbour rebuild, no
  // change of the history from outside a step, and every candidate that is
  // one for its bond alone still bonded. Then the merge is skipped.
  std::vector<std::int64_t> next_prev;
  bool same_candidates = false;
  bool reused_candidates = false;  // this step's candidates are the last step's
  std::vector<Result> results;
  // Per thread, its share's tally of the pair forces and where its share of
  // the new contact list begins, each on its own cache lines.
  struct alignas(64) Tally {
    std::size_t existing = 0, broke = 0, offset = 0;
    bool same = true;
  };
  std::vector<Tally> tallies;
  // Which candidates act on each grain, for gathering the forces grain by
  // grain (in parallel): the candidates of grain i are
  // of_grain[grain_start[i] .. grain_start[i+1]), ordered by the other
  // grain's rank, each with kSecond set where grain i is its second.
  // Rebuilt when the candidate list or the ranks change (cand_of_index is
  // the list it was built for).
  std::vector<std::uint32_t> grain_start, of_grain;
  bool force_index_stale = true;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> cand_of_index;
  // One clipping scratch per thread, each on its own cache lines.
  struct alignas(64) Scratch {
    ClipScratch s;
  };
  std::vector<Scratch> scratch;

  std::uint64_t cycle = 0;
  double time = 0;

  // The fields of a checkpoint, in its order (World::save). Self is a const
  // Impl when writing. Not here: params (written first, to build the World),
  // the shapes (not plain data), the per-step work arrays and the scratch.
  template <class Self, class A>
  static void visit_state(Self& m, A& a) {
    for (auto* v : {&m.x, &m.y, &m.angle, &m.vx, &m.vy, &m.omega, &m.mass, &m.inertia, &m.bound, &m.rot_c, &m.rot_s,
                    &m.fx_ext, &m.fy_ext, &m.t_ext, &m.fx_c, &m.fy_c, &m.t_c, &m.ext2, &m.wall_fn, &m.x_build,
                    &m.y_build})
      a(*v);
    a(m.id);
    a(m.driven);
    a(m.order_key);
    a(m.rank);
    a(m.by_rank);
    a(m.vert_offset);
    a(m.wv);
    a(m.next_id);
    a(m.walls);
    a(m.wall_f);
    a(m.wall_nc);
    a(m.contacts);
    a(m.hist);
    a(m.wcontacts);
    a(m.whist);
    a(m.events);
    a(m.broken_tensile);
    a(m.broken_shear);
    a(m.pairs);
    a(m.witness);
    a(m.crossings);
    a(m.dirty);
    a(m.skin);
    a(m.builds);
    a(m.cycle);
    a(m.time);
  }

  explicit Impl(const WorldParams& p) : params(p) {
    if (!(p.depth > 0) || !std::isfinite(p.depth)) throw std::invalid_argument("dem: depth must be > 0");
    if (p.verlet_skin < 0) throw std::invalid_argument("dem: verlet_skin must be >= 0");
    if (p.threads < 1) throw std::invalid_argument("dem: threads must be >= 1");
    check_material(p.material);
    scratch.resize(static_cast<std::size_t>(p.threads));
  }

  std::size_t index_of(std::uint32_t gid) const {
    const auto it = std::lower_bound(id.begin(), id.end(), gid);
    if (it == id.end() || *it != gid) throw std::out_of_range("dem: no grain with id " + std::to_string(gid));
    return static_cast<std::size_t>(it - id.begin());
  }

  bool rank_before(std::uint32_t a, std::uint32_t b) const {
    return order_key[a] < order_key[b] || (order_key[a] == order_key[b] && id[a] < id[b]);
  }

  // The grain just appended (the last index) takes its place in the order.
  void rank_appended() {
    const auto i = static_cast<std::uint32_t>(id.size() - 1);
    const auto at = std::upper_bound(by_rank.begin(), by_rank.end(), i,
                                     [&](std::uint32_t a, std::uint32_t b) { return rank_before(a, b); });
    const auto from = static_cast<std::size_t>(at - by_rank.begin());
    by_rank.insert(at, i);
    rank.push_back(0);
    for (std::size_t r = from; r < by_rank.size(); ++r) rank[by_rank[r]] = static_cast<std::uint32_t>(r);
    force_index_stale = true;  // the gathering order follows the ranks
  }

  // Grain r removed (indices after it move down by one).
  void rank_removed(std::size_t r) {
    std::size_t w = 0;
    for (const std::uint32_t i : by_rank) {
      if (i == r) continue;
      by_rank[w++] = i > r ? i - 1 : i;
    }
    by_rank.resize(w);
    rank.resize(w);
    for (std::size_t q = 0; q < w; ++q) rank[by_rank[q]] = static_cast<std::uint32_t>(q);
    force_index_stale = true;
  }

  // The contact list in the rank order of its pairs (lower rank, then the
  // other), for the sums over it that a user sees: the same for any numbering.
  // (`hist` runs parallel to `contacts`, each pair from its lower rank.)
  std::vector<std::uint32_t> contacts_by_rank() const {
    std::vector<std::array<std::uint32_t, 3>> key(contacts.size());
    for (std::size_t k = 0; k < contacts.size(); ++k)
      key[k] = {rank[hist[k].ia], rank[hist[k].ib], static_cast<std::uint32_t>(k)};
    std::sort(key.begin(), key.end());
    std::vector<std::uint32_t> order(key.size());
    for (std::size_t k = 0; k < key.size(); ++k) order[k] = key[k][2];
    return order;
  }

  std::span<const Vec2> verts(std::size_t i) const {
    return {wv.data() + vert_offset[i], shapes[i].vertices().size()};
  }

  void set_rotation(std::size_t i) {
    rot_c[i] = std::cos(angle[i]);
    rot_s[i] = std::sin(angle[i]);
  }

  // Turns the orientation (rot_c, rot_s) by d (rad); `angle` is turned by
  // the caller. A step turns a grain by far less than 1e-3 rad, where the
  // series below are exact to roundoff (the first terms left out are
  // d^6/720 and d^7/5040) and cheaper than the sine and cosine of the angle;
  // one Newton step keeps c^2 + s^2 at 1, so that roundoff does not grow or
  // shrink the grains over millions of steps.
  void turn(std::size_t i, double d) {
    if (!(std::abs(d) < 1e-3)) {
      set_rotation(i);
      return;
    }
    const double d2 = d * d;
    const double cd = 1 - d2 * (0.5 - d2 * (1.0 / 24));
    const double sd = d * (1 - d2 * (1.0 / 6 - d2 * (1.0 / 120)));
    const double c = rot_c[i] * cd - rot_s[i] * sd;
    const double sn = rot_s[i] * cd + rot_c[i] * sd;
    const double f = 1.5 - 0.5 * (c * c + sn * sn);
    rot_c[i] = c * f;
    rot_s[i] = sn * f;
  }

  void update_vertices(std::size_t i) {
    const auto bv = shapes[i].vertices();
    if (bv.empty()) return;
    const double c = rot_c[i], s = rot_s[i];
    const Vec2 o{x[i], y[i]};
    Vec2* out = wv.data() + vert_offset[i];
    // The rotated vertices and their bounding box (polygon_extent2) in one pass.
    Vec2 lo = o + rotate(bv[0], c, s), hi = lo;
    out[0] = lo;
    for (std::size_t k = 1; k < bv.size(); ++k) {
      const Vec2 p = o + rotate(bv[k], c, s);
      out[k] = p;
      lo.x = std::min(lo.x, p.x);
      hi.x = std::max(hi.x, p.x);
      lo.y = std::min(lo.y, p.y);
      hi.y = std::max(hi.y, p.y);
    }
    const double side = std::max(hi.x - lo.x, hi.y - lo.y);
    ext2[i] = side * side;
  }

  void set_masses() {
    const double rho = params.material.density * params.depth;
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      mass[i] = shapes[i].area() * rho;
      inertia[i] = shapes[i].polar_moment() * rho;
    }
  }

  // ---- neighbour list -------------------------------------------------------
  bool needs_rebuild() const {
    if (dirty) return true;
    const double lim2 = 0.25 * skin * skin;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double dx = x[i] - x_build[i], dy = y[i] - y_build[i];
      if (dx * dx + dy * dy > lim2) return true;
    }
    return false;
  }

  void build_neighbours() {
    const std::size_t n = x.size();
    pairs.clear();
    x_build = x;
    y_build = y;
    dirty = false;
    ++builds;
    if (n == 0) return;
    if (skin == 0) {
      if (params.verlet_skin > 0) {
        skin = params.verlet_skin;
      } else {
        double sum = 0;
        for (const std::uint32_t i : by_rank) sum += bound[i];
        skin = 0.1 * 2 * sum / static_cast<double>(n);
      }
    }
    double r_max = 0, xmin = x[0], xmax = x[0], ymin = y[0], ymax = y[0];
    for (std::size_t i = 0; i < n; ++i) {
      r_max = std::max(r_max, bound[i]);
      xmin = std::min(xmin, x[i]);
      xmax = std::max(xmax, x[i]);
      ymin = std::min(ymin, y[i]);
      ymax = std::max(ymax, y[i]);
    }
    // Cells at least one interaction range wide, and not many more cells than grains.
    double h = 2 * r_max + skin;
    const double w = xmax - xmin, hgt = ymax - ymin;
    h = std::max(h, std::sqrt(w * hgt / (4.0 * static_cast<double>(n) + 16.0)));
    h = std::max(h, 1e-300);
    const std::size_t nx = static_cast<std::size_t>(w / h) + 1;
    const std::size_t ny = static_cast<std::size_t>(hgt / h) + 1;
    auto cell_of = [&](std::size_t i, std::size_t& cx, std::size_t& cy) {
      cx = std::min(nx - 1, static_cast<std::size_t>((x[i] - xmin) / h));
      cy = std::min(ny - 1, static_cast<std::size_t>((y[i] - ymin) / h));
    };
    cell_start.assign(nx * ny + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t cx, cy;
      cell_of(i, cx, cy);
      ++cell_start[cy * nx + cx + 1];
    }
    for (std::size_t c = 0; c < nx * ny; ++c) cell_start[c + 1] += cell_start[c];
    cell_items.assign(n, 0);
    {
      std::vector<std::size_t> fill(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t i = 0; i < n; ++i) {
        std::size_t cx, cy;
        cell_of(i, cx, cy);
        cell_items[fill[cy * nx + cx]++] = i;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t cx, cy;
      cell_of(i, cx, cy);
      const std::size_t x0 = cx > 0 ? cx - 1 : 0, x1 = std::min(nx - 1, cx + 1);
      const std::size_t y0 = cy > 0 ? cy - 1 : 0, y1 = std::min(ny - 1, cy + 1);
      for (std::size_t jy = y0; jy <= y1; ++jy)
        for (std::size_t jx = x0; jx <= x1; ++jx) {
          const std::size_t c = jy * nx + jx;
          for (std::size_t q = cell_start[c]; q < cell_start[c + 1]; ++q) {
            const std::size_t j = cell_items[q];
            if (j <= i) continue;
            const double dx = x[j] - x[i], dy = y[j] - y[i], r = bound[i] + bound[j] + skin;
            if (dx * dx + dy * dy < r * r) {
              // Each pair as (lower rank, higher rank): the same arithmetic
              // for any numbering of the grains.
              const auto lo = static_cast<std::uint32_t>(rank[i] < rank[j] ? i : j);
              const auto hi = static_cast<std::uint32_t>(rank[i] < rank[j] ? j : i);
              pairs.emplace_back(lo, hi);
            }
          }
        }
    }
    std::sort(pairs.begin(), pairs.end());
    witness.assign(pairs.size(), kNoWitness);
    crossings.assign(pairs.size(), CrossingEdges{});
    same_candidates = false;
  }

  // ---- geometry of a grain pair -----------------------------------------------
  // `sat` asks for the cheap rejection tests first (for pairs that did not
  // touch in the last step); `w`, if given, is the pair's witness, read and
  // updated; so are the crossing edges `e`. None changes the result, only
  // how fast it is found.
  ContactGeometry pair_geometry(std::size_t a, std::size_t b, ClipScratch& s, bool sat = true,
                                std::uint8_t* w = nullptr, CrossingEdges* e = nullptr) const {
    const Vec2 ca{x[a], y[a]}, cb{x[b], y[b]};
    const Vec2 d = cb - ca;
    const double r = bound[a] + bound[b];
    if (dot(d, d) >= r * r) return {};
    const bool da = shapes[a].is_disc(), db = shapes[b].is_disc();
    if (da && db) return disc_disc(ca, shapes[a].radius(), cb, shapes[b].radius());
    if (!da && db) return polygon_disc(verts(a), cb, shapes[b].radius());
    if (da && !db) {
      ContactGeometry g = polygon_disc(verts(b), ca, shapes[a].radius());
      g.normal = -g.normal;
      std::swap(g.chord_start, g.chord_end);
      return g;
    }
    if (sat && (d.x != 0 || d.y != 0) && separated(a, b, ca, d, w)) return {};
    CrossingEdges unknown;
    return polygon_polygon(verts(a), ca, verts(b), cb, s, {bound[a], ext2[a], ext2[b]}, e != nullptr ? *e : unknown);
  }

  // Cheap rejection (separating-axis tests): most pairs whose bounding
  // circles overlap do not touch. The witness first (an edge line that
  // separated the pair before); then the line of centres, projected on d
  // itself, not normalised (the order is the same); then the edge lines at
  // the two extreme vertices along it, A's (all of B outside one of them)
  // and B's (all of A outside one of them), each test starting from the other
  // body's extreme vertex, which is nearly always inside when the bodies
  // touch. A separating line leaves at most a zero-area overlap (every vertex
  // of the other body on or outside it), far below the clipping's touching
  // threshold: the contact is the same as without the tests.
  bool separated(std::size_t a, std::size_t b, Vec2 ca, Vec2 d, std::uint8_t* w) const {
    const std::span<const Vec2> va = verts(a), vb = verts(b);
    const std::size_t na = va.size(), nb = vb.size();
    // True when no vertex of q is strictly inside the line through p0
    // along e (the polygon's inside is on the left).
    const auto all_outside = [](Vec2 p0, Vec2 e, std::span<const Vec2> q, std::size_t first) {
      if (cross(e, q[first] - p0) > 0) return false;
      for (const Vec2& v : q)
        if (cross(e, v - p0) > 0) return false;
      return true;
    };
    const auto edge_separates = [&](std::uint8_t code) {
      if (code < kEdgeOfB) {
        const std::size_t k = code;
        return k < na && all_outside(va[k], va[k + 1 == na ? 0 : k + 1] - va[k], vb, 0);
      }
      const std::size_t k = code - kEdgeOfB;
      return k < nb && all_outside(vb[k], vb[k + 1 == nb ? 0 : k + 1] - vb[k], va, 0);
    };
    if (w != nullptr && *w != kNoWitness && edge_separates(*w)) return true;
    double a_max = -std::numeric_limits<double>::max();
    std::size_t ia = 0;
    for (std::size_t k = 0; k < na; ++k) {
      const double q = dot(va[k] - ca, d);
      if (q > a_max) {
        a_max = q;
        ia = k;
      }
    }
    double b_min = std::numeric_limits<double>::max();
    std::size_t jb = 0;
    for (std::size_t k = 0; k < nb; ++k) {
      const double q = dot(vb[k] - ca, d);
      if (q < b_min) {
        b_min = q;
        jb = k;
      }
    }
    if (a_max <= b_min) return true;
    const auto found = [&](std::uint8_t code) {
      if (w != nullptr) *w = code;
      return true;
    };
    {
      const std::size_t im = ia == 0 ? na - 1 : ia - 1, ip = ia + 1 == na ? 0 : ia + 1;
      const Vec2 p = va[ia], pm = va[im], pp = va[ip];
      if (all_outside(pm, p - pm, vb, jb)) return found(static_cast<std::uint8_t>(im));
      if (all_outside(p, pp - p, vb, jb)) return found(static_cast<std::uint8_t>(ia));
    }
    {
      const std::size_t jm = jb == 0 ? nb - 1 : jb - 1, jp = jb + 1 == nb ? 0 : jb + 1;
      const Vec2 p = vb[jb], pm = vb[jm], pp = vb[jp];
      if (all_outside(pm, p - pm, va, ia)) return found(static_cast<std::uint8_t>(kEdgeOfB + jm));
      if (all_outside(p, pp - p, va, ia)) return found(static_cast<std::uint8_t>(kEdgeOfB + jb));
    }
    return false;
  }

  Vec2 body_to_world(std::size_t i, Vec2 p) const {
    return Vec2{x[i], y[i]} + rotate(p, rot_c[i], rot_s[i]);
  }
  Vec2 world_to_body(std::size_t i, Vec2 p) const {
    return rotate(p - Vec2{x[i], y[i]}, rot_c[i], -rot_s[i]);
  }

  // The mass that a force along `dir`, acting at the arms ra and rb from the
  // centroids, meets: both grains' translation and rotation, a driven grain
  // being immovable. Off the line of centres, rotation makes it up to some
  // three times smaller than the translational reduced mass. A dashpot rated
  // on that larger mass damps its contact beyond the fraction asked for, and
  // at "critical" damping it blew a ring up (dem_adapter/README.md).
  double effective_mass(std::size_t a, std::size_t b, Vec2 ra, Vec2 rb, Vec2 dir) const {
    const auto compliance = [&](std::size_t i, Vec2 r) {
      if (driven[i]) return 0.0;
      const double arm = cross(r, dir);
      return 1 / mass[i] + arm * arm / inertia[i];
    };
    const double c = compliance(a, ra) + compliance(b, rb);
    return c > 0 ? 1 / c : mass[a] * mass[b] / (mass[a] + mass[b]);  // both driven: nothing moves
  }

  // ---- the contact law of one grain pair ---------------------------------------
  void pair_force(std::size_t k, double dt, ClipScratch& s) {
    // Only the flags are reset: a pair apart (most candidates) writes nothing
    // else, and every field read for a contact is written below.
    Result& res = results[k];
    res.exists = false;
    res.broke = false;
    const std::size_t a = cand[k].first, b = cand[k].second;
    const History* prev = cand_prev[k] >= 0 ? &hist[static_cast<std::size_t>(cand_prev[k])] : nullptr;
    const bool bonded = prev != nullptr && prev->bonded;
    // A pair that touched in the last step nearly always still does: straight
    // to the overlap, from its crossing edges if they still hold.
    std::uint8_t* w = cand_pair[k] >= 0 ? &witness[static_cast<std::size_t>(cand_pair[k])] : nullptr;
    CrossingEdges* e = cand_pair[k] >= 0 ? &crossings[static_cast<std::size_t>(cand_pair[k])] : nullptr;
    const bool beam = bonded && prev->width > 0;
    // (One expression, so that the geometry is built in place.)
    ContactGeometry g = beam ? ContactGeometry{} : pair_geometry(a, b, s, prev == nullptr, w, e);
    if (!g.touching && !bonded) return;  // (a beam bond is bonded)

    const MaterialParams& m = params.material;
    History h = prev != nullptr ? *prev : History{};
    h.ia = static_cast<std::uint32_t>(a);
    h.ib = static_cast<std::uint32_t>(b);
    const Vec2 ca{x[a], y[a]}, cb{x[b], y[b]};

    Vec2 n, p;
    double un;
    double bend_moment = 0;  // N m, on a (minus it on b)
    if (beam) {
      // The normal as each grain carries it; their bisector is the bond's,
      // the angle between them the grains' relative turn since bonding.
      const Vec2 na = rotate(h.normal, rot_c[a], rot_s[a]), nb = rotate(h.normal_b, rot_c[b], rot_s[b]);
      n = unit(na + nb);
      const Vec2 pa = body_to_world(a, h.anchor_a), pb = body_to_world(b, h.anchor_b);
      p = 0.5 * (pa + pb);
      un = -dot(pb - pa, n);
      // Below 0.1 rad, s + s^3 / 6 of the turn's sine s is its angle to 1e-5
      // relative (and much cheaper than atan2, which has slow paths in libm).
      const double sin_turn = cross(na, nb), cos_turn = dot(na, nb);
      const double turn = std::abs(sin_turn) < 0.1 && cos_turn > 0
                              ? sin_turn * (1 + sin_turn * sin_turn / 6)
                              : std::atan2(sin_turn, cos_turn);
      bend_moment = m.normal_stiffness * h.width * h.width / 12 * turn;
    } else if (g.touching) {
      n = g.normal;
      p = g.point;
      un = g.overlap;
    } else {
      // A bonded pair apart: the last normal, turned with the pair's mean
      // rotation; the signed overlap is minus the anchors' gap along it.
      const double turn = 0.5 * (omega[a] + omega[b]) * dt;
      n = rotate(h.normal, std::cos(turn), std::sin(turn));
      const Vec2 pa = body_to_world(a, h.anchor_a), pb = body_to_world(b, h.anchor_b);
      p = 0.5 * (pa + pb);
      un = std::min(0.0, -dot(pb - pa, n));
    }
    Vec2 t, ra, rb;
    double vn = 0, vt = 0;
    const auto kinematics = [&] {
      t = perp(n);
      ra = p - ca;
      rb = p - cb;
      const Vec2 va{vx[a] - omega[a] * ra.y, vy[a] + omega[a] * ra.x};
      const Vec2 vb{vx[b] - omega[b] * rb.y, vy[b] + omega[b] * rb.x};
      const Vec2 vrel = vb - va;
      vn = dot(vrel, n);
      vt = dot(vrel, t);
    };
    kinematics();

    double fs = h.fs - m.shear_stiffness * vt * dt;
    double fn_el = m.normal_stiffness * un;
    bool still_bonded = bonded;
    if (bonded) {
      if (un < 0 && -fn_el > h.tensile_strength) {
        still_bonded = false;
        res.broke = true;
        res.type = BreakType::tensile;
      } else if (std::abs(fs) > h.shear_strength + (h.shear_friction ? m.friction * std::max(fn_el, 0.0) : 0.0)) {
        still_bonded = false;
        res.broke = true;
        res.type = BreakType::shear;
      }
    }
    if (res.broke && beam) {
      // From the break on, an ordinary contact: the shapes' geometry.
      g = pair_geometry(a, b, s, true, w, e);
      if (g.touching) {
        n = g.normal;
        p = g.point;
        kinematics();
        fs = h.fs - m.shear_stiffness * vt * dt;
      }
    }
    if (!still_bonded && !g.touching) {
      // A bond that broke apart leaves no contact behind.
      res.exists = false;
      res.rec.a = std::min(id[a], id[b]);
      res.rec.b = std::max(id[a], id[b]);
      res.rec.point = p;
      return;
    }
    if (!still_bonded) fn_el = m.normal_stiffness * g.overlap;

    // Rated on the contact's final geometry. Without dashpots (the default)
    // the effective masses and square roots are skipped.
    const double cn = m.normal_viscous_damping == 0
                          ? 0.0
                          : 2 * m.normal_viscous_damping *
                                std::sqrt(effective_mass(a, b, ra, rb, n) * m.normal_stiffness);
    const double cs = m.shear_viscous_damping == 0
                          ? 0.0
                          : 2 * m.shear_viscous_damping *
                                std::sqrt(effective_mass(a, b, ra, rb, t) * m.shear_stiffness);
    double fn = fn_el - cn * vn;
    bool sliding = false;
    double fs_total;
    if (still_bonded) {
      fs_total = fs - cs * vt;
    } else {
      fn = std::max(fn, 0.0);
      fs_total = coulomb_shear(fs, m.friction * std::max(fn_el, 0.0), cs * vt, sliding);
    }

    h.fs = fs;
    if (!(beam && still_bonded)) {
      h.normal = n;
      h.width = 0;
    }
    h.bonded = still_bonded;
    const Vec2 f = fn * n + fs_total * t;
    res.exists = true;
    res.hist = h;
    res.force = f;
    res.torque_b = cross(rb, f);
    res.torque_a = -cross(ra, f);
    if (still_bonded && beam) {
      res.torque_a += bend_moment;
      res.torque_b -= bend_moment;
    }
    Contact& c = res.rec;
    c.a = id[a];
    c.b = id[b];
    c.point = p;
    c.normal = n;
    c.branch = cb - ca;
    c.overlap = still_bonded ? un : g.overlap;
    c.normal_force = fn;
    c.shear_force = fs_total;
    c.bonded = still_bonded;
    c.sliding = sliding;
    c.fallback = g.fallback;
    if (c.a > c.b) flip(c);
  }

  // Candidates: the neighbour pairs plus every bonded pair (a bond is
  // followed even if its grains drifted out of the list's range), ascending,
  // each with its entry in the previous step's history (or -1). One merge of
  // the two ascending lists.
  void build_candidates() {
    reused_candidates = same_candidates;
    if (same_candidates) {
      // Copied, not swapped: each vector keeps the capacity it grew to, so
      // that steady steps allocate nothing.
      cand_prev.assign(next_prev.begin(), next_prev.end());
      return;
    }
    cand.clear();
    cand_prev.clear();
    cand_pair.clear();
    const std::size_t nh = hist.size();
    std::size_t q = 0;
    for (std::size_t ip = 0; ip < pairs.size(); ++ip) {
      const auto& pr = pairs[ip];
      while (q < nh && pair_less(hist[q].ia, hist[q].ib, pr.first, pr.second)) {
        if (hist[q].bonded) {
          cand.emplace_back(hist[q].ia, hist[q].ib);
          cand_prev.push_back(static_cast<std::int64_t>(q));
          cand_pair.push_back(-1);
        }
        ++q;
      }
      cand.push_back(pr);
      cand_pair.push_back(static_cast<std::int64_t>(ip));
      if (q < nh && hist[q].ia == pr.first && hist[q].ib == pr.second) {
        cand_prev.push_back(static_cast<std::int64_t>(q));
        ++q;
      } else {
        cand_prev.push_back(-1);
      }
    }
    for (; q < nh; ++q)
      if (hist[q].bonded) {
        cand.emplace_back(hist[q].ia, hist[q].ib);
        cand_prev.push_back(static_cast<std::int64_t>(q));
        cand_pair.push_back(-1);
      }
  }

  void build_force_index() {
    const std::size_t n = x.size();
    if (!force_index_stale && grain_start.size() == n + 1 && (reused_candidates || cand == cand_of_index)) return;
    cand_of_index = cand;
    force_index_stale = false;
    grain_start.assign(n + 1, 0);
    for (const auto& c : cand) {
      ++grain_start[c.first + 1];
      ++grain_start[c.second + 1];
    }
    for (std::size_t i = 0; i < n; ++i) grain_start[i + 1] += grain_start[i];
    of_grain.resize(2 * cand.size());
    std::vector<std::uint32_t> fill(grain_start.begin(), grain_start.end() - 1);
    for (std::size_t k = 0; k < cand.size(); ++k) {
      of_grain[fill[cand[k].first]++] = static_cast<std::uint32_t>(k);
      of_grain[fill[cand[k].second]++] = static_cast<std::uint32_t>(k) | kSecond;
    }
    // A grain has a handful of candidates: insertion sort by the other's rank.
    for (std::size_t i = 0; i < n; ++i) {
      const auto other_rank = [&](std::uint32_t e) {
        const auto& c = cand[e & ~kSecond];
        return rank[(e & kSecond) != 0 ? c.first : c.second];
      };
      for (std::uint32_t q = grain_start[i] + 1; q < grain_start[i + 1]; ++q) {
        const std::uint32_t k = of_grain[q];
        const std::uint32_t rk = other_rank(k);
        std::uint32_t p = q;
        for (; p > grain_start[i] && other_rank(of_grain[p - 1]) > rk; --p) of_grain[p] = of_grain[p - 1];
        of_grain[p] = k;
      }
    }
  }

  // The contact forces on grain i, summed in the order of the other grains'
  // ranks: those before it (it is the second of their pairs), then those
  // after it, as a serial loop over the pairs in rank order would.
  void gather_forces(std::size_t i) {
    double fx = 0, fy = 0, tq = 0;
    for (std::uint32_t q = grain_start[i]; q < grain_start[i + 1]; ++q) {
      const std::uint32_t e = of_grain[q];
      const Result& r = results[e & ~kSecond];
      if (!r.exists) continue;
      if ((e & kSecond) != 0) {
        fx += r.force.x;
        fy += r.force.y;
        tq += r.torque_b;
      } else {
        fx -= r.force.x;
        fy -= r.force.y;
        tq += r.torque_a;
      }
    }
    fx_c[i] = fx;
    fy_c[i] = fy;
    t_c[i] = tq;
  }

  // In candidate order, after the pair forces: where each thread's share of
  // the new contact list and history begins, their sizes, and the events.
  void begin_collect(std::size_t shares) {
    std::size_t total = 0, broke = 0;
    bool same = true;
    for (std::size_t k = 0; k < shares; ++k) {
      Tally& t = tallies[k];
      t.offset = total;
      total += t.existing;
      broke += t.broke;
      same &= t.same;
    }
    contacts.resize(total);
    hist_next.resize(total);
    next_prev.resize(cand.size());
    same_candidates = same;
    if (broke == 0) return;
    // The step's breaks in the rank order of their pairs.
    std::vector<std::array<std::uint32_t, 3>> order;
    for (std::size_t k = 0; k < cand.size(); ++k)
      if (results[k].broke) order.push_back({rank[cand[k].first], rank[cand[k].second], static_cast<std::uint32_t>(k)});
    std::sort(order.begin(), order.end());
    for (const auto& o : order) {
      const Result& r = results[o[2]];
      events.push_back({cycle, r.rec.a, r.rec.b, r.rec.point, r.type});
      (r.type == BreakType::tensile ? broken_tensile : broken_shear)++;
    }
  }

  // One thread's share of the new contact list and history: candidates
  // k0 .. k1, written from `offset` on.
  void collect_range(std::size_t k0, std::size_t k1, std::size_t offset) {
    for (std::size_t k = k0; k < k1; ++k) {
      const Result& r = results[k];
      if (!r.exists) {
        next_prev[k] = -1;
        continue;
      }
      next_prev[k] = static_cast<std::int64_t>(offset);
      contacts[offset] = r.rec;
      hist_next[offset] = r.hist;
      ++offset;
    }
  }

  // One cycle's forces and motion, in one parallel region. Each thread owns
  // an equal share of the candidates and the grains that come first in them,
  // for every pass: the pair forces, its share of the new contact list, the
  // forces gathered on its grains and their motion (with walls, the wall
  // contacts on one thread in between). What a thread writes in one step is
  // then mostly what it reads in the next, and little has to move between the
  // cores' caches, provided the grains are numbered along space (as the
  // specimen placement numbers them); numbered at random, the pairs of a
  // share reach grains everywhere. Every sum runs in the same order for any
  // number of threads.
  void forces_and_motion(double dt) {
    build_candidates();
    build_force_index();
    results.resize(cand.size());
    const std::size_t nc = cand.size(), n = x.size();
    const int team = params.threads > 1 && nc > params.parallel_min_pairs ? params.threads : 1;
    tallies.resize(static_cast<std::size_t>(team));
#pragma omp parallel num_threads(team) if (team > 1)
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
      const auto grain_at = [&](std::size_t share) -> std::size_t {
        if (share == 0) return 0;
        if (share == nt) return n;
        if (nc == 0) return n * share / nt;
        return cand[nc * share / nt].first;
      };
      const std::size_t k0 = nc * t / nt, k1 = nc * (t + 1) / nt, g0 = grain_at(t), g1 = grain_at(t + 1);
      ClipScratch& s = scratch[t].s;
      Tally mine;
      for (std::size_t k = k0; k < k1; ++k) {
        pair_force(k, dt, s);
        const Result& r = results[k];
        mine.existing += r.exists ? 1 : 0;
        mine.broke += r.broke ? 1 : 0;
        if (cand_pair[k] < 0) mine.same &= r.exists && r.hist.bonded;
      }
      tallies[t] = mine;
#pragma omp barrier
#pragma omp single
      begin_collect(nt);  // (the team may be smaller than asked for)
      collect_range(k0, k1, tallies[t].offset);
      if (walls.empty()) {
        // No wall forces to wait for: gather and move each grain in one pass.
        for (std::size_t i = g0; i < g1; ++i) {
          gather_forces(i);
          integrate_one(i, dt);
        }
      } else {
        for (std::size_t i = g0; i < g1; ++i) gather_forces(i);
#pragma omp barrier
#pragma omp single
        wall_contacts(dt);
        for (std::size_t i = g0; i < g1; ++i) integrate_one(i, dt);
      }
    }
    hist.swap(hist_next);
    if (walls.empty()) wall_contacts(dt);  // clears the wall records
  }

  // ---- walls ----------------------------------------------------------------
  void wall_contacts(double dt) {
    const MaterialParams& m = params.material;
    std::vector<History>& next = whist_next;
    std::vector<WallContact>& recs = wrecs_next;
    next.clear();
    recs.clear();
    std::size_t q = 0;
    ClipScratch& s = scratch[0].s;
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const Wall& wl = walls[w];
      wall_fn[w] = 0;
      wall_f[w] = {};
      wall_nc[w] = 0;
      const double mu = wl.friction >= 0 ? wl.friction : m.friction;
      // The grains within reach of the wall, found in memory order, then
      // taken in rank order: the wall's force is a sum over them.
      near_wall.clear();
      for (std::size_t i = 0; i < x.size(); ++i)
        if (dot(Vec2{x[i], y[i]} - wl.point, wl.normal) < bound[i]) near_wall.push_back(static_cast<std::uint32_t>(i));
      std::sort(near_wall.begin(), near_wall.end(), [&](std::uint32_t a, std::uint32_t b) { return rank[a] < rank[b]; });
      for (const std::uint32_t gi : near_wall) {
        const std::size_t i = gi;
        const Vec2 c{x[i], y[i]};
        const ContactGeometry g = shapes[i].is_disc() ? halfplane_disc(wl.point, wl.normal, c, shapes[i].radius())
                                                       : halfplane_polygon(wl.point, wl.normal, verts(i), c, s);
        if (!g.touching) continue;
        while (q < whist.size() && pair_less(whist[q].ia, rank[whist[q].ib], static_cast<std::uint32_t>(w), rank[i]))
          ++q;
        History h;
        if (q < whist.size() && whist[q].ia == w && whist[q].ib == i) h = whist[q];
        h.ia = static_cast<std::uint32_t>(w);
        h.ib = static_cast<std::uint32_t>(i);
        const Vec2 n = g.normal, t = perp(n), r = g.point - c;
        const Vec2 vg{vx[i] - omega[i] * r.y, vy[i] + omega[i] * r.x};
        const Vec2 vrel = vg - wl.velocity;
        const double vn = dot(vrel, n), vt = dot(vrel, t);
        // The grain's mass along n and t at the contact point (the wall does not move in response).
        const auto meff = [&](Vec2 dir) {
          const double arm = cross(r, dir);
          return driven[i] ? mass[i] : 1 / (1 / mass[i] + arm * arm / inertia[i]);
        };
        const double cn = m.normal_viscous_damping == 0
                              ? 0.0
                              : 2 * m.normal_viscous_damping * std::sqrt(meff(n) * m.normal_stiffness);
        const double cs = m.shear_viscous_damping == 0
                              ? 0.0
                              : 2 * m.shear_viscous_damping * std::sqrt(meff(t) * m.shear_stiffness);
        const double fn_el = m.normal_stiffness * g.overlap;
        const double fn = std::max(0.0, fn_el - cn * vn);
        double fs = h.fs - m.shear_stiffness * vt * dt;
        bool sliding = false;
        const double fs_total = coulomb_shear(fs, mu * fn_el, cs * vt, sliding);
        h.fs = fs;
        h.normal = n;
        const Vec2 f = fn * n + fs_total * t;
        fx_c[i] += f.x;
        fy_c[i] += f.y;
        t_c[i] += cross(r, f);
        wall_fn[w] += fn;
        wall_f[w] = wall_f[w] - f;
        ++wall_nc[w];
        next.push_back(h);
        WallContact wc;
        wc.wall = static_cast<std::uint32_t>(w);
        wc.grain = id[i];
        wc.point = g.point;
        wc.normal = n;
        wc.overlap = g.overlap;
        wc.normal_force = fn;
        wc.shear_force = fs_total;
        wc.sliding = sliding;
        recs.push_back(wc);
      }
    }
    whist.swap(next);
    wcontacts.swap(recs);
  }

  void move_walls(double dt) {
    const double kn = params.material.normal_stiffness;
    for (std::size_t w = 0; w < walls.size(); ++w) {
      Wall& wl = walls[w];
      if (wl.mode == WallMode::fixed) {
        wl.velocity = {};
        continue;
      }
      if (wl.mode == WallMode::servo) {
        const double target = wl.target_stress * wl.length * params.depth;
        const double err = target - wall_fn[w];  // > 0: push towards the grains
        double v = wl.servo_gain * err / (kn * std::max(1, wall_nc[w]) * dt);
        v = std::clamp(v, -wl.max_speed, wl.max_speed);
        wl.velocity = v * wl.normal;
      }
      wl.point = wl.point + dt * wl.velocity;
    }
  }

  void integrate_one(std::size_t i, double dt) {
    const double alpha = params.material.local_damping;
    const Vec2 g = params.gravity;
    if (!driven[i]) {
      double fx = fx_c[i] + fx_ext[i] + mass[i] * g.x;
      double fy = fy_c[i] + fy_ext[i] + mass[i] * g.y;
      double tq = t_c[i] + t_ext[i];
      if (alpha > 0) {
        fx -= alpha * std::abs(fx) * sgn(vx[i]);
        fy -= alpha * std::abs(fy) * sgn(vy[i]);
        tq -= alpha * std::abs(tq) * sgn(omega[i]);
      }
      vx[i] += fx / mass[i] * dt;
      vy[i] += fy / mass[i] * dt;
      omega[i] += tq / inertia[i] * dt;
    }
    x[i] += vx[i] * dt;
    y[i] += vy[i] * dt;
    angle[i] += omega[i] * dt;
    turn(i, omega[i] * dt);
    update_vertices(i);
  }

  void step(double dt) {
    if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("dem step: dt must be > 0");
    if (needs_rebuild()) build_neighbours();
    forces_and_motion(dt);
    move_walls(dt);
    ++cycle;
    time += dt;
  }

  std::size_t bond_all(const BondParams& bp) {
    if (!(bp.tensile_strength >= 0) || !(bp.shear_strength >= 0))
      throw std::invalid_argument("dem bonds: strengths must be >= 0");
    if (needs_rebuild()) build_neighbours();
    std::vector<History> nh;
    std::vector<Contact> nc;
    std::size_t created = 0, q = 0;
    ClipScratch& s = scratch[0].s;
    auto flush_until = [&](std::uint32_t a, std::uint32_t b) {
      while (q < hist.size() && pair_less(hist[q].ia, hist[q].ib, a, b)) {
        nh.push_back(hist[q]);
        nc.push_back(contacts[q]);
        ++q;
      }
    };
    for (const auto& pr : pairs) {
      const ContactGeometry g = pair_geometry(pr.first, pr.second, s);
      flush_until(pr.first, pr.second);
      const bool have = q < hist.size() && hist[q].ia == pr.first && hist[q].ib == pr.second;
      if (!g.touching) continue;
      History h = have ? hist[q] : History{};
      Contact c = have ? contacts[q] : Contact{};
      if (have) ++q;
      if (!h.bonded) {
        ++created;
        h.ia = pr.first;
        h.ib = pr.second;
        h.bonded = true;
        h.normal = g.normal;
        h.anchor_a = world_to_body(pr.first, g.point + (0.5 * g.overlap) * g.normal);
        h.anchor_b = world_to_body(pr.second, g.point - (0.5 * g.overlap) * g.normal);
        if (bp.model == BondModel::beam) {
          h.normal = rotate(g.normal, rot_c[pr.first], -rot_s[pr.first]);
          h.normal_b = rotate(g.normal, rot_c[pr.second], -rot_s[pr.second]);
          h.width = std::min(shapes[pr.first].equivalent_diameter(), shapes[pr.second].equivalent_diameter());
        }
        h.tensile_strength = bp.tensile_strength;
        h.shear_strength = bp.shear_strength;
        h.shear_friction = bp.shear_law == BondShearLaw::mohr_coulomb;
        c.a = id[pr.first];
        c.b = id[pr.second];
        c.point = g.point;
        c.normal = g.normal;
        c.branch = Vec2{x[pr.second], y[pr.second]} - Vec2{x[pr.first], y[pr.first]};
        c.overlap = g.overlap;
        c.bonded = true;
        c.fallback = g.fallback;
        if (c.a > c.b) flip(c);
      }
      nh.push_back(h);
      nc.push_back(c);
    }
    flush_until(kNone, kNone);
    hist.swap(nh);
    same_candidates = false;
    contacts.swap(nc);
    return created;
  }

  void remove_index(std::size_t r) {
    auto erase = [r](auto& v) { v.erase(v.begin() + static_cast<std::ptrdiff_t>(r)); };
    const std::size_t nv = shapes[r].vertices().size();
    const std::size_t off = vert_offset[r];
    wv.erase(wv.begin() + static_cast<std::ptrdiff_t>(off), wv.begin() + static_cast<std::ptrdiff_t>(off + nv));
    for (std::size_t i = r + 1; i < vert_offset.size(); ++i) vert_offset[i] -= nv;
    erase(vert_offset);
    erase(id);
    erase(x);
    erase(y);
    erase(angle);
    erase(rot_c);
    erase(rot_s);
    erase(vx);
    erase(vy);
    erase(omega);
    erase(mass);
    erase(inertia);
    erase(bound);
    erase(ext2);
    erase(fx_ext);
    erase(fy_ext);
    erase(t_ext);
    erase(fx_c);
    erase(fy_c);
    erase(t_c);
    erase(driven);
    erase(order_key);
    erase(shapes);
    const auto ri = static_cast<std::uint32_t>(r);
    auto fix = [ri](std::uint32_t& v) {
      if (v > ri) --v;
    };
    std::size_t w = 0;
    for (std::size_t k = 0; k < hist.size(); ++k) {
      if (hist[k].ia == ri || hist[k].ib == ri) continue;
      hist[w] = hist[k];
      contacts[w] = contacts[k];
      fix(hist[w].ia);
      fix(hist[w].ib);
      ++w;
    }
    hist.resize(w);
    same_candidates = false;
    contacts.resize(w);
    w = 0;
    for (std::size_t k = 0; k < whist.size(); ++k) {
      if (whist[k].ib == ri) continue;
      whist[w] = whist[k];
      wcontacts[w] = wcontacts[k];
      fix(whist[w].ib);
      ++w;
    }
    whist.resize(w);
    wcontacts.resize(w);
    dirty = true;
    rank_removed(r);
  }
};

#pragma GCC diagnostic pop

}  // namespace bdl::dem
