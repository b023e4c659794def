// The contact law of World (acceptance items 1, 3 and 4).
//
// 1. Two octagons pressed together: F_n = k_n * overlap to 1e-9 relative for
//    several orientations, the expected overlap computed here independently
//    of the library: the overlap polygon is assembled from the vertices of
//    each octagon inside the other and all edge-edge intersections (sorted by
//    angle about their mean, shoelace area); the chord joins the two
//    edge-edge intersections; overlap = area / chord.
// 3. Head-on elastic collisions without damping (face to face, vertex to
//    vertex, vertex to face, discs) conserve kinetic energy within 1 %; the
//    disc contact lasts pi sqrt(m_eff / k_n) (linear spring), and a normal
//    dashpot of ratio beta gives about the linear restitution
//    exp(-pi beta / sqrt(1 - beta^2)), also for a corner whose centroid is
//    off its normal (the dashpot is rated on the mass the contact meets).
// 4. A grain pressed on a wall (and on another grain) by a constant normal
//    force, then pulled by a slowly rising tangential force: it starts to slide
//    at the step where the tangential force reaches friction * F_n, with the
//    contact's shear force then exactly friction * F_n.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

#include "bdl/dem/world.hpp"

namespace bdl::dem {
namespace {

using Poly = std::vector<Vec2>;
constexpr double kPi = std::numbers::pi;

// ---- the independent overlap -------------------------------------------------
bool inside(const Poly& p, Vec2 q) {
  for (std::size_t k = 0; k < p.size(); ++k)
    if (cross(p[(k + 1) % p.size()] - p[k], q - p[k]) < 0) return false;
  return true;
}

bool segment_cross(Vec2 p, Vec2 p2, Vec2 q, Vec2 q2, Vec2& out) {
  const Vec2 r = p2 - p, s = q2 - q;
  const double den = cross(r, s);
  if (den == 0) return false;
  const double t = cross(q - p, s) / den, u = cross(q - p, r) / den;
  if (t < 0 || t > 1 || u < 0 || u > 1) return false;
  out = p + t * r;
  return true;
}

struct Independent {
  double area = 0;
  std::vector<Vec2> crossings;
};

Independent independent_overlap(const Poly& a, const Poly& b) {
  Independent out;
  Poly pts;
  for (auto v : a)
    if (inside(b, v)) pts.push_back(v);
  for (auto v : b)
    if (inside(a, v)) pts.push_back(v);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) {
      Vec2 c;
      if (segment_cross(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()], c)) {
        pts.push_back(c);
        out.crossings.push_back(c);
      }
    }
  if (pts.size() < 3) return out;
  Vec2 m;
  for (auto p : pts) m = m + p;
  m = (1.0 / static_cast<double>(pts.size())) * m;
  std::sort(pts.begin(), pts.end(),
            [m](Vec2 p, Vec2 q) { return std::atan2(p.y - m.y, p.x - m.x) < std::atan2(q.y - m.y, q.x - m.x); });
  double a2 = 0;
  for (std::size_t k = 0; k < pts.size(); ++k) a2 += cross(pts[k] - m, pts[(k + 1) % pts.size()] - m);
  out.area = 0.5 * a2;
  return out;
}

Poly octagon_world(double d, Vec2 c, double angle) {
  Poly p;
  for (int k = 0; k < 8; ++k) {
    const double a = angle + 2 * kPi * k / 8;
    p.push_back({c.x + 0.5 * d * std::cos(a), c.y + 0.5 * d * std::sin(a)});
  }
  return p;
}

WorldParams no_damping() {
  WorldParams p;
  p.material.local_damping = 0;
  return p;
}

