// Exact area coverage of lattice cells by particle shapes.
//
// The lattice is the grid of square cells [i, i+1] x [j, j+1] in "cell
// coordinates" u = (x - x0) / h. For a convex polygon the coverage of every
// cell is computed exactly (up to rounding) by accumulating, per edge and per
// cell row, the signed area to the right of the edge and summing along the row
// (an edge-function rasteriser with analytic area, as used for anti-aliased
// glyphs). For a disc the cell area is an inclusion-exclusion over the four
// corners of the disc-quadrant area, which has a closed form.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace bdl::lbm {

struct CellCoverage {
  std::int32_t i, j;  // cell indices, not wrapped: may lie outside the lattice
  double fraction;    // covered area / h^2, in (0, 1]
};

struct Point {
  double x, y;
};

class Rasteriser {
 public:
  // Appends the cells covered by the convex polygon `v` (cell coordinates,
  // counter-clockwise) to `out`. Reuses internal scratch: no allocation once
  // it has grown to the largest polygon's bounding box.
  void polygon(std::span<const Point> v, std::vector<CellCoverage>& out);
  // Appends the cells covered by the disc of centre (xc, yc) and radius r
  // (cell coordinates) to `out`.
  void disc(double xc, double yc, double r, std::vector<CellCoverage>& out);

 private:
  std::vector<double> acc_;
};

// Area of the disc of radius r centred at the origin intersected with the
// quadrant {X < x, Y < y}.
double disc_quadrant_area(double r, double x, double y);

}  // namespace bdl::lbm
