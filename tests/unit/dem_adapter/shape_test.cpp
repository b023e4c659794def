// Shapes and mass properties (acceptance item 6): area, centroid and polar
// moment of a regular n-gon, a rectangle, a triangle and a disc against the
// closed-form values, the grain mass and moment of inertia in a World
// (area * density * depth), and the validation of vertex lists (convex,
// counter-clockwise, clear message otherwise).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "bdl/dem/geometry.hpp"
#include "bdl/dem/world.hpp"

namespace bdl::dem {
namespace {

constexpr double kPi = std::numbers::pi;

// Regular n-gon of circumradius R: A = n/2 R^2 sin(2 pi/n); the polar moment
// is the sum over the n isosceles triangles (apex at the centre) of
// A_t/6 (|p|^2 + |q|^2 + p.q) = A_t R^2 (2 + cos(2 pi/n)) / 6.
TEST(Shape, RegularPolygonMatchesClosedForm) {
  for (int n : {3, 4, 5, 6, 8, 12, 20}) {
    const double d = 2.8e-3, r = 0.5 * d;
    const Shape s = Shape::regular_polygon(n, d, 0.3);
    const double area = 0.5 * n * r * r * std::sin(2 * kPi / n);
    const double j = area * r * r * (2 + std::cos(2 * kPi / n)) / 6;
    EXPECT_NEAR(s.area(), area, 1e-14 * area) << n;
    EXPECT_NEAR(s.polar_moment(), j, 1e-13 * j) << n;
    EXPECT_NEAR(s.bounding_radius(), r, 1e-15) << n;
    EXPECT_EQ(s.vertices().size(), static_cast<std::size_t>(n));
    EXPECT_NEAR(s.centroid_offset().x, 0, 1e-18);
    EXPECT_NEAR(s.centroid_offset().y, 0, 1e-18);
  }
}

// Rectangle w x h given off-centre: A = w h, J = A (w^2 + h^2) / 12 about the
// centroid, which is the rectangle's centre.
TEST(Shape, RectangleMatchesClosedForm) {
  const double w = 4e-3, h = 1.5e-3, x0 = 0.7, y0 = -0.2;
  const std::vector<Vec2> v{{x0, y0}, {x0 + w, y0}, {x0 + w, y0 + h}, {x0, y0 + h}};
  const Shape s = Shape::polygon(v);
  const double area = w * h, j = area * (w * w + h * h) / 12;
  EXPECT_NEAR(s.area(), area, 1e-12 * area);
  EXPECT_NEAR(s.polar_moment(), j, 1e-9 * j);  // shifted by 0.7 m: cancellation
  EXPECT_NEAR(s.centroid_offset().x, x0 + 0.5 * w, 1e-15);
  EXPECT_NEAR(s.centroid_offset().y, y0 + 0.5 * h, 1e-15);
  EXPECT_NEAR(s.bounding_radius(), 0.5 * std::hypot(w, h), 1e-15);
}

// Triangle with sides a, b, c: J about the centroid = A (a^2 + b^2 + c^2) / 36.
TEST(Shape, TriangleMatchesClosedForm) {
  const std::vector<Vec2> v{{0, 0}, {3e-3, 0.5e-3}, {1e-3, 2e-3}};
  const Shape s = Shape::polygon(v);
  auto d2 = [](Vec2 p, Vec2 q) { return (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y); };
  const double area = 0.5 * std::abs(cross(v[1] - v[0], v[2] - v[0]));
  const double j = area * (d2(v[0], v[1]) + d2(v[1], v[2]) + d2(v[2], v[0])) / 36;
  EXPECT_NEAR(s.area(), area, 1e-14 * area);
  EXPECT_NEAR(s.polar_moment(), j, 1e-12 * j);
  EXPECT_NEAR(s.centroid_offset().x, (0 + 3e-3 + 1e-3) / 3, 1e-17);
  EXPECT_NEAR(s.centroid_offset().y, (0 + 0.5e-3 + 2e-3) / 3, 1e-17);
}

TEST(Shape, DiscMatchesClosedForm) {
  const Shape s = Shape::disc(3e-3);
  const double r = 1.5e-3;
  EXPECT_TRUE(s.is_disc());
  EXPECT_DOUBLE_EQ(s.radius(), r);
  EXPECT_NEAR(s.area(), kPi * r * r, 1e-20);
  EXPECT_NEAR(s.polar_moment(), 0.5 * kPi * r * r * r * r, 1e-26);
  EXPECT_NEAR(s.equivalent_diameter(), 3e-3, 1e-15);
}

// In a World: mass = area * density * depth, inertia = J * density * depth.
TEST(Shape, WorldMassAndInertia) {
  WorldParams p;
  p.depth = 0.5;
  p.material.density = 2650;
  World w(p);
  const Shape oct = Shape::regular_polygon(8, 3e-3);
  const Shape rect = Shape::polygon(std::vector<Vec2>{{0, 0}, {2e-3, 0}, {2e-3, 1e-3}, {0, 1e-3}});
  w.add_grain(oct, {0, 0, 0.4});
  w.add_grain(rect, {1, 1, 0});
  const double r = 1.5e-3;
  const double a_oct = 4 * r * r * std::sin(kPi / 4);
  const double j_oct = a_oct * r * r * (2 + std::cos(kPi / 4)) / 6;
  const double rho = 2650 * 0.5;
  EXPECT_NEAR(w.mass()[0], a_oct * rho, 1e-14 * a_oct * rho);
  EXPECT_NEAR(w.inertia()[0], j_oct * rho, 1e-13 * j_oct * rho);
  EXPECT_NEAR(w.mass()[1], 2e-6 * rho, 1e-13 * 2e-6 * rho);
  EXPECT_NEAR(w.inertia()[1], 2e-6 * (4e-6 + 1e-6) / 12 * rho, 1e-12 * 2e-6 * 5e-6 / 12 * rho);
  // A new density changes the masses.
  MaterialParams m = p.material;
  m.density = 5300;
  w.set_material(m);
  EXPECT_NEAR(w.mass()[0], 2 * a_oct * rho, 1e-14 * a_oct * rho);
}

std::string message_of(const std::vector<Vec2>& v) {
  try {
    (void)Shape::polygon(v);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Shape, RejectsBadVertexLists) {
  // Clockwise square.
  EXPECT_NE(message_of({{0, 0}, {0, 1}, {1, 1}, {1, 0}}).find("clockwise"), std::string::npos);
  // Concave arrow head.
  EXPECT_NE(message_of({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}}).find("convex"), std::string::npos);
  // Collinear vertex.
  EXPECT_NE(message_of({{0, 0}, {1, 0}, {2, 0}, {2, 2}}).find("convex"), std::string::npos);
  // Repeated vertex.
  EXPECT_NE(message_of({{0, 0}, {1, 0}, {1, 0}, {1, 1}}).find("convex"), std::string::npos);
  // A pentagram drawn with left turns only winds twice.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) star.push_back({std::cos(4 * kPi * k / 5), std::sin(4 * kPi * k / 5)});
  EXPECT_NE(message_of(star).find("convex"), std::string::npos);
  EXPECT_NE(message_of({{0, 0}, {1, 0}}).find("at least 3"), std::string::npos);
  EXPECT_THROW(Shape::regular_polygon(2, 1e-3), std::invalid_argument);
  EXPECT_THROW(Shape::regular_polygon(8, 0), std::invalid_argument);
  EXPECT_THROW(Shape::disc(-1), std::invalid_argument);
  EXPECT_TRUE(is_convex_ccw(std::vector<Vec2>{{0, 0}, {1, 0}, {0, 1}}));
}

}  // namespace
}  // namespace bdl::dem
