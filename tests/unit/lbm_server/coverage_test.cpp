// Exact cell coverage of polygons and discs. The polygon rasteriser is checked
// against an independent computation: Sutherland-Hodgman clipping of the
// polygon by each cell and the shoelace area of the result.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "bdl/lbm/coverage.hpp"

namespace bdl::lbm {
namespace {

using Poly = std::vector<Point>;

double shoelace(const Poly& p) {
  double a = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Point u = p[k], v = p[(k + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

// Clips by the half-plane sign * (coord - c) <= 0 along axis 0 (x) or 1 (y).
Poly clip(const Poly& in, int axis, double c, double sign) {
  Poly out;
  auto val = [&](Point p) { return sign * ((axis == 0 ? p.x : p.y) - c); };
  for (std::size_t k = 0; k < in.size(); ++k) {
    const Point a = in[k], b = in[(k + 1) % in.size()];
    const double va = val(a), vb = val(b);
    if (va <= 0) out.push_back(a);
    if ((va < 0 && vb > 0) || (va > 0 && vb < 0)) {
      const double t = va / (va - vb);
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  return out;
}

double clipped_area(const Poly& p, int i, int j) {
  Poly q = clip(p, 0, i, -1.0);
  q = clip(q, 0, i + 1.0, 1.0);
  q = clip(q, 1, j, -1.0);
  q = clip(q, 1, j + 1.0, 1.0);
  return q.size() >= 3 ? shoelace(q) : 0.0;
}

Poly regular(int n, double r, double cx, double cy, double phase) {
  Poly p;
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2.0 * std::numbers::pi * k / n;
    p.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
  }
  return p;
}

std::map<std::pair<int, int>, double> as_map(const std::vector<CellCoverage>& v) {
  std::map<std::pair<int, int>, double> m;
  for (const auto& c : v) m[{c.i, c.j}] += c.fraction;
  return m;
}

TEST(Coverage, PolygonInsideOneCell) {
  Rasteriser r;
  std::vector<CellCoverage> out;
  const Poly tri{{3.2, 5.1}, {3.9, 5.3}, {3.4, 5.8}};
  r.polygon(tri, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].i, 3);
  EXPECT_EQ(out[0].j, 5);
  EXPECT_NEAR(out[0].fraction, shoelace(tri), 1e-14);
}

TEST(Coverage, SquareStraddlingFourCells) {
  Rasteriser r;
  std::vector<CellCoverage> out;
  // A 1 x 1 square centred on the corner (10, 20), offset so shares differ.
  const double ox = 10.3, oy = 19.6;
  const Poly sq{{ox - 0.5, oy - 0.5}, {ox + 0.5, oy - 0.5}, {ox + 0.5, oy + 0.5}, {ox - 0.5, oy + 0.5}};
  r.polygon(sq, out);
  const auto m = as_map(out);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_NEAR(m.at({9, 19}), 0.2 * 0.9, 1e-14);
  EXPECT_NEAR(m.at({10, 19}), 0.8 * 0.9, 1e-14);
  EXPECT_NEAR(m.at({9, 20}), 0.2 * 0.1, 1e-14);
  EXPECT_NEAR(m.at({10, 20}), 0.8 * 0.1, 1e-14);
}

TEST(Coverage, OctagonSumsToItsAreaAndMatchesClipping) {
  Rasteriser r;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double radius = 0.3 + 8.0 * u(rng);
    const Poly oct = regular(8, radius, 20 + u(rng), 30 + u(rng), u(rng) * 2 * std::numbers::pi);
    std::vector<CellCoverage> out;
    r.polygon(oct, out);
    double sum = 0;
    for (const auto& c : out) {
      sum += c.fraction;
      EXPECT_NEAR(c.fraction, clipped_area(oct, c.i, c.j), 1e-12) << "cell " << c.i << "," << c.j;
    }
    const double area = 2.0 * std::sqrt(2.0) * radius * radius;
    EXPECT_NEAR(sum, area, 1e-12 * area);
  }
}

TEST(Coverage, RandomConvexPolygonsMatchClipping) {
  Rasteriser r;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    // Random convex polygon: sorted random angles on an ellipse.
    const int n = 3 + static_cast<int>(u(rng) * 10);
    std::vector<double> ang(n);
    for (auto& a : ang) a = u(rng) * 2 * std::numbers::pi;
    std::sort(ang.begin(), ang.end());
    const double ax = 0.5 + 6 * u(rng), ay = 0.5 + 6 * u(rng), cx = 15 + u(rng), cy = 15 + u(rng);
    Poly p;
    for (double a : ang) p.push_back({cx + ax * std::cos(a), cy + ay * std::sin(a)});
    const double area = shoelace(p);
    if (area < 1e-3) continue;
    std::vector<CellCoverage> out;
    r.polygon(p, out);
    double sum = 0;
    for (const auto& c : out) {
      sum += c.fraction;
      EXPECT_NEAR(c.fraction, clipped_area(p, c.i, c.j), 1e-12);
    }
    EXPECT_NEAR(sum, area, 1e-12 * std::max(1.0, area));
    // No cell the clipper sees covered is missing.
    const auto m = as_map(out);
    for (int j = 5; j < 25; ++j) {
      for (int i = 5; i < 25; ++i) {
        if (clipped_area(p, i, j) > 1e-12) {
          EXPECT_TRUE(m.count({i, j})) << i << "," << j;
        }
      }
    }
  }
}

TEST(Coverage, DiscQuadrantAreaLimits) {
  const double r = 2.5, pi = std::numbers::pi;
  EXPECT_NEAR(disc_quadrant_area(r, 10, 10), pi * r * r, 1e-12);
  EXPECT_NEAR(disc_quadrant_area(r, 0, 10), 0.5 * pi * r * r, 1e-12);
  EXPECT_NEAR(disc_quadrant_area(r, 0, 0), 0.25 * pi * r * r, 1e-12);
  EXPECT_NEAR(disc_quadrant_area(r, -r, 3), 0.0, 1e-12);
  // Circular segment below y = r/2: r^2 acos(d/r) - d sqrt(r^2 - d^2) cut from the top.
  const double d = 0.5 * r;
  const double cap = r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d);
  EXPECT_NEAR(disc_quadrant_area(r, 10, d), pi * r * r - cap, 1e-12);
}

TEST(Coverage, DiscSumsToAnalyticAreaAndMatchesFinePolygon) {
  Rasteriser r;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const double radius = 0.2 + 7.0 * u(rng), cx = 40 + u(rng), cy = 40 + u(rng);
    std::vector<CellCoverage> out;
    r.disc(cx, cy, radius, out);
    double sum = 0;
    for (const auto& c : out) sum += c.fraction;
    EXPECT_NEAR(sum, std::numbers::pi * radius * radius, 1e-12 * radius * radius);
    // A 4096-gon differs from the disc by area ~ pi r^2 (2 pi^2 / 3 n^2) in
    // total; per cell its coverage must agree to that order.
    const int n = 4096;
    std::vector<CellCoverage> poly_out;
    r.polygon(regular(n, radius, cx, cy, 0.0), poly_out);
    const auto pm = as_map(poly_out);
    const double tol = 4.0 * std::numbers::pi * radius * radius * std::numbers::pi * std::numbers::pi / n / n + 1e-12;
    for (const auto& c : out) {
      const auto it = pm.find({c.i, c.j});
      const double pa = it == pm.end() ? 0.0 : it->second;
      EXPECT_NEAR(c.fraction, pa, tol) << c.i << "," << c.j;
    }
  }
}

}  // namespace
}  // namespace bdl::lbm
