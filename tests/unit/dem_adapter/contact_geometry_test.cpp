// Contact geometry (contact.hpp).
//
// Acceptance item 2: the overlap area of random convex polygon pairs against
// an independent computation, line sampling: the overlap is cut by 20000
// equally spaced horizontal lines, the exact width of the overlap on each
// line is taken from the two polygons separately (each polygon's chord on the
// line, then their intersection), and the midpoint rule sums them. Its
// discretisation error is bounded: the width is piecewise linear in y, so only
// panels holding a kink (a vertex height or a crossing, at most 3(nA+nB)) are
// in error, each by at most h^2 * L with L the largest |dx/dy| of an edge
// times two. The test asserts the library's area within that bound.
//
// Also: the chord convention (ends on both boundaries, normal perpendicular to
// it, A's chain on the +normal side), the flat-face case, the analytic disc
// contacts, the half-plane contacts and the fallback.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "bdl/dem/contact.hpp"

namespace bdl::dem {
namespace {

using Poly = std::vector<Vec2>;
constexpr double kPi = std::numbers::pi;

Poly square(double cx, double cy, double half, double angle = 0) {
  Poly p;
  for (int k = 0; k < 4; ++k) {
    const double a = angle + kPi / 4 + kPi / 2 * k;
    p.push_back({cx + std::sqrt(2.0) * half * std::cos(a), cy + std::sqrt(2.0) * half * std::sin(a)});
  }
  return p;
}

// Random strictly convex CCW polygon: points on a rotated ellipse at sorted
// random angles at least 0.2 rad apart.
Poly random_convex(std::mt19937_64& rng, Vec2 c, double size) {
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 3 + static_cast<int>(u(rng) * 8);
  std::vector<double> ang;
  while (static_cast<int>(ang.size()) < n) {
    ang.clear();
    for (int k = 0; k < n; ++k) ang.push_back(2 * kPi * u(rng));
    std::sort(ang.begin(), ang.end());
    bool ok = true;
    for (int k = 0; k < n; ++k) {
      const double gap = (k + 1 < n ? ang[k + 1] : ang[0] + 2 * kPi) - ang[k];
      if (gap < 0.2 || gap > kPi - 0.1) ok = false;
    }
    if (!ok) ang.clear();
  }
  const double ax = size * (0.5 + 0.5 * u(rng)), ay = size * (0.3 + 0.7 * u(rng)), rot = 2 * kPi * u(rng);
  Poly p;
  for (double a : ang) {
    const Vec2 e{ax * std::cos(a), ay * std::sin(a)};
    p.push_back(c + rotate(e, std::cos(rot), std::sin(rot)));
  }
  return p;
}

// Chord of a convex polygon on the line y = yl: false if the line misses it.
bool chord_at(const Poly& p, double yl, double& lo, double& hi) {
  lo = 1e300;
  hi = -1e300;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec2 a = p[k], b = p[(k + 1) % p.size()];
    if ((a.y - yl) * (b.y - yl) > 0 || a.y == b.y) continue;
    const double x = a.x + (yl - a.y) / (b.y - a.y) * (b.x - a.x);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  return hi >= lo;
}

struct Sampled {
  double area, bound;
};

Sampled line_sampled_area(const Poly& a, const Poly& b, int lines) {
  double ylo = -1e300, yhi = 1e300, slope = 0;
  for (const Poly* p : {&a, &b}) {
    double mn = 1e300, mx = -1e300;
    for (std::size_t k = 0; k < p->size(); ++k) {
      const Vec2 u = (*p)[k], v = (*p)[(k + 1) % p->size()];
      mn = std::min(mn, u.y);
      mx = std::max(mx, u.y);
      slope = std::max(slope, std::abs(v.x - u.x) / std::max(std::abs(v.y - u.y), 1e-300));
    }
    ylo = std::max(ylo, mn);
    yhi = std::min(yhi, mx);
  }
  if (!(yhi > ylo)) return {0, 0};
  const double h = (yhi - ylo) / lines;
  double sum = 0;
  for (int k = 0; k < lines; ++k) {
    const double yl = ylo + (k + 0.5) * h;
    double la, ha, lb, hb;
    if (!chord_at(a, yl, la, ha) || !chord_at(b, yl, lb, hb)) continue;
    sum += std::max(0.0, std::min(ha, hb) - std::max(la, lb));
  }
  const double kinks = 3.0 * static_cast<double>(a.size() + b.size());
  return {sum * h, kinks * h * h * 2 * slope};
}

double distance_to_boundary(const Poly& p, Vec2 q) {
  double best = 1e300;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec2 a = p[k], e = p[(k + 1) % p.size()] - a;
    const double t = std::clamp(dot(q - a, e) / dot(e, e), 0.0, 1.0);
    best = std::min(best, norm(q - (a + t * e)));
  }
  return best;
}

bool inside(const Poly& p, Vec2 q) {
  for (std::size_t k = 0; k < p.size(); ++k)
    if (cross(p[(k + 1) % p.size()] - p[k], q - p[k]) < 0) return false;
  return true;
}

Vec2 mean(const Poly& p) {
  Vec2 m;
  for (auto v : p) m = m + v;
  return (1.0 / static_cast<double>(p.size())) * m;
}

TEST(ContactGeometry, RandomConvexPairsMatchLineSampling) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(0, 1);
  int tested = 0, with_chord = 0;
  double worst_rel = 0;
  ClipScratch scratch;
  for (int trial = 0; trial < 150; ++trial) {
    const double size = 1e-3;
    const Poly a = random_convex(rng, {0, 0}, size);
    const double phi = 2 * kPi * u(rng), dist = size * (0.3 + 1.4 * u(rng));
    const Poly b = random_convex(rng, {dist * std::cos(phi), dist * std::sin(phi)}, size);
    const ContactGeometry g = polygon_polygon(a, mean(a), b, mean(b), scratch);
    const Sampled ref = line_sampled_area(a, b, 20000);
    if (!g.touching) {
      EXPECT_LE(ref.area, ref.bound) << "trial " << trial << ": overlap missed";
      continue;
    }
    ++tested;
    EXPECT_NEAR(g.area, ref.area, ref.bound + 1e-15 * size * size) << "trial " << trial;
    worst_rel = std::max(worst_rel, std::abs(g.area - ref.area) / ref.area);
    EXPECT_NEAR(g.overlap * g.chord, g.area, 1e-12 * g.area);
    if (g.fallback) continue;
    ++with_chord;
    // The chord ends lie on both boundaries; the normal is perpendicular to it
    // and A's boundary inside B lies on its +normal side, B's on the other.
    for (Vec2 q : {g.chord_start, g.chord_end}) {
      EXPECT_LT(distance_to_boundary(a, q), 1e-12 * size) << "trial " << trial;
      EXPECT_LT(distance_to_boundary(b, q), 1e-12 * size) << "trial " << trial;
    }
    const Vec2 c = g.chord_end - g.chord_start;
    EXPECT_NEAR(dot(c, g.normal), 0, 1e-12 * norm(c));
    EXPECT_NEAR(norm(g.normal), 1, 1e-14);
    EXPECT_NEAR(norm(c), g.chord, 1e-15 * size);
    for (Vec2 v : a) {
      if (inside(b, v)) {
        EXPECT_GT(dot(v - g.point, g.normal), -1e-12 * size) << "trial " << trial;
      }
    }
    for (Vec2 v : b) {
      if (inside(a, v)) {
        EXPECT_LT(dot(v - g.point, g.normal), 1e-12 * size) << "trial " << trial;
      }
    }
    // Swapping the bodies flips the normal and keeps the overlap.
    const ContactGeometry r = polygon_polygon(b, mean(b), a, mean(a), scratch);
    EXPECT_NEAR(r.overlap, g.overlap, 1e-12 * g.overlap);
    EXPECT_NEAR(r.normal.x, -g.normal.x, 1e-12);
    EXPECT_NEAR(r.normal.y, -g.normal.y, 1e-12);
  }
  std::cout << "[ measured ] " << tested << " overlapping pairs (" << with_chord
            << " with a two-point chord), worst relative area difference to line sampling " << worst_rel << "\n";
  EXPECT_GT(tested, 80);
  EXPECT_GT(with_chord, 60);
}

