#include "bdl/dem/contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bdl::dem {

namespace {

using Vertex = ClipScratch::Vertex;

// One Sutherland-Hodgman step: keeps the part of `in` where inside(p) >= 0.
// Each vertex carries the tag of the edge that arrives at it; the piece of
// the boundary created along the clipping line gets `line_tag`.
template <class Inside>
void clip_step(const std::vector<Vertex>& in, std::vector<Vertex>& out, Inside inside, int line_tag) {
  out.clear();
  if (in.empty()) return;
  Vertex s = in.back();
  double ds = inside(s.p);
  for (const Vertex& e : in) {
    const double de = inside(e.p);
    if (de >= 0) {
      if (ds < 0) {
        const double t = ds / (ds - de);
        out.push_back({s.p + t * (e.p - s.p), line_tag});
      }
      out.push_back(e);
    } else if (ds >= 0) {
      const double t = ds / (ds - de);
      out.push_back({s.p + t * (e.p - s.p), e.tag});
    }
    s = e;
    ds = de;
  }
}

// Drops vertices whose arriving edge has (numerically) no length: they come
// from a clipping line through an existing vertex and would fake crossings.
void drop_repeats(std::vector<Vertex>& v, double eps2) {
  if (v.size() < 2) return;
  std::size_t w = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec2 prev = w == 0 ? v.back().p : v[w - 1].p;
    const Vec2 d = v[k].p - prev;
    if (w > 0 && dot(d, d) <= eps2) continue;
    v[w++] = v[k];
  }
  v.resize(w);
  while (v.size() >= 2) {
    const Vec2 d = v.front().p - v.back().p;
    if (dot(d, d) > eps2) break;
    v.pop_back();
  }
}

double shoelace(const std::vector<Vertex>& v) {
  if (v.size() < 3) return 0;
  const Vec2 o = v[0].p;
  double a2 = 0;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) a2 += cross(v[k].p - o, v[k + 1].p - o);
  return 0.5 * a2;
}

Vec2 vertex_centroid(const std::vector<Vertex>& v) {
  const Vec2 o = v[0].p;
  double a2 = 0, cx = 0, cy = 0;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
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

// From the overlap polygon `v` (tags < n_first belong to the first body's
// boundary) to the contact: chord, normal, point and overlap. `fallback_normal`
// is used when the boundaries do not cross exactly twice.
ContactGeometry finish(const std::vector<Vertex>& v, int n_first, double scale2, Vec2 fallback_normal,
                       bool first_is_subject) {
  ContactGeometry g;
  if (v.size() < 3) return g;
  const double area = shoelace(v);
  if (!(area > 1e-14 * scale2)) return g;
  // Crossings: where the boundary switches from one body to the other.
  int n_ab = 0, n_ba = 0;
  Vec2 p_ab, p_ba;  // subject -> clipper and clipper -> subject
  const std::size_t n = v.size();
  for (std::size_t k = 0; k < n; ++k) {
    const bool in_subject = v[k].tag < n_first;
    const bool out_subject = v[(k + 1) % n].tag < n_first;
    if (in_subject && !out_subject) {
      ++n_ab;
      p_ab = v[k].p;
    } else if (!in_subject && out_subject) {
      ++n_ba;
      p_ba = v[k].p;
    }
  }
  g.area = area;
  if (n_ab == 1 && n_ba == 1) {
    // The subject's chain runs counter-clockwise from p_ba to p_ab and lies on
    // the far (clipper's) side of the chord, so perp_cw(p_ab - p_ba) points from
    // the subject into the clipper.
    Vec2 c = p_ab - p_ba;
    const double len = norm(c);
    if (len * len > 1e-20 * scale2) {
      Vec2 nrm{c.y / len, -c.x / len};
      if (!first_is_subject) nrm = -nrm;
      g.touching = true;
      g.normal = nrm;
      g.chord = len;
      g.chord_start = first_is_subject ? p_ba : p_ab;
      g.chord_end = first_is_subject ? p_ab : p_ba;
      g.point = 0.5 * (p_ab + p_ba);
      g.overlap = area / len;
      return g;
    }
  }
  // Fallback: normal given, overlap = area / width across it.
  const Vec2 t = perp(fallback_normal);
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  Vec2 plo, phi;
  for (const auto& p : v) {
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
  g.point = vertex_centroid(v);
  g.overlap = area / width;
  return g;
}

Vec2 unit_or_x(Vec2 d) {
  const double l = norm(d);
  if (!(l > 0)) return {1, 0};
  return {d.x / l, d.y / l};
}

void clip_polygons(std::span<const Vec2> a, std::span<const Vec2> b, ClipScratch& s) {
  const int na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
  s.a.clear();
  for (int k = 0; k < na; ++k) s.a.push_back({a[static_cast<std::size_t>(k)], (k + na - 1) % na});
  for (int j = 0; j < nb && !s.a.empty(); ++j) {
    const Vec2 bj = b[static_cast<std::size_t>(j)];
    const Vec2 e = b[static_cast<std::size_t>((j + 1) % nb)] - bj;
    clip_step(s.a, s.b, [&](Vec2 p) { return cross(e, p - bj); }, na + j);
    std::swap(s.a, s.b);
  }
}

}  // namespace

std::vector<Vec2> overlap_polygon(std::span<const Vec2> a, std::span<const Vec2> b) {
  std::vector<Vec2> out;
  if (a.size() < 3 || b.size() < 3) return out;
  ClipScratch s;
  clip_polygons(a, b, s);
  drop_repeats(s.a, 1e-28 * std::max(extent2(a), extent2(b)));
  if (s.a.size() < 3) return out;
  for (const auto& v : s.a) out.push_back(v.p);
  return out;
}

ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb,
                                ClipScratch& scratch) {
  if (a.size() < 3 || b.size() < 3) return {};
  const double scale2 = std::max(extent2(a), extent2(b));
  clip_polygons(a, b, scratch);
  drop_repeats(scratch.a, 1e-28 * scale2);
  return finish(scratch.a, static_cast<int>(a.size()), scale2, unit_or_x(cb - ca), true);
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
  s.b.clear();
  for (int k = 0; k < nb; ++k) s.b.push_back({b[static_cast<std::size_t>(k)], (k + nb - 1) % nb});
  clip_step(s.b, s.a, [&](Vec2 p) { return -dot(p - wall_point, wall_normal); }, nb);
  const double scale2 = extent2(b);
  drop_repeats(s.a, 1e-28 * scale2);
  // The grain is the clipped subject; the wall is the first body (A). The
  // chord lies on the wall line, so the normal is the wall's, exactly.
  ContactGeometry g = finish(s.a, nb, scale2, wall_normal, false);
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
