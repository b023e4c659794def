#include "bdl/dem/geometry.hpp"

#include <algorithm>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace bdl::dem {

PolygonProperties polygon_properties(std::span<const Vec2> v) {
  PolygonProperties out;
  const std::size_t n = v.size();
  if (n < 3) return out;
  // Shift to the first vertex first: the sums then stay well conditioned
  // for a small polygon far from the origin.
  const Vec2 o = v[0];
  double a2 = 0, cx = 0, cy = 0, j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = v[k] - o, q = v[(k + 1) % n] - o;
    const double c = cross(p, q);
    a2 += c;
    cx += (p.x + q.x) * c;
    cy += (p.y + q.y) * c;
    j += c * (p.x * p.x + p.x * q.x + q.x * q.x + p.y * p.y + p.y * q.y + q.y * q.y);
  }
  out.area = 0.5 * a2;
  if (a2 == 0) return out;
  const Vec2 c_rel{cx / (3 * a2), cy / (3 * a2)};
  out.centroid = o + c_rel;
  // j/12 is the polar moment about o; move it to the centroid.
  out.polar_moment = j / 12.0 - out.area * dot(c_rel, c_rel);
  return out;
}

bool is_convex_ccw(std::span<const Vec2> v) {
  const std::size_t n = v.size();
  if (n < 3) return false;
  double scale = 0;
  for (const auto& p : v) scale = std::max({scale, std::abs(p.x - v[0].x), std::abs(p.y - v[0].y)});
  if (scale == 0) return false;
  const double eps = 1e-12 * scale * scale;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = v[k], b = v[(k + 1) % n], c = v[(k + 2) % n];
    if (cross(b - a, c - b) <= eps) return false;
  }
  // Every turn is a left turn; the total turning must be one revolution, not
  // several (a star drawn with left turns only).
  double turning = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = v[k], b = v[(k + 1) % n], c = v[(k + 2) % n];
    const Vec2 e1 = b - a, e2 = c - b;
    turning += std::atan2(cross(e1, e2), dot(e1, e2));
  }
  return std::abs(turning - 2 * std::numbers::pi) < 1e-6;
}

Shape Shape::regular_polygon(int sides, double diameter, double rotation) {
  if (sides < 3) throw std::invalid_argument("regular polygon: needs at least 3 sides, got " + std::to_string(sides));
  if (!(diameter > 0)) throw std::invalid_argument("regular polygon: diameter must be > 0");
  std::vector<Vec2> v(static_cast<std::size_t>(sides));
  const double r = 0.5 * diameter;
  for (int k = 0; k < sides; ++k) {
    const double a = rotation + 2 * std::numbers::pi * k / sides;
    v[static_cast<std::size_t>(k)] = {r * std::cos(a), r * std::sin(a)};
  }
  return polygon(v);
}

Shape Shape::polygon(std::span<const Vec2> vertices) {
  if (vertices.size() < 3)
    throw std::invalid_argument("polygon shape: needs at least 3 vertices, got " + std::to_string(vertices.size()));
  for (const auto& p : vertices)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw std::invalid_argument("polygon shape: vertex not finite");
  if (!is_convex_ccw(vertices)) {
    const auto props = polygon_properties(vertices);
    if (props.area < 0)
      throw std::invalid_argument("polygon shape: vertices are clockwise; give them counter-clockwise");
    throw std::invalid_argument("polygon shape: vertices are not strictly convex (" + std::to_string(vertices.size()) +
                                " vertices; concave, collinear or repeated)");
  }
  const auto props = polygon_properties(vertices);
  Shape s;
  s.centroid_offset_ = props.centroid;
  s.vertices_.reserve(vertices.size());
  for (const auto& p : vertices) {
    s.vertices_.push_back(p - props.centroid);
    s.bounding_radius_ = std::max(s.bounding_radius_, norm(s.vertices_.back()));
  }
  s.area_ = props.area;
  s.polar_moment_ = props.polar_moment;
  return s;
}

Shape Shape::from_parts(Parts p) {
  Shape s;
  s.vertices_ = std::move(p.vertices);
  s.radius_ = p.radius;
  s.area_ = p.area;
  s.polar_moment_ = p.polar_moment;
  s.bounding_radius_ = p.bounding_radius;
  s.centroid_offset_ = p.centroid_offset;
  return s;
}

Shape Shape::disc(double diameter) {
  if (!(diameter > 0) || !std::isfinite(diameter)) throw std::invalid_argument("disc shape: diameter must be > 0");
  Shape s;
  s.radius_ = 0.5 * diameter;
  s.area_ = std::numbers::pi * s.radius_ * s.radius_;
  s.polar_moment_ = 0.5 * s.area_ * s.radius_ * s.radius_;
  s.bounding_radius_ = s.radius_;
  return s;
}

double Shape::equivalent_diameter() const { return 2 * std::sqrt(area_ / std::numbers::pi); }

}  // namespace bdl::dem