bool same_contact(const ContactGeometry& x, const ContactGeometry& y) {
  return x.touching == y.touching && x.fallback == y.fallback && x.normal.x == y.normal.x &&
         x.normal.y == y.normal.y && x.point.x == y.point.x && x.point.y == y.point.y && x.overlap == y.overlap &&
         x.area == y.area && x.chord == y.chord;
}

PolygonPairHints hints_of(const Poly& a, const Poly& b) {
  double r2 = 0;
  for (Vec2 v : a) r2 = std::max(r2, dot(v - mean(a), v - mean(a)));
  return {std::sqrt(r2), polygon_extent2(a), polygon_extent2(b)};
}

// Whatever crossing edges a caller passes in, the contact is the one found
// without them, to the bit: edges that are not this overlap's crossing edges
// must be refused. Every combination of edges is tried on random pairs, and
// the edges that come back are this overlap's.
TEST(ContactGeometry, AnyCrossingEdgesGiveTheContactFoundWithout) {
  std::mt19937_64 rng(771);
  std::uniform_real_distribution<double> u(0, 1);
  ClipScratch scratch;
  int two_crossing = 0;
  int trials = 0, refused = 0, apart = 0;
  for (int trial = 0; trial < 150; ++trial, ++trials) {
    const double size = 1e-3;
    const Poly a = random_convex(rng, {0, 0}, size);
    const double phi = 2 * kPi * u(rng), dist = size * (0.8 + 0.8 * u(rng));
    const Poly b = random_convex(rng, {dist * std::cos(phi), dist * std::sin(phi)}, size);
    const PolygonPairHints h = hints_of(a, b);
    CrossingEdges found;
    const ContactGeometry fresh = polygon_polygon(a, mean(a), b, mean(b), scratch, h, found);
    if (found.known()) ++two_crossing;
    if (!found.known() && fresh.touching && !fresh.fallback) ++refused;
    if (!fresh.touching) ++apart;
    const int na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
    for (int i1 = 0; i1 < na; ++i1)
      for (int j1 = 0; j1 < nb; ++j1)
        for (int i2 = 0; i2 < na; ++i2)
          for (int j2 = 0; j2 < nb; ++j2) {
            CrossingEdges e{static_cast<std::uint8_t>(i1), static_cast<std::uint8_t>(j1),
                            static_cast<std::uint8_t>(i2), static_cast<std::uint8_t>(j2)};
            const ContactGeometry g = polygon_polygon(a, mean(a), b, mean(b), scratch, h, e);
            ASSERT_TRUE(same_contact(g, fresh))
                << "trial " << trial << ": edges " << i1 << " " << j1 << " " << i2 << " " << j2;
            ASSERT_EQ(e.known(), found.known());
            if (found.known()) {
              ASSERT_EQ(e.a_enter, found.a_enter);
              ASSERT_EQ(e.b_enter, found.b_enter);
              ASSERT_EQ(e.a_leave, found.a_leave);
              ASSERT_EQ(e.b_leave, found.b_leave);
            }
          }
  }
  std::cout << "[ measured ] " << two_crossing << " of " << trials << " pairs with two crossings, " << refused << " refused, " << apart << " apart\n";
  EXPECT_GT(two_crossing, 50);
}

