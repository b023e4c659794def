#include "bdl/dem/contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bdl::dem {

namespace {

using Vertex = ClipScratch::Vertex;

// One Sutherland-Hodgman step: keeps the part of `in` (n vertices) where
// inside(p) >= 0 and writes it to `out` (room for 2n vertices); returns how
// many it wrote. Each vertex carries the tag of the edge that arrives at it;
// the piece of the boundary created along the clipping line gets `line_tag`.
template <class Inside>
std::size_t clip_step(const Vertex* in, std::size_t n, Vertex* out, Inside inside, int line_tag) {
  if (n == 0) return 0;
  std::size_t m = 0;
  Vertex s = in[n - 1];
  double ds = inside(s.p);
  for (std::size_t k = 0; k < n; ++k) {
    const Vertex e = in[k];
    const double de = inside(e.p);
    if (de >= 0) {
      if (ds < 0) {
        const double t = ds / (ds - de);
        out[m++] = {s.p + t * (e.p - s.p), line_tag};
      }
      out[m++] = e;
    } else if (ds >= 0) {
      const double t = ds / (ds - de);
      out[m++] = {s.p + t * (e.p - s.p), e.tag};
    }
    s = e;
    ds = de;
  }
  return m;
}

// The same step with the inside values of the vertices given: d[k] is
// inside(in[k].p).
std::size_t clip_step_given(const Vertex* in, const double* d, std::size_t n, Vertex* out, int line_tag) {
  if (n == 0) return 0;
  // Without branches on the signs (they are hard to predict): every vertex
  // writes its crossing point and itself, and the count moves past what is
  // kept. A crossing point is computed as the branching form computes it.
  std::size_t m = 0;
  Vec2 sp = in[n - 1].p;
  double ds = d[n - 1];
  for (std::size_t k = 0; k < n; ++k) {
    const Vertex e = in[k];
    const double de = d[k];
    const bool e_in = de >= 0, s_in = ds >= 0;
    const double t = ds / (ds - de);
    out[m] = {sp + t * (e.p - sp), e_in ? line_tag : e.tag};
    m += e_in != s_in ? 1 : 0;
    out[m] = e;
    m += e_in ? 1 : 0;
    sp = e.p;
    ds = de;
  }
  return m;
}

// Drops vertices whose arriving edge has (numerically) no length: they come
// from a clipping line through an existing vertex and would fake crossings.
// Returns the new count.
std::size_t drop_repeats(Vertex* v, std::size_t n, double eps2) {
  if (n < 2) return n;
  std::size_t w = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 prev = w == 0 ? v[n - 1].p : v[w - 1].p;
    const Vec2 d = v[k].p - prev;
    if (w > 0 && dot(d, d) <= eps2) continue;
    v[w++] = v[k];
  }
  n = w;
  while (n >= 2) {
    const Vec2 d = v[0].p - v[n - 1].p;
    if (dot(d, d) > eps2) break;
    --n;
  }
  return n;
}

double shoelace(const Vertex* v, std::size_t n) {
  if (n < 3) return 0;
  const Vec2 o = v[0].p;
  double a2 = 0;
  for (std::size_t k = 1; k + 1 < n; ++k) a2 += cross(v[k].p - o, v[k + 1].p - o);
  return 0.5 * a2;
}

Vec2 vertex_centroid(const Vertex* v, std::size_t n) {
  const Vec2 o = v[0].p;
  double a2 = 0, cx = 0, cy = 0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const Vec2 p = v[k].p - o, q = v[k + 1].p - o;
    const double c = cross(p, q);
    a2 += c;
    cx += (p.x + q.x) * c;
    cy += (p.y + q.y) * c;
  }
  if (a2 == 0) return o;
  return o + Vec2{cx / (3 * a2), cy / (3 * a2)};
}

