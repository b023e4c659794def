// bdl::dem geometry — grain shapes of the native 2D polygon DEM and their
// mass properties.
//
// Units: lengths in m, areas in m^2, second moments of area in m^4, angles in
// rad. A shape is stored in its body frame with the centroid at the origin;
// polygon vertices are counter-clockwise. Nothing here knows about density or
// depth: `World` multiplies by `density * depth` to get kg and kg m^2.
#pragma once

#include <cmath>
#include <span>
#include <vector>

namespace bdl::dem {

struct Vec2 {
  double x = 0, y = 0;
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
constexpr Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
// z component of the 3D cross product.
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// a rotated by +90 degrees.
constexpr Vec2 perp(Vec2 a) { return {-a.y, a.x}; }
inline double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline Vec2 unit(Vec2 a) { return (1.0 / norm(a)) * a; }
// a rotated by an angle whose cosine and sine are given.
constexpr Vec2 rotate(Vec2 a, double c, double s) { return {c * a.x - s * a.y, s * a.x + c * a.y}; }

// Area, centroid and polar second moment (about the centroid) of a simple
// counter-clockwise polygon, by the shoelace sums.
struct PolygonProperties {
  double area = 0;       // m^2
  Vec2 centroid;         // m, in the frame of the vertices
  double polar_moment = 0;  // m^4, integral of r^2 dA about the centroid
};
PolygonProperties polygon_properties(std::span<const Vec2> vertices);

// True when the polygon has at least three vertices, is strictly convex
// (no collinear or repeated vertices) and counter-clockwise.
bool is_convex_ccw(std::span<const Vec2> vertices);

// A grain shape: a convex polygon or a disc, body frame, centroid at the origin.
class Shape {
 public:
  // Regular n-gon (n >= 3) of circumscribed diameter `diameter`; the first
  // vertex lies at angle `rotation` from the body x axis.
  static Shape regular_polygon(int sides, double diameter, double rotation = 0);
  // Arbitrary convex polygon. The vertices must be counter-clockwise and
  // strictly convex (std::invalid_argument otherwise, saying which); they are
  // shifted so that the centroid is the origin (`centroid_offset()` says by
  // how much).
  static Shape polygon(std::span<const Vec2> vertices);
  static Shape disc(double diameter);

  Shape() = default;

  bool is_disc() const { return vertices_.empty(); }
  // Disc radius (m); 0 for polygons.
  double radius() const { return radius_; }
  // Body-frame vertices, counter-clockwise, centroid at the origin (empty for a disc).
  std::span<const Vec2> vertices() const { return vertices_; }
  double area() const { return area_; }                  // m^2
  double polar_moment() const { return polar_moment_; }  // m^4 about the centroid
  // Distance from the centroid to the farthest boundary point (m).
  double bounding_radius() const { return bounding_radius_; }
  // Diameter of the disc with the same area (m).
  double equivalent_diameter() const;
  // Where the centroid lay in the frame the vertices were given in (m).
  Vec2 centroid_offset() const { return centroid_offset_; }

  // Every field as stored, for checkpoints: from_parts gives back the same
  // shape to the bit, which building it again from its vertices (a centroid
  // shift and sums in floating point) would not promise.
  struct Parts {
    std::vector<Vec2> vertices;
    double radius = 0, area = 0, polar_moment = 0, bounding_radius = 0;
    Vec2 centroid_offset;
  };
  Parts parts() const { return {vertices_, radius_, area_, polar_moment_, bounding_radius_, centroid_offset_}; }
  static Shape from_parts(Parts p);

 private:
  std::vector<Vec2> vertices_;
  double radius_ = 0;
  double area_ = 0;
  double polar_moment_ = 0;
  double bounding_radius_ = 0;
  Vec2 centroid_offset_;
};

}  // namespace bdl::dem