// A grain sliding and turning over another in shallow contact keeps its
// crossing edges for most steps; carried over, they give the contact found
// without them at every step.
TEST(ContactGeometry, CarriedCrossingEdgesFollowASlidingContact) {
  std::vector<Vec2> oct;
  const double r = 1.2e-3;
  for (int k = 0; k < 8; ++k) oct.push_back({r * std::cos(kPi / 8 * (2 * k + 1)), r * std::sin(kPi / 8 * (2 * k + 1))});
  const double apothem = r * std::cos(kPi / 8);
  ClipScratch scratch;
  CrossingEdges carried;
  int steps = 0, reused = 0, touching = 0;
  for (int step = 0; step < 4000; ++step) {
    // B circles A at a separation a little below two apothems, turning.
    const double phi = 2 * kPi * step / 4000.0, turn = 3 * phi;
    const double dist = 2 * apothem * (0.995 + 0.004 * std::sin(7 * phi));
    const Vec2 cb{dist * std::cos(phi), dist * std::sin(phi)};
    Poly b;
    for (Vec2 v : oct) b.push_back(cb + rotate(v, std::cos(turn), std::sin(turn)));
    const PolygonPairHints h = hints_of(oct, b);
    const CrossingEdges before = carried;
    const ContactGeometry g = polygon_polygon(oct, {0, 0}, b, cb, scratch, h, carried);
    CrossingEdges none;
    const ContactGeometry fresh = polygon_polygon(oct, {0, 0}, b, cb, scratch, h, none);
    ASSERT_TRUE(same_contact(g, fresh)) << "step " << step;
    ++steps;
    touching += g.touching ? 1 : 0;
    if (before.known() && carried.known() && before.a_enter == carried.a_enter && before.b_enter == carried.b_enter &&
        before.a_leave == carried.a_leave && before.b_leave == carried.b_leave)
      ++reused;
  }
  std::cout << "[ measured ] " << touching << " of " << steps << " steps touching, crossing edges kept over " << reused
            << "\n";
  EXPECT_EQ(touching, steps);
  EXPECT_GT(reused, steps * 3 / 4);
}