double extent2(std::span<const Vec2> a) {
  double xmin = a[0].x, xmax = a[0].x, ymin = a[0].y, ymax = a[0].y;
  for (const auto& p : a) {
    xmin = std::min(xmin, p.x);
    xmax = std::max(xmax, p.x);
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  const double s = std::max(xmax - xmin, ymax - ymin);
  return s * s;
}

// The contact of a two-crossing overlap of `area` (m^2) whose subject's
// boundary enters the clipper at p_ba and leaves it at p_ab; false (g
// untouched) when the chord is too short to give a normal.
bool chord_contact(Vec2 p_ba, Vec2 p_ab, double area, double scale2, bool first_is_subject, ContactGeometry& g) {
  // The subject's chain runs counter-clockwise from p_ba to p_ab and lies on
  // the far (clipper's) side of the chord, so perp_cw(p_ab - p_ba) points from
  // the subject into the clipper.
  const Vec2 c = p_ab - p_ba;
  const double len = norm(c);
  if (!(len * len > 1e-20 * scale2)) return false;
  Vec2 nrm{c.y / len, -c.x / len};
  if (!first_is_subject) nrm = -nrm;
  g.touching = true;
  g.area = area;
  g.normal = nrm;
  g.chord = len;
  g.chord_start = first_is_subject ? p_ba : p_ab;
  g.chord_end = first_is_subject ? p_ab : p_ba;
  g.point = 0.5 * (p_ab + p_ba);
  g.overlap = area / len;
  return true;
}

// From the overlap polygon `v` (tags < n_first belong to the first body's
// boundary) to the contact: chord, normal, point and overlap. `fallback_normal`
// is used when the boundaries do not cross exactly twice.
ContactGeometry finish(const Vertex* v, std::size_t n, int n_first, double scale2, Vec2 fallback_normal,
                       bool first_is_subject) {
  ContactGeometry g;
  if (n < 3) return g;
  const double area = shoelace(v, n);
  if (!(area > 1e-14 * scale2)) return g;
  // Crossings: where the boundary switches from one body to the other.
  int n_ab = 0, n_ba = 0;
  Vec2 p_ab, p_ba;  // subject -> clipper and clipper -> subject
  for (std::size_t k = 0; k < n; ++k) {
    const bool in_subject = v[k].tag < n_first;
    const bool out_subject = v[k + 1 == n ? 0 : k + 1].tag < n_first;
    if (in_subject && !out_subject) {
      ++n_ab;
      p_ab = v[k].p;
    } else if (!in_subject && out_subject) {
      ++n_ba;
      p_ba = v[k].p;
    }
  }
  g.area = area;
  if (n_ab == 1 && n_ba == 1 && chord_contact(p_ba, p_ab, area, scale2, first_is_subject, g)) return g;
  // Fallback: normal given, overlap = area / width across it.
  const Vec2 t = perp(fallback_normal);
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  Vec2 plo, phi;
  for (std::size_t k = 0; k < n; ++k) {
    const Vertex& p = v[k];
    const double s = dot(p.p, t);
    if (s < lo) {
      lo = s;
      plo = p.p;
    }
    if (s > hi) {
      hi = s;
      phi = p.p;
    }
  }
  const double width = hi - lo;
  if (!(width > 0)) return g;
  g.touching = true;
  g.fallback = true;
  g.normal = fallback_normal;
  g.chord = width;
  g.chord_start = plo;
  g.chord_end = phi;
  g.point = vertex_centroid(v, n);
  g.overlap = area / width;
  return g;
}

Vec2 unit_or_x(Vec2 d) {
  const double l = norm(d);
  if (!(l > 0)) return {1, 0};
  return {d.x / l, d.y / l};
}

// Room for the clipping of an na-gon by an nb-gon: a step writes at most
// twice the vertices it reads, and a convex clip gains at most one per step.
void make_room(ClipScratch& s, std::size_t n) {
  if (s.a.size() < n) s.a.resize(n);
  if (s.b.size() < n) s.b.resize(n);
}

// Clips A by the edge lines of B; the result is s.a[0 .. returned count).
//
// An edge line of B that has all of A strictly on its inner side (with a wide
// margin for roundoff) leaves the polygon as it is (Sutherland-Hodgman keeps
// every vertex and adds none), so it is skipped: the result is the same to
// the bit. The test is on A's bounding circle, centre ca and radius ra (ra < 0:
// no skipping). For two grains in contact only the few edges of B facing A
// are left to clip.
// The clipping on raw buffers: `cur` and `nxt` have room for
// 2 (nA + nB) + 8 vertices, `d` for nA + nB values; the result is left in
// `cur` (the two are swapped as the steps go).
std::size_t clip_buffers(const Vec2* a, int na, Vec2 ca, double ra, const Vec2* b, int nb, Vertex*& cur, Vertex*& nxt,
                         double* d) {
  std::size_t n = static_cast<std::size_t>(na);
  cur[0] = {a[0], na - 1};
  for (int k = 1; k < na; ++k) cur[k] = {a[k], k - 1};
  // Distance margin: far above the roundoff of the vertices, of the clipped
  // points and of the inside test (relative 1e-6 of the radius, 1e-12 of the
  // coordinates), far below anything that matters for which edges get skipped.
  const double margin = 1e-6 * ra + 1e-12 * (std::abs(ca.x) + std::abs(ca.y));
  const double reach = ra + margin;
  for (int j = 0; j < nb && n > 0; ++j) {
    const Vec2 bj = b[j];
    const Vec2 e = b[j + 1 == nb ? 0 : j + 1] - bj;
    if (ra >= 0) {
      // cross(e, ca - bj) / |e| is the signed distance of ca inside the line.
      const double c = cross(e, ca - bj);
      const double r = reach + 1e-12 * (std::abs(bj.x) + std::abs(bj.y));
      if (c > 0 && c * c > dot(e, e) * (r * r)) continue;
    }
    // The inside values first: when none is negative the step would copy the
    // polygon unchanged, so it is skipped (exactly). A step adds at most one
    // vertex, so n <= nA + nB and a step writes at most 2 (nA + nB).
    bool all_in = true;
    for (std::size_t k = 0; k < n; ++k) {
      d[k] = cross(e, cur[k].p - bj);
      all_in &= d[k] >= 0;
    }
    if (all_in) continue;
    n = clip_step_given(cur, d, n, nxt, na + j);
    std::swap(cur, nxt);
  }
  return n;
}

std::size_t clip_polygons(std::span<const Vec2> a, Vec2 ca, double ra, std::span<const Vec2> b, ClipScratch& s) {
  const std::size_t room = 2 * (a.size() + b.size()) + 8;
  make_room(s, room);
  if (s.d.size() < room) s.d.resize(room);
  Vertex *cur = s.a.data(), *nxt = s.b.data();
  const std::size_t n = clip_buffers(a.data(), static_cast<int>(a.size()), ca, ra, b.data(),
                                     static_cast<int>(b.size()), cur, nxt, s.d.data());
  if (cur != s.a.data()) std::swap(s.a, s.b);
  return n;
}

int next_of(int k, int n) { return k + 1 == n ? 0 : k + 1; }
int prev_of(int k, int n) { return k == 0 ? n - 1 : k - 1; }

// Whether v lies strictly inside the part R of `poly` (n vertices) cut off by
// a chord from pf on edge jf to pl on edge jl: R = {pf, c_0, ..., c_{m-1},
// pl}, with c_k = poly[jf + 1 + k] and c_{m-1} = poly[jl] (m = n when
// jf == jl). R is convex; for m > 4 v is tested against its sub-polygon {pf,
// c_0, c_1, c_{m-2}, c_{m-1}, pl}, the lines of the first two and last two
// edges, one diagonal and the chord. A vertex of the other body's cap lies
// within the overlap's depth of the chord, well inside that sub-polygon
// unless the overlap is a sizeable part of the grain; then the test fails
// and the caller clips.
bool inside_cut(const Vec2* poly, int n, int jf, int jl, Vec2 pf, Vec2 pl, Vec2 v) {
  const auto left_of = [&](Vec2 p0, Vec2 p1) { return cross(p1 - p0, v - p0) > 0; };
  const auto inside_line = [&](int j) { return left_of(poly[j], poly[next_of(j, n)]); };
  const int m = jf == jl ? n : (jl - jf + n) % n;
  if (!left_of(pl, pf)) return false;
  if (m <= 4) {
    for (int j = jf, c = 0; c <= m; j = next_of(j, n), ++c)
      if (!inside_line(j)) return false;
    return true;
  }
  const int j1 = next_of(jf, n), jm = prev_of(jl, n);
  return inside_line(jf) && inside_line(j1) && inside_line(jm) && inside_line(jl) &&
         left_of(poly[next_of(j1, n)], poly[jm]);
}

// Where edge k of p (from p[k] to its next vertex) crosses the edge of q from
// q0 to q1, going in (`entering`: p[k] outside q's edge line, the next vertex
// inside) or out, and q's edge crosses p's edge line the other way: then the
// two edges properly cross (strict signs). Every sign is of a vertex itself
// against an edge line, the expression inside_cut and the next or previous
// edge use for the same vertex, so that two neighbouring edges can never both
// pass for one crossing. The point is found on p's edge, as a clipping step
// finds it.
bool edges_cross(const Vec2* p, int np, int k, Vec2 q0, Vec2 q1, bool entering, Vec2& at) {
  const Vec2 p0 = p[k], p1 = p[next_of(k, np)], ep = p1 - p0, eq = q1 - q0;
  const double s0 = cross(eq, p0 - q0), s1 = cross(eq, p1 - q0);
  const double u0 = cross(ep, q0 - p0), u1 = cross(ep, q1 - p0);
  if (entering ? !(s0 < 0 && s1 > 0 && u0 > 0 && u1 < 0) : !(s0 > 0 && s1 < 0 && u0 < 0 && u1 > 0)) return false;
  at = p0 + (s0 / (s0 - s1)) * ep;
  return true;
}

// The contact of A and B from the crossing edges `e`, when they are the
// crossing edges of A and B's overlap now; false (g untouched) when they are
// not, or when the chord is too short for its normal. True with g not
// touching when the overlap they give is below the clipping's touching
// threshold. The test is exact up to roundoff: the two crossings are proper
// crossings of the two edges, A's boundary between them (counter-clockwise
// from the entry) lies inside B and B's between them inside A. By convexity
// the chord's line then has A's cap and B's cap on its two sides, each inside
// the other body, and the rest of each body on the far side, so the overlap
// is exactly the two caps: the polygon entry, A's vertices, exit, B's vertices.
bool from_crossings(const Vec2* a, int na, const Vec2* b, int nb, const CrossingEdges& e, double scale2,
                    ContactGeometry& g) {
  const int i1 = e.a_enter, j1 = e.b_enter, i2 = e.a_leave, j2 = e.b_leave;
  if (i1 >= na || i2 >= na || j1 >= nb || j2 >= nb) return false;
  Vec2 p_in, p_out;
  if (!edges_cross(a, na, i1, b[j1], b[next_of(j1, nb)], true, p_in)) return false;
  if (!edges_cross(a, na, i2, b[j2], b[next_of(j2, nb)], false, p_out)) return false;
  // The shoelace about p_in: its own two terms vanish.
  double a2 = 0;
  Vec2 last{0, 0};
  for (int k = next_of(i1, na), c = (i2 - i1 + na) % na; c > 0; k = next_of(k, na), --c) {
    if (!inside_cut(b, nb, j1, j2, p_in, p_out, a[k])) return false;
    const Vec2 q = a[k] - p_in;
    a2 += cross(last, q);
    last = q;
  }
  {
    const Vec2 q = p_out - p_in;
    a2 += cross(last, q);
    last = q;
  }
  for (int k = next_of(j2, nb), c = (j1 - j2 + nb) % nb; c > 0; k = next_of(k, nb), --c) {
    if (!inside_cut(a, na, i2, i1, p_out, p_in, b[k])) return false;
    const Vec2 q = b[k] - p_in;
    a2 += cross(last, q);
    last = q;
  }
  const double area = 0.5 * a2;
  if (!(area > 1e-14 * scale2)) {
    g = {};
    return true;
  }
  ContactGeometry chord;
  if (!chord_contact(p_in, p_out, area, scale2, true, chord)) return false;
  g = chord;
  return true;
}

// The crossing edges of a clipped overlap polygon (A the subject, tags below
// na A's edges), when its boundary switches body exactly twice.
bool crossing_edges(const Vertex* v, std::size_t n, int na, CrossingEdges& e) {
  if (n < 3) return false;
  int n_in = 0, n_out = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int here = v[k].tag, next = v[k + 1 == n ? 0 : k + 1].tag;
    if (here >= na && next < na) {
      // B's chain ends, A's begins: A's boundary enters B here.
      ++n_in;
      e.b_enter = static_cast<std::uint8_t>(here - na);
      e.a_enter = static_cast<std::uint8_t>(next);
    } else if (here < na && next >= na) {
      ++n_out;
      e.a_leave = static_cast<std::uint8_t>(here);
      e.b_leave = static_cast<std::uint8_t>(next - na);
    }
  }
  return n_in == 1 && n_out == 1;
}