TEST(ContactLaw, OctagonsNormalForceIsStiffnessTimesOverlap) {
  const double d = 3e-3;
  const double kn = 2e8;
  double worst = 0;
  int cases = 0;
  const double angles_a[] = {0.0, 0.1, kPi / 8, 0.5, 1.3};
  const double angles_b[] = {0.0, 0.25, kPi / 8, 0.77};
  const double dirs[] = {0.0, 0.4, 1.1, 2.6, -2.0};
  for (double ta : angles_a)
    for (double tb : angles_b)
      for (double phi : dirs) {
        // Centres 0.93 d apart: between face-to-face (0.924 d) and vertex-to-vertex (d).
        const double dist = 0.93 * d;
        const Vec2 cb{dist * std::cos(phi), dist * std::sin(phi)};
        const Independent ref = independent_overlap(octagon_world(d, {0, 0}, ta), octagon_world(d, cb, tb));
        if (ref.area <= 0 || ref.crossings.size() != 2) continue;
        World w(no_damping());
        w.add_grain(Shape::regular_polygon(8, d), {0, 0, ta});
        w.add_grain(Shape::regular_polygon(8, d), {cb.x, cb.y, tb});
        w.step(1e-7);
        ASSERT_EQ(w.contacts().size(), 1u);
        const Contact& c = w.contacts()[0];
        const Vec2 chord = ref.crossings[1] - ref.crossings[0];
        const double expected = kn * ref.area / norm(chord);
        const double rel = std::abs(c.normal_force - expected) / expected;
        worst = std::max(worst, rel);
        EXPECT_LT(rel, 1e-9) << ta << " " << tb << " " << phi;
        // Normal perpendicular to the chord, from the first grain to the second;
        // the point is the chord's midpoint.
        EXPECT_NEAR(dot(c.normal, chord), 0, 1e-9 * norm(chord));
        EXPECT_GT(dot(c.normal, cb), 0);
        const Vec2 mid = 0.5 * (ref.crossings[0] + ref.crossings[1]);
        EXPECT_NEAR(c.point.x, mid.x, 1e-9 * d);
        EXPECT_NEAR(c.point.y, mid.y, 1e-9 * d);
        EXPECT_EQ(c.shear_force, 0);
        // The grains get +-F_n n.
        EXPECT_NEAR(w.fx_contact()[1], c.normal_force * c.normal.x, 1e-9 * expected);
        EXPECT_NEAR(w.fy_contact()[0], -c.normal_force * c.normal.y, 1e-9 * expected);
        ++cases;
      }
  std::cout << "[ measured ] " << cases << " orientations, worst relative error of F_n " << worst << "\n";
  EXPECT_GE(cases, 60);
}

// ---- collisions ---------------------------------------------------------------
struct Collision {
  double energy_error = 0;
  double contact_time = 0;
  double v_after = 0;
};

Collision collide(const Shape& sa, double ta, const Shape& sb, double tb, double v, const WorldParams& p) {
  World w(p);
  const double gap = 0.2e-3;
  const double ra = sa.bounding_radius(), rb = sb.bounding_radius();
  w.add_grain(sa, {-ra - gap, 0, ta}, {v, 0});
  w.add_grain(sb, {rb + gap, 0, tb}, {-v, 0});
  const double dt = w.stable_time_step(0.2);
  const double e0 = w.kinetic_energy();
  bool touched = false;
  int steps_in_contact = 0, after = 0;
  for (int k = 0; k < 200000 && after < 20; ++k) {
    w.step(dt);
    if (!w.contacts().empty()) {
      touched = true;
      ++steps_in_contact;
    } else if (touched) {
      ++after;
    }
  }
  EXPECT_TRUE(touched);
  EXPECT_EQ(after, 20);
  Collision c;
  c.energy_error = std::abs(w.kinetic_energy() - e0) / e0;
  c.contact_time = steps_in_contact * dt;
  c.v_after = w.vx()[1];
  // Head-on: no rotation, no sideways motion.
  EXPECT_NEAR(w.omega()[0], 0, 1e-9);
  EXPECT_NEAR(w.vy()[1], 0, 1e-9 * v);
  return c;
}

TEST(ContactLaw, HeadOnElasticCollisionsConserveEnergy) {
  const WorldParams p = no_damping();
  const Shape oct = Shape::regular_polygon(8, 3e-3);
  const Shape big = Shape::regular_polygon(8, 3.56e-3);
  const Shape disc = Shape::disc(2.5e-3);
  struct Case {
    const char* name;
    const Shape* a;
    double ta;
    const Shape* b;
    double tb;
  } cases[] = {{"face to face", &oct, kPi / 8, &oct, kPi / 8},
               {"vertex to vertex", &oct, 0, &oct, 0},
               {"vertex to face", &oct, 0, &big, kPi / 8},
               {"disc to disc", &disc, 0, &disc, 0},
               {"disc to face", &disc, 0, &oct, kPi / 8}};
  for (const auto& c : cases) {
    const Collision r = collide(*c.a, c.ta, *c.b, c.tb, 0.1, p);
    std::cout << "[ measured ] " << c.name << ": relative kinetic energy change " << r.energy_error << "\n";
    EXPECT_LT(r.energy_error, 0.01) << c.name;
  }
  // Linear spring between equal discs: contact time pi sqrt(m_eff / k_n).
  const Collision r = collide(disc, 0, disc, 0, 0.1, p);
  const double m = disc.area() * 3000, t_c = kPi * std::sqrt(0.5 * m / 2e8);
  const double dt = 0.2 * std::sqrt(m / 2e8);
  EXPECT_NEAR(r.contact_time, t_c, 2 * dt);
}