TEST(ContactGeometry, FlatFacesGiveChordAndDepth) {
  // Squares side by side, B shifted up so that no edges are collinear. The
  // boundaries cross at (0.99, 1) mm (B's left edge, A's top) and at
  // (1, -0.7) mm (A's right edge, B's bottom): the chord is that diagonal of
  // the 10 um x 1.7 mm overlap rectangle.
  const Poly a = square(0, 0, 1e-3);
  const Poly b = square(2e-3 - 1e-5, 0.3e-3, 1e-3);
  const ContactGeometry g = polygon_polygon(a, {0, 0}, b, {2e-3 - 1e-5, 0.3e-3});
  ASSERT_TRUE(g.touching);
  EXPECT_FALSE(g.fallback);
  const double len = std::hypot(1.7e-3, 1e-5);
  EXPECT_NEAR(g.chord, len, 1e-15);
  EXPECT_NEAR(g.normal.x, 1.7e-3 / len, 1e-12);
  EXPECT_NEAR(g.normal.y, 1e-5 / len, 1e-12);
  EXPECT_NEAR(g.area, 1.7e-8, 1e-19);
  EXPECT_NEAR(g.overlap, 1.7e-8 / len, 1e-15);
  EXPECT_NEAR(g.point.x, 0.995e-3, 1e-16);
  EXPECT_NEAR(g.point.y, 0.15e-3, 1e-16);
}

TEST(ContactGeometry, CollinearSidesOfStackedSquares) {
  // B sits on A with both vertical sides collinear (up to rounding). Where
  // the boundaries run together the crossing points are not unique: either
  // end of a coincident piece may be taken, so the chord may join a corner of
  // A to a corner of B, tilting the normal by at most penetration / width.
  const double pen = 2e-7, width = 2e-3;
  const Poly a = square(0, 0, 1e-3);
  const Poly b = square(0, 2e-3 - pen, 1e-3);
  const ContactGeometry g = polygon_polygon(a, {0, 0}, b, {0, 2e-3 - pen});
  ASSERT_TRUE(g.touching);
  EXPECT_FALSE(g.fallback);
  EXPECT_LE(std::abs(g.normal.x), 1.0001 * pen / width);
  EXPECT_GT(g.normal.y, 0);
  EXPECT_NEAR(g.chord, width, 1.0001 * pen * pen / width);
  EXPECT_NEAR(g.area, pen * width, 1e-9 * pen * width);
  EXPECT_NEAR(g.overlap, pen, 1e-8 * pen);
  // Touching exactly (no overlap area): no contact.
  EXPECT_FALSE(polygon_polygon(a, {0, 0}, square(0, 2e-3, 1e-3), {0, 2e-3}).touching);
  EXPECT_FALSE(polygon_polygon(a, {0, 0}, square(2e-3, 2e-3, 1e-3), {2e-3, 2e-3}).touching);
}

TEST(ContactGeometry, OneInsideTheOtherFallsBack) {
  const Poly a = square(0, 0, 1e-3);
  const Poly b = square(0.1e-3, 0, 0.2e-3, 0.3);
  const ContactGeometry g = polygon_polygon(a, {0, 0}, b, {0.1e-3, 0});
  ASSERT_TRUE(g.touching);
  EXPECT_TRUE(g.fallback);
  EXPECT_NEAR(g.area, 0.16e-6, 1e-18);
  EXPECT_NEAR(g.normal.x, 1, 1e-15);
  EXPECT_NEAR(g.overlap * g.chord, g.area, 1e-20);
}

TEST(ContactGeometry, SeparatedPolygonsDoNotTouch) {
  const Poly a = square(0, 0, 1e-3);
  EXPECT_FALSE(polygon_polygon(a, {0, 0}, square(2.001e-3, 0.5e-3, 1e-3), {2.001e-3, 0.5e-3}).touching);
  EXPECT_FALSE(polygon_polygon(a, {0, 0}, square(3e-3, 3e-3, 1e-3, 0.5), {3e-3, 3e-3}).touching);
}

