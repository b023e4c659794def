#include "bdl/lbm/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bdl::lbm {

namespace {

// Below this a cell counts as untouched: it is rounding noise of the row sums.
constexpr double kCoverageFloor = 1e-13;

// Mean over an edge piece, whose x runs linearly between x0 <= x1, of
// max(0, t - x): the part of a unit-height strip right of the edge and left of t.
inline double ramp_mean(double x0, double x1, double t) {
  if (t <= x0) return 0.0;
  if (t >= x1) return t - 0.5 * (x0 + x1);
  return (t - x0) * (t - x0) / (2.0 * (x1 - x0));
}

}  // namespace

void Rasteriser::polygon(std::span<const Point> v, std::vector<CellCoverage>& out) {
  if (v.size() < 3) return;
  double xmin = v[0].x, xmax = v[0].x, ymin = v[0].y, ymax = v[0].y;
  for (const auto& p : v) {
    xmin = std::min(xmin, p.x);
    xmax = std::max(xmax, p.x);
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  const int i0 = static_cast<int>(std::floor(xmin));
  const int j0 = static_cast<int>(std::floor(ymin));
  const int i1 = static_cast<int>(std::floor(xmax));
  const int j1 = static_cast<int>(std::floor(ymax));
  // Two spare columns: an edge deposits up to one cell right of its last one.
  const int w = i1 - i0 + 3;
  const int h = j1 - j0 + 1;
  acc_.assign(static_cast<std::size_t>(w) * h, 0.0);

  const std::size_t n = v.size();
  for (std::size_t e = 0; e < n; ++e) {
    const Point a = v[e];
    const Point b = v[(e + 1) % n];
    if (a.y == b.y) continue;  // horizontal edges bound no area to their right
    // Counter-clockwise: points inside lie left of upward edges and right of
    // downward ones, so the weight of "right of this edge" is (a.y - b.y).
    const double sign = a.y < b.y ? -1.0 : 1.0;
    const Point lo = a.y < b.y ? a : b;
    const Point hi = a.y < b.y ? b : a;
    const double dxdy = (hi.x - lo.x) / (hi.y - lo.y);
    const int ja = static_cast<int>(std::floor(lo.y));
    const int jb = std::min(static_cast<int>(std::floor(hi.y)), j1);
    for (int j = ja; j <= jb; ++j) {
      const double ya = std::max(lo.y, static_cast<double>(j));
      const double yb = std::min(hi.y, static_cast<double>(j + 1));
      const double dy = yb - ya;
      if (dy <= 0.0) continue;
      const double xa = lo.x + (ya - lo.y) * dxdy;
      const double xb = lo.x + (yb - lo.y) * dxdy;
      const double x0 = std::min(xa, xb);
      const double x1 = std::max(xa, xb);
      const double weight = sign * dy;
      double* row = &acc_[static_cast<std::size_t>(j - j0) * w];
      const int k0 = static_cast<int>(std::floor(x0));
      const int k1 = static_cast<int>(std::floor(x1));
      double prev = 0.0;
      for (int k = k0; k <= k1; ++k) {
        const double c = ramp_mean(x0, x1, k + 1.0) - ramp_mean(x0, x1, static_cast<double>(k));
        row[k - i0] += weight * (c - prev);
        prev = c;
      }
      row[k1 + 1 - i0] += weight * (1.0 - prev);
    }
  }

  for (int r = 0; r < h; ++r) {
    const double* row = &acc_[static_cast<std::size_t>(r) * w];
    double cover = 0.0;
    for (int c = 0; c < w; ++c) {
      cover += row[c];
      if (cover > kCoverageFloor) {
        out.push_back({i0 + c, j0 + r, std::min(cover, 1.0)});
      }
    }
  }
}

double disc_quadrant_area(double r, double x, double y) {
  x = std::clamp(x, -r, r);
  y = std::clamp(y, -r, r);
  const double r2 = r * r;
  // Half-chord at abscissa X, as sqrt((r - X)(r + X)) to keep digits near |X| = r.
  auto chord = [r](double X) { return std::sqrt(std::max(0.0, (r - X) * (r + X))); };
  // S(X) = integral of sqrt(r^2 - X^2) dX. atan2(X, s) rather than asin(X / r):
  // asin loses half the digits near +-1, and the cells at the rim need them.
  auto S = [r2](double X, double s) { return 0.5 * (X * s + r2 * std::atan2(X, s)); };
  const double s_left = -0.25 * std::numbers::pi * r2;  // S(-r)
  // Height of the disc below y at abscissa X is clamp(y, -s, s) + s.
  const double w = chord(y);  // |X| < w: the line Y = y cuts the disc
  const double ay = std::abs(y);
  const double full = S(x, chord(x)) - s_left;  // integral of s over [-r, x]
  const double flat = std::max(0.0, std::min(x, w) + w);
  double curved = (x < -w ? S(x, chord(x)) : S(-w, ay)) - s_left;
  if (x > w) curved += S(x, chord(x)) - S(w, ay);
  const double clamped = y * flat + (y >= 0 ? curved : -curved);
  return clamped + full;
}

void Rasteriser::disc(double xc, double yc, double r, std::vector<CellCoverage>& out) {
  const int i0 = static_cast<int>(std::floor(xc - r));
  const int i1 = static_cast<int>(std::floor(xc + r));
  const int j0 = static_cast<int>(std::floor(yc - r));
  const int j1 = static_cast<int>(std::floor(yc + r));
  const double r2 = r * r;
  for (int j = j0; j <= j1; ++j) {
    const double y0 = j - yc, y1 = y0 + 1.0;
    for (int i = i0; i <= i1; ++i) {
      const double x0 = i - xc, x1 = x0 + 1.0;
      // Nearest and farthest points of the cell from the centre.
      const double nx = std::clamp(0.0, x0, x1), ny = std::clamp(0.0, y0, y1);
      if (nx * nx + ny * ny >= r2) continue;
      const double fx = std::max(std::abs(x0), std::abs(x1));
      const double fy = std::max(std::abs(y0), std::abs(y1));
      double a;
      if (fx * fx + fy * fy <= r2) {
        a = 1.0;
      } else {
        a = disc_quadrant_area(r, x1, y1) - disc_quadrant_area(r, x0, y1) -
            disc_quadrant_area(r, x1, y0) + disc_quadrant_area(r, x0, y0);
      }
      if (a > kCoverageFloor) out.push_back({i, j, std::min(a, 1.0)});
    }
  }
}

}  // namespace bdl::lbm