double max_radius(std::span<const Vec2> a, Vec2 c) {
  double r2 = 0;
  for (const auto& p : a) r2 = std::max(r2, dot(p - c, p - c));
  return std::sqrt(r2);
}

}  // namespace

double polygon_extent2(std::span<const Vec2> a) { return a.empty() ? 0.0 : extent2(a); }

std::vector<Vec2> overlap_polygon(std::span<const Vec2> a, std::span<const Vec2> b) {
  std::vector<Vec2> out;
  if (a.size() < 3 || b.size() < 3) return out;
  ClipScratch s;
  std::size_t n = clip_polygons(a, {}, -1, b, s);
  n = drop_repeats(s.a.data(), n, 1e-28 * std::max(extent2(a), extent2(b)));
  if (n < 3) return out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(s.a[k].p);
  return out;
}

ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb,
                                ClipScratch& scratch, const PolygonPairHints& hints, CrossingEdges& edges) {
  if (a.size() < 3 || b.size() < 3) return {};
  const double scale2 = std::max(hints.extent2_a, hints.extent2_b);
  const int na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
  ContactGeometry g;
  if (edges.known() && from_crossings(a.data(), na, b.data(), nb, edges, scale2, g)) return g;
  std::size_t n = clip_polygons(a, ca, hints.radius_a, b, scratch);
  n = drop_repeats(scratch.a.data(), n, 1e-28 * scale2);
  // The clipping found the overlap; its crossing edges give the contact, so
  // that the contact is the same whether they were known before or not.
  CrossingEdges found;
  if (na <= CrossingEdges::kMaxVertices && nb <= CrossingEdges::kMaxVertices &&
      crossing_edges(scratch.a.data(), n, na, found) && from_crossings(a.data(), na, b.data(), nb, found, scale2, g)) {
    edges = found;
    return g;
  }
  edges = {};
  return finish(scratch.a.data(), n, na, scale2, unit_or_x(cb - ca), true);
}

ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb,
                                ClipScratch& scratch, const PolygonPairHints& hints) {
  CrossingEdges edges;
  return polygon_polygon(a, ca, b, cb, scratch, hints, edges);
}

ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb,
                                ClipScratch& scratch) {
  if (a.size() < 3 || b.size() < 3) return {};
  // ca need not be A's centroid: the radius is measured from it.
  return polygon_polygon(a, ca, b, cb, scratch, {max_radius(a, ca), extent2(a), extent2(b)});
}

ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb) {
  ClipScratch s;
  return polygon_polygon(a, ca, b, cb, s);
}