TEST(ContactLaw, NormalDashpotGivesLinearRestitution) {
  WorldParams p = no_damping();
  p.material.normal_viscous_damping = 0.1;
  const Shape disc = Shape::disc(2.5e-3);
  const Collision r = collide(disc, 0, disc, 0, 0.1, p);
  const double beta = 0.1, e = std::exp(-kPi * beta / std::sqrt(1 - beta * beta));
  std::cout << "[ measured ] restitution " << r.v_after / 0.1 << " (linear dashpot theory " << e << ")\n";
  EXPECT_NEAR(r.v_after / 0.1, e, 0.03);
}

// A corner of a grain dropped onto a frictionless wall at 0.1 m/s, with a
// normal dashpot: the ratio of the corner's normal velocity after and before.
double corner_restitution(const Poly& vertices, double beta) {
  WorldParams p = no_damping();
  p.material.friction = 0;
  p.material.normal_viscous_damping = beta;
  World w(p);
  Wall floor;
  floor.point = {0, 0};
  floor.normal = {0, 1};
  floor.length = 1;
  w.add_wall(floor);
  const Shape shape = Shape::polygon(vertices);
  // vertices[0], the corner, lies 0.05 mm above the floor.
  const Vec2 arm = vertices[0] - shape.centroid_offset();
  w.add_grain(shape, {-arm.x, 0.05e-3 - arm.y, 0}, {0, -0.1});
  const double dt = w.stable_time_step(0.2);
  bool touched = false;
  int after = 0;
  Vec2 r = arm;
  for (int k = 0; k < 200000 && after < 5; ++k) {
    w.step(dt);
    if (!w.wall_contacts().empty()) {
      touched = true;
      r = w.wall_contacts()[0].point - Vec2{w.x()[0], w.y()[0]};
    } else if (touched) {
      ++after;
    }
  }
  EXPECT_TRUE(touched);
  return (w.vy()[0] + w.omega()[0] * r.x) / 0.1;
}

// The dashpot is rated on the mass the contact meets, rotation included: a
// corner whose centroid lies off its normal (a 6 x 1 mm bar at 45 degrees,
// where rotation halves that mass) rebounds as one straight below it (a
// square), the same right-angled corner on the same law. Rated on the
// translational mass, the eccentric one was damped at 1.4 times the ratio
// asked for and rebounded at 0.36 against 0.46 (beta 0.2; 0.75 against 0.81
// at 0.05); rated on this mass, 0.47 and 0.81.
TEST(ContactLaw, TheDashpotDampsAnEccentricCornerAsACentredOne) {
  const double mm = 1e-3;
  const Poly square{{0, 0}, {mm, mm}, {0, 2 * mm}, {-mm, mm}};
  const Poly bar{{0, 0}, {6 * mm, 6 * mm}, {5 * mm, 7 * mm}, {-mm, mm}};
  for (const double beta : {0.05, 0.2}) {
    const double centred = corner_restitution(square, beta), eccentric = corner_restitution(bar, beta);
    std::cout << "[ measured ] beta " << beta << ": corner restitution " << centred << " centred, " << eccentric
              << " eccentric\n";
    EXPECT_GT(centred, 0.3);
    EXPECT_LT(centred, 1.0);
    EXPECT_NEAR(eccentric, centred, 0.02) << "beta " << beta;
  }
}

// ---- onset of sliding -------------------------------------------------------------
struct Slide {
  double t_at_slide = 0, mu_fn_at_slide = 0, fs_at_slide = 0;
  double elastic_before = 0, disp_before = 0, disp_after = 0;
  bool slid = false, under_cap_before = true;
};