TEST(ContactGeometry, DiscDisc) {
  const ContactGeometry g = disc_disc({0, 0}, 1e-3, {1.2e-3, 1.6e-3}, 1.5e-3);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.overlap, 0.5e-3, 1e-18);
  EXPECT_NEAR(g.normal.x, 0.6, 1e-15);
  EXPECT_NEAR(g.normal.y, 0.8, 1e-15);
  // Midpoint of the penetration: 1e-3 - 0.25e-3 along the normal from A's centre.
  EXPECT_NEAR(g.point.x, 0.6 * 0.75e-3, 1e-18);
  EXPECT_NEAR(g.point.y, 0.8 * 0.75e-3, 1e-18);
  EXPECT_FALSE(disc_disc({0, 0}, 1e-3, {2.5e-3, 0}, 1.5e-3).touching);
}

TEST(ContactGeometry, PolygonDisc) {
  const Poly a = square(0, 0, 1e-3);
  // On the right face.
  ContactGeometry g = polygon_disc(a, {1.4e-3, 0.2e-3}, 0.5e-3);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.overlap, 0.1e-3, 1e-18);
  EXPECT_NEAR(g.normal.x, 1, 1e-15);
  EXPECT_NEAR(g.point.x, 0.95e-3, 1e-18);
  EXPECT_NEAR(g.point.y, 0.2e-3, 1e-18);
  // Near the corner (1, 1) mm: along the diagonal.
  g = polygon_disc(a, {1.3e-3, 1.4e-3}, 0.6e-3);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.overlap, 0.1e-3, 1e-15);
  EXPECT_NEAR(g.normal.x, 0.6, 1e-12);
  EXPECT_NEAR(g.normal.y, 0.8, 1e-12);
  // Same distance from the corner but outside the disc.
  EXPECT_FALSE(polygon_disc(a, {1.3e-3, 1.4e-3}, 0.49e-3).touching);
  // Centre inside the square: the nearest face, depth r + distance inside.
  g = polygon_disc(a, {0.1e-3, -0.8e-3}, 0.3e-3);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.normal.y, -1, 1e-15);
  EXPECT_NEAR(g.overlap, 0.5e-3, 1e-15);
}

TEST(ContactGeometry, HalfPlane) {
  // Square of half-width 1 mm turned by 0.2 rad, its lowest corner 10 um below y = 0.
  const double ang = 0.2, half = 1e-3;
  Poly s = square(0, 0, half, ang);
  double ymin = 1e9;
  for (auto v : s) ymin = std::min(ymin, v.y);
  for (auto& v : s) v.y += -ymin - 1e-5;
  ClipScratch scratch;
  const ContactGeometry g = halfplane_polygon({0, 0}, {0, 1}, s, mean(s), scratch);
  ASSERT_TRUE(g.touching);
  EXPECT_FALSE(g.fallback);
  EXPECT_EQ(g.normal.x, 0);
  EXPECT_EQ(g.normal.y, 1);
  // The corner triangle: legs along the two edges through the corner.
  const double l1 = 1e-5 / std::cos(ang), l2 = 1e-5 / std::sin(ang);
  const double area = 0.5 * l1 * l2 * std::sin(ang) * std::cos(ang) * (std::tan(ang) + 1 / std::tan(ang));
  const double chord = 1e-5 * (std::tan(ang) + 1 / std::tan(ang));
  EXPECT_NEAR(g.chord, chord, 1e-12 * chord);
  EXPECT_NEAR(g.area, 0.5 * chord * 1e-5, 1e-9 * area);
  EXPECT_NEAR(g.overlap, 0.5e-5, 1e-9 * 0.5e-5);
  EXPECT_NEAR(g.point.y, 0, 1e-18);
  const ContactGeometry d = halfplane_disc({0, 0}, {0, 1}, {0.3, 0.9e-3}, 1e-3);
  ASSERT_TRUE(d.touching);
  EXPECT_NEAR(d.overlap, 0.1e-3, 1e-18);
  EXPECT_NEAR(d.point.y, -0.05e-3, 1e-18);
  EXPECT_FALSE(halfplane_disc({0, 0}, {0, 1}, {0.3, 1.1e-3}, 1e-3).touching);
}

TEST(ContactGeometry, OverlapPolygonOfTwoSquares) {
  const Poly o = overlap_polygon(square(0, 0, 1e-3), square(1e-3, 1e-3, 1e-3, 0));
  ASSERT_EQ(o.size(), 4u);
  double a2 = 0;
  for (std::size_t k = 0; k < o.size(); ++k) a2 += cross(o[k], o[(k + 1) % o.size()]);
  EXPECT_NEAR(0.5 * a2, 1e-6, 1e-18);
}

}  // namespace
}  // namespace bdl::dem