ContactGeometry disc_disc(Vec2 ca, double ra, Vec2 cb, double rb) {
  ContactGeometry g;
  const Vec2 d = cb - ca;
  const double dist = norm(d);
  const double overlap = ra + rb - dist;
  if (!(overlap > 0)) return g;
  g.touching = true;
  g.normal = dist > 0 ? Vec2{d.x / dist, d.y / dist} : Vec2{1, 0};
  g.overlap = overlap;
  g.point = 0.5 * ((ca + ra * g.normal) + (cb - rb * g.normal));
  return g;
}

ContactGeometry polygon_disc(std::span<const Vec2> a, Vec2 cb, double rb) {
  ContactGeometry g;
  const std::size_t n = a.size();
  if (n < 3) return g;
  // Largest signed distance to an edge line: the centre is inside when all are <= 0.
  double s_max = -std::numeric_limits<double>::max();
  std::size_t k_max = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e = a[(k + 1) % n] - a[k];
    const double len = norm(e);
    const double s = cross(e, cb - a[k]) / -len;  // outward normal is (e.y, -e.x)/len
    if (s > s_max) {
      s_max = s;
      k_max = k;
    }
  }
  if (s_max - rb >= 0) return g;  // a separating edge line
  Vec2 q, nrm;
  double dist;
  if (s_max <= 0) {
    const Vec2 e = a[(k_max + 1) % n] - a[k_max];
    const double len = norm(e);
    nrm = {e.y / len, -e.x / len};
    dist = s_max;
    q = cb - s_max * nrm;
  } else {
    double best = std::numeric_limits<double>::max();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 p0 = a[k], e = a[(k + 1) % n] - p0;
      const double t = std::clamp(dot(cb - p0, e) / dot(e, e), 0.0, 1.0);
      const Vec2 c = p0 + t * e;
      const Vec2 d = cb - c;
      const double d2 = dot(d, d);
      if (d2 < best) {
        best = d2;
        q = c;
      }
    }
    dist = std::sqrt(best);
    if (dist >= rb) return g;
    nrm = (1.0 / dist) * (cb - q);
  }
  g.touching = true;
  g.normal = nrm;
  g.overlap = rb - dist;
  g.point = 0.5 * (q + (cb - rb * nrm));
  return g;
}