// A 4 x 1 mm rectangle pressed down by n_force onto a wall (on_grain = false)
// or onto a wider driven rectangle, then pulled along +x by T rising by dT per
// step. The external torque T * (y_c - y_contact) cancels the tipping moment
// so that the grain translates.
Slide slide(bool on_grain, double mu, double n_force, double dT) {
  WorldParams p;
  p.material.friction = mu;
  p.material.local_damping = 0.7;
  World w(p);
  const double wd = 4e-3, ht = 1e-3, ks = p.material.shear_stiffness;
  const double pen = n_force / p.material.normal_stiffness;
  const auto rect = [](double a, double b) {
    return Shape::polygon(std::vector<Vec2>{{-a / 2, -b / 2}, {a / 2, -b / 2}, {a / 2, b / 2}, {-a / 2, b / 2}});
  };
  std::size_t top;
  if (on_grain) {
    const std::uint32_t base = w.add_grain(rect(10e-3, 1e-3), {0, -0.5e-3, 0});
    w.set_driven(base, true);
    top = w.index_of(w.add_grain(rect(wd, ht), {0, 0.5 * ht - pen, 0}));
  } else {
    Wall floor;
    floor.point = {0, 0};
    floor.normal = {0, 1};
    floor.length = wd;
    w.add_wall(floor);
    top = w.index_of(w.add_grain(rect(wd, ht), {0, 0.5 * ht - pen, 0}));
  }
  const double dt = w.stable_time_step(0.2);
  w.fy_ext()[top] = -n_force;
  auto contact = [&](double& fn, double& fs, bool& sliding, Vec2& point) {
    if (on_grain) {
      EXPECT_EQ(w.contacts().size(), 1u);
      const Contact& c = w.contacts()[0];
      fn = c.normal_force, fs = c.shear_force, sliding = c.sliding, point = c.point;
    } else {
      EXPECT_EQ(w.wall_contacts().size(), 1u);
      const WallContact& c = w.wall_contacts()[0];
      fn = c.normal_force, fs = c.shear_force, sliding = c.sliding, point = c.point;
    }
  };
  for (int k = 0; k < 3000; ++k) w.step(dt);
  const double x0 = w.x()[top];
  Slide s;
  double t_force = 0;
  for (int k = 0; k < 400000; ++k) {
    t_force += dT;
    w.fx_ext()[top] = t_force;
    const double x_before = w.x()[top];
    w.step(dt);
    double fn, fs;
    bool sliding;
    Vec2 pt;
    contact(fn, fs, sliding, pt);
    w.torque_ext()[top] = t_force * (w.y()[top] - pt.y);
    if (!sliding) {
      if (std::abs(fs) >= mu * fn) s.under_cap_before = false;
      s.disp_before = x_before - x0;
      s.elastic_before = t_force / ks;
      continue;
    }
    s.slid = true;
    s.t_at_slide = t_force;
    s.mu_fn_at_slide = mu * fn;
    s.fs_at_slide = fs;  // along perp(normal) = -x: it opposes the pull
    break;
  }
  const double x_slide = w.x()[top];
  for (int k = 0; k < 3000; ++k) {
    t_force += dT;
    w.fx_ext()[top] = t_force;
    w.step(dt);
  }
  s.disp_after = w.x()[top] - x_slide;
  return s;
}

TEST(ContactLaw, SlidingStartsAtFrictionTimesNormalForce) {
  for (bool on_grain : {false, true}) {
    const double mu = 0.5, n_force = 100;
    const Slide s = slide(on_grain, mu, n_force, 2e-3);
    ASSERT_TRUE(s.slid) << on_grain;
    EXPECT_TRUE(s.under_cap_before);
    const double rel = std::abs(s.t_at_slide - s.mu_fn_at_slide) / s.mu_fn_at_slide;
    std::cout << "[ measured ] " << (on_grain ? "on a grain" : "on a wall")
              << ": pull at the first sliding step " << s.t_at_slide << " N, friction * F_n " << s.mu_fn_at_slide
              << " N, relative difference " << rel << "\n";
    EXPECT_LT(rel, 2e-4);
    EXPECT_NEAR(s.fs_at_slide, s.mu_fn_at_slide, 1e-12 * s.mu_fn_at_slide);
    EXPECT_NEAR(s.mu_fn_at_slide, mu * n_force, 1e-3 * mu * n_force);
    // Before: the elastic shear displacement T / k_s, plus the rocking that a
    // flat face allows (the chord midpoint gives no restoring moment for tilts
    // below overlap / face length: a fraction of a micrometre here); after: it
    // slides away.
    EXPECT_LT(s.disp_before, 2 * s.elastic_before);
    EXPECT_GT(s.disp_after, 100 * s.elastic_before);
  }
}

}  // namespace
}  // namespace bdl::dem