ContactGeometry halfplane_polygon(Vec2 wall_point, Vec2 wall_normal, std::span<const Vec2> b, Vec2 cb,
                                  ClipScratch& s) {
  (void)cb;
  const int nb = static_cast<int>(b.size());
  if (nb < 3) return {};
  // Quick reject: every vertex on the grain side.
  bool any = false;
  for (const auto& p : b)
    if (dot(p - wall_point, wall_normal) < 0) {
      any = true;
      break;
    }
  if (!any) return {};
  make_room(s, 2 * b.size() + 2);
  for (int k = 0; k < nb; ++k) s.b[static_cast<std::size_t>(k)] = {b[static_cast<std::size_t>(k)], (k + nb - 1) % nb};
  std::size_t n = clip_step(s.b.data(), b.size(), s.a.data(), [&](Vec2 p) { return -dot(p - wall_point, wall_normal); }, nb);
  const double scale2 = extent2(b);
  n = drop_repeats(s.a.data(), n, 1e-28 * scale2);
  // The grain is the clipped subject; the wall is the first body (A). The
  // chord lies on the wall line, so the normal is the wall's, exactly.
  ContactGeometry g = finish(s.a.data(), n, nb, scale2, wall_normal, false);
  if (g.touching) g.normal = wall_normal;
  return g;
}

ContactGeometry halfplane_disc(Vec2 wall_point, Vec2 wall_normal, Vec2 cb, double rb) {
  ContactGeometry g;
  const double dist = dot(cb - wall_point, wall_normal);
  const double overlap = rb - dist;
  if (!(overlap > 0)) return g;
  g.touching = true;
  g.normal = wall_normal;
  g.overlap = overlap;
  g.point = cb - (0.5 * (rb + dist)) * wall_normal;
  return g;
}

}  // namespace bdl::dem
