// Specimen preparation (specimen.hpp): the random placement is reproducible
// from its seed (byte-identical poses, a different seed gives a different
// specimen), non-overlapping (no two bounding circles intersect, checked pair
// by pair), inside its region and within the size range; a compaction run
// twice from the same seed is bit-identical; a ~200-grain ring compacted by
// boundary-grain loading at 12.5 kPa settles within 0.02 of the study's void
// ratio 0.20 (with friction 0.3 while compacting; frictionless compaction
// with no target to stop at is denser, as the study says); the boundary
// loads add up to sigma * perimeter * depth; drilling removes exactly the
// grains whose centres lie in the cavity; a rectangle compacted by four
// servo walls (friction 0.05) settles with the walls at the compaction
// stress (1 %) and a dense void ratio, keeping the placement's aspect (10 %);
// ring_outline tells a circle of grains from a square of them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>
#include <numbers>
#include <vector>

#include "bdl/dem/specimen.hpp"

namespace bdl::dem {
namespace {

constexpr double kPi = std::numbers::pi;

PlacementParams small(std::size_t count, std::uint64_t seed) {
  PlacementParams p;
  p.count = count;
  p.seed = seed;
  return p;
}

std::vector<double> poses(const Placement& pl) {
  std::vector<double> v;
  for (const auto& g : pl.grains) {
    v.push_back(g.pose.x);
    v.push_back(g.pose.y);
    v.push_back(g.pose.angle);
    v.push_back(g.shape.bounding_radius());
  }
  return v;
}

TEST(Specimen, PlacementIsReproducibleAndNonOverlapping) {
  const PlacementParams p = small(500, 42);
  const Placement a = place_in_disc(p, {0.01, -0.02});
  const Placement b = place_in_disc(p, {0.01, -0.02});
  const auto va = poses(a), vb = poses(b);
  ASSERT_EQ(va.size(), vb.size());
  EXPECT_EQ(std::memcmp(va.data(), vb.data(), va.size() * sizeof(double)), 0);
  const auto vc = poses(place_in_disc(small(500, 43), {0.01, -0.02}));
  EXPECT_NE(std::memcmp(va.data(), vc.data(), va.size() * sizeof(double)), 0);

  ASSERT_EQ(a.grains.size(), 500u);
  double solid = 0, circles = 0;
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    const auto& g = a.grains[i];
    const double r = g.shape.bounding_radius();
    EXPECT_GE(2 * r, p.sizes.diameter_min * (1 - 1e-12));
    EXPECT_LE(2 * r, p.sizes.diameter_max * (1 + 1e-12));
    EXPECT_EQ(g.shape.vertices().size(), 8u);
    EXPECT_LE(std::hypot(g.pose.x - 0.01, g.pose.y + 0.02) + r, a.radius * (1 + 1e-12));
    if (i > 0) {
      EXPECT_LE(r, a.grains[i - 1].shape.bounding_radius());  // largest first
    }
    for (std::size_t j = 0; j < i; ++j) {
      const auto& h = a.grains[j];
      EXPECT_GE(std::hypot(g.pose.x - h.pose.x, g.pose.y - h.pose.y), r + h.shape.bounding_radius()) << i << " " << j;
    }
    solid += g.shape.area();
    circles += kPi * r * r;
  }
  EXPECT_NEAR(a.solid_area, solid, 1e-12 * solid);
  EXPECT_NEAR(circles / (kPi * a.radius * a.radius), p.placement_fraction, 1e-9);

  const Placement rect = place_in_rectangle(small(300, 5), 2.0, {1, 2});
  EXPECT_NEAR(rect.height, 2 * rect.width, 1e-15);
  for (const auto& g : rect.grains) {
    const double r = g.shape.bounding_radius();
    EXPECT_GE(g.pose.x - r, 1 - 1e-12);
    EXPECT_LE(g.pose.x + r, 1 + rect.width + 1e-12);
    EXPECT_GE(g.pose.y - r, 2 - 1e-12);
    EXPECT_LE(g.pose.y + r, 2 + rect.height + 1e-12);
  }
  PlacementParams bad = small(10, 1);
  bad.sizes.diameter_min = 4e-3;
  EXPECT_THROW((void)place_in_disc(bad, {0, 0}), std::invalid_argument);
  bad = small(10, 1);
  bad.sizes.sides = 2;
  EXPECT_THROW((void)draw_grains(bad), std::invalid_argument);
}

std::vector<unsigned char> compacted_state(std::uint64_t seed) {
  World w(WorldParams{});
  add_grains(w, place_in_disc(small(100, seed), {0, 0}));
  RingBoundary boundary({0, 0}, 2.85e-3);
  CompactionParams c;
  c.max_cycles = 2500;
  (void)compact_ring(w, boundary, c);
  std::vector<unsigned char> bytes;
  for (auto s : {w.x(), w.y(), w.angle(), w.vx(), w.vy(), w.omega()}) {
    const auto* b = reinterpret_cast<const unsigned char*>(s.data());
    bytes.insert(bytes.end(), b, b + s.size_bytes());
  }
  return bytes;
}

TEST(Specimen, SameSeedGivesBitIdenticalCompaction) {
  const auto a = compacted_state(9), b = compacted_state(9);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0);
}

TEST(Specimen, RingReachesTheStudysVoidRatio) {
  const PlacementParams p = small(200, 1);
  CompactionParams c;
  c.stress = 12.5e3;
  c.target_void_ratio = 0.20;
  c.friction = 0.3;
  World w(WorldParams{});
  const Placement pl = place_in_disc(p, {0, 0});
  add_grains(w, pl);
  RingBoundary boundary({0, 0}, 2.85e-3);
  const CompactionResult r = compact_ring(w, boundary, c);
  std::cout << "[ measured ] ring, friction 0.3: void ratio " << r.void_ratio << " after " << r.cycles
            << " cycles, radius " << r.radius << " m (placed in " << pl.radius << " m)\n";
  EXPECT_TRUE(r.settled);
  EXPECT_TRUE(r.within_tolerance);
  EXPECT_NEAR(r.void_ratio, 0.20, 0.02);
  EXPECT_LT(r.radius, 0.8 * pl.radius);
  EXPECT_DOUBLE_EQ(w.params().material.friction, 0.6);  // restored
  // The boundary loads: sigma * share * depth, about sigma * perimeter * depth in all.
  double fx = 0, fy = 0, f = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    fx += w.fx_ext()[i];
    fy += w.fy_ext()[i];
    f += std::hypot(w.fx_ext()[i], w.fy_ext()[i]);
  }
  EXPECT_NEAR(f, 12.5e3 * boundary.total_share(), 1e-9 * f);
  EXPECT_NEAR(boundary.total_share(), 2 * kPi * r.radius, 0.1 * 2 * kPi * r.radius);
  EXPECT_LT(std::hypot(fx, fy), 0.05 * f);
  EXPECT_GE(boundary.grains().size(), 30u);

  // Balanced: the same loads less one common force, which sums them to zero.
  const std::vector<double> ux(w.fx_ext().begin(), w.fx_ext().end()), uy(w.fy_ext().begin(), w.fy_ext().end());
  boundary.set_balanced(true);
  boundary.apply(w, 12.5e3);
  const double n_loaded = static_cast<double>(boundary.grains().size());
  double bx = 0, by = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    bx += w.fx_ext()[i];
    by += w.fy_ext()[i];
  }
  EXPECT_LT(std::hypot(bx, by), 1e-12 * f);
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (ux[i] == 0 && uy[i] == 0) {
      EXPECT_EQ(w.fx_ext()[i], 0.0);
      EXPECT_EQ(w.fy_ext()[i], 0.0);
      continue;
    }
    EXPECT_NEAR(w.fx_ext()[i], ux[i] - fx / n_loaded, 1e-12 * f);
    EXPECT_NEAR(w.fy_ext()[i], uy[i] - fy / n_loaded, 1e-12 * f);
  }
  boundary.set_balanced(false);
  boundary.apply(w, 12.5e3);

  // Bond, then drill a 10 mm cavity: exactly the grains centred inside go.
  EXPECT_GT(w.bond_all_contacts({50, 50}), 100u);
  std::vector<std::uint32_t> inside;
  for (std::size_t i = 0; i < w.size(); ++i)
    if (std::hypot(w.x()[i], w.y()[i]) < 0.01) inside.push_back(w.ids()[i]);
  const std::size_t before = w.size();
  const auto gone = remove_inside(w, {0, 0}, 0.01);
  EXPECT_EQ(gone, inside);
  EXPECT_EQ(w.size(), before - gone.size());
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_GE(std::hypot(w.x()[i], w.y()[i]), 0.01);
  EXPECT_TRUE(w.events().empty());

  // Frictionless compaction of the same specimen, for as many cycles, is
  // denser (with no target to stop at: target 0 asks for the densest).
  World w0(WorldParams{});
  add_grains(w0, pl);
  RingBoundary b0({0, 0}, 2.85e-3);
  c.friction = 0;
  c.target_void_ratio = 0;
  c.max_cycles = r.cycles;
  const CompactionResult r0 = compact_ring(w0, b0, c);
  std::cout << "[ measured ] ring, frictionless: void ratio " << r0.void_ratio << " after " << r0.cycles << " cycles\n";
  EXPECT_LT(r0.void_ratio, r.void_ratio - 0.02);
}

// The loose grains of a drilled face: without a bond, centre within the
// reach of the cavity's edge. Bonded grains there stay, and so do loose
// grains farther out.
TEST(Specimen, OnlyTheLooseGrainsAtTheFaceAreTakenOut) {
  World w(WorldParams{});
  const double d = 3e-3, h = 0.5 * d * std::cos(kPi / 8);
  const auto at = [&](double x, double y) { return w.add_grain(Shape::regular_polygon(8, d), {x, y, kPi / 8}); };
  const std::uint32_t bonded_a = at(0.011, 0), bonded_b = at(0.011 + 2 * h - 1e-7, 0);  // a bonded pair at the face
  const std::uint32_t loose_near = at(0, 0.012);                                         // alone, at the face
  const std::uint32_t loose_far = at(0, 0.020);                                          // alone, farther out
  const std::uint32_t touching = at(-0.012, 0);  // touches a bondless neighbour only
  at(-0.012 - 2 * h + 1e-7, 0);
  w.step(1e-12);
  // Bond the pair alone: bond while the others are apart, then bring them in.
  w.set_pose(touching, {-0.030, 0, kPi / 8});
  w.step(1e-12);
  ASSERT_EQ(w.bond_all_contacts({50, 50}), 1u);
  w.set_pose(touching, {-0.012, 0, kPi / 8});
  w.step(1e-12);
  const auto gone = remove_loose_at_face(w, {0, 0}, 0.010, 3.56e-3);
  EXPECT_EQ(gone, (std::vector<std::uint32_t>{loose_near, touching}));
  EXPECT_TRUE(w.contains(bonded_a));
  EXPECT_TRUE(w.contains(bonded_b));
  EXPECT_TRUE(w.contains(loose_far));
  EXPECT_EQ(w.bonds_intact(), 1u);
}

// limit_load_speed: a lone octagon of 19 g under 300 N (a boundary grain's
// load at 100 kPa) runs away at tens of m/s in 2000 steps; with a limit of
// 0.5 m/s its speed along the load never passes the limit by more than one
// step's gain (F / m * dt, 0.02 m/s), and its speed reaches the limit. The
// other part (a fluid force across the load) keeps acting throughout.
TEST(Specimen, AGrainThatOutrunsItsLoadIsNotLoaded) {
  constexpr double kDt = 1.3333e-6, kLoad = 300, kLimit = 0.5, kOther = 1.0;
  struct Run {
    double peak = 0, last = 0, across = 0;  // m/s: along the load (peak), speed (end), across (end)
    std::size_t unloaded_steps = 0;
    double mass = 0;
  };
  const auto run = [&](double limit) {
    World w(WorldParams{});
    w.add_grain(Shape::regular_polygon(8, 3e-3), {0.05, 0, 0});
    const std::vector<double> bfx{-kLoad}, bfy{0.0}, ofx{0.0}, ofy{kOther};
    const std::vector<std::size_t> loaded{0};
    Run r;
    r.mass = w.mass()[0];
    for (int k = 0; k < 2000; ++k) {
      if (limit > 0) {
        r.unloaded_steps += limit_load_speed(w, {bfx, bfy, ofx, ofy}, loaded, limit);
      } else {
        w.fx_ext()[0] = bfx[0] + ofx[0];
        w.fy_ext()[0] = bfy[0] + ofy[0];
      }
      w.step(kDt);
      r.peak = std::max(r.peak, -w.vx()[0]);
    }
    r.last = std::hypot(w.vx()[0], w.vy()[0]);
    r.across = w.vy()[0];
    return r;
  };
  const Run free = run(0), limited = run(kLimit);
  const double gain = kLoad / free.mass * kDt;
  std::cout << "[ measured ] along the load: free " << free.peak << " m/s, limited peak " << limited.peak << " m/s (limit "
            << kLimit << ", one step " << gain << "), unloaded in " << limited.unloaded_steps << " of 2000 steps\n";
  EXPECT_GT(free.peak, 20 * kLimit);
  EXPECT_LE(limited.peak, kLimit + gain);
  EXPECT_GE(limited.last, kLimit);
  EXPECT_GT(limited.unloaded_steps, 1000u);
  // The part across the load is the same with and without the limit.
  EXPECT_NEAR(limited.across, free.across, 1e-12);
  EXPECT_GT(limited.across, 0.0);
}

// Which grains limit_load_speed unloads: those their load drives (v . f > 0)
// whose surface, |v| + |omega| r_b, moves faster than the limit, however
// they move; a grain the load brakes or does no work on, or one slower,
// keeps boundary + other exactly.
TEST(Specimen, ADrivenGrainWhoseSurfaceOutrunsTheLimitIsUnloaded) {
  World w(WorldParams{});
  const auto at = [&](double x, Vec2 v, double omega = 0) {
    return w.add_grain(Shape::regular_polygon(8, 3e-3), {x, 0.05, 0}, v, omega);
  };
  at(0.00, {-0.6, 0});  // along its load (-x), faster than 0.5 m/s
  at(0.01, {-0.4, 0});  // along, slower
  at(0.02, {0.6, 0});   // against, faster: the load brakes it
  at(0.03, {-0.6, 0});  // as fast along, but not among the loaded
  at(0.04, {-0.05, 0.6});  // mostly across, driven, faster
  at(0.05, {0, 0.6});      // across only: the load does no work on it
  const double rb = w.shape(0).bounding_radius();
  at(0.06, {-0.01, 0}, 0.6 / rb);  // driven slowly, spinning: its corners at 0.61 m/s
  at(0.07, {-0.01, 0}, -0.4 / rb);  // spinning slower
  at(0.08, {0.45, 0.4}, 0.6 / rb);  // fast and spinning, but braked
  const std::vector<double> bfx(9, -100.0), bfy(9, 0.0);
  const std::vector<double> ofx{1, 2, 3, 4, 5, 6, 7, 8, 9}, ofy(9, 0.5);
  const std::vector<std::size_t> loaded{0, 1, 2, 4, 5, 6, 7, 8};
  EXPECT_EQ(limit_load_speed(w, {bfx, bfy, ofx, ofy}, loaded, 0.5), 3u);
  const std::vector<bool> unloaded{true, false, false, false, true, false, true, false, false};
  for (std::size_t i = 0; i < 9; ++i) {
    SCOPED_TRACE(i);
    if (i == 3) {
      EXPECT_EQ(w.fx_ext()[i], 0.0);  // untouched
      continue;
    }
    EXPECT_EQ(w.fx_ext()[i], unloaded[i] ? ofx[i] : bfx[i] + ofx[i]);
    EXPECT_EQ(w.fy_ext()[i], 0.5);
  }
  // At 0.65 m/s every grain is within the limit.
  EXPECT_EQ(limit_load_speed(w, {bfx, bfy, ofx, ofy}, loaded, 0.65), 0u);
  EXPECT_EQ(w.fx_ext()[0], -99.0);
  EXPECT_THROW(limit_load_speed(w, {bfx, bfy, ofx, ofy}, loaded, 0.0), std::invalid_argument);
  EXPECT_THROW(limit_load_speed(w, {bfx, bfy, ofx, ofy}, std::vector<std::size_t>{9}, 0.5), std::invalid_argument);
  const std::vector<double> short_part{0, 0};
  EXPECT_THROW(limit_load_speed(w, {short_part, bfy, ofx, ofy}, loaded, 0.5), std::invalid_argument);
}

// The slip the surface limit is for (B1H20's loaded edge at 100 kPa): a
// boundary grain pressed onto a single neighbour, its load 30 degrees off
// their line of centres, rolls off it. It spins up and runs across its load
// while its speed along the load stays about half its speed, so a limit on
// the speed along the load alone lets it pass twice the limit. Bounding the
// surface speed keeps it within the limit and a few steps' gain.
TEST(Specimen, AGrainRollingOffItsNeighbourIsHeldToTheLimit) {
  constexpr double kDt = 1.3333e-6, kLoad = 300, kLimit = 0.5, kD = 3e-3;
  const auto run = [&](double limit) {
    WorldParams wp;
    wp.material.local_damping = 0.7;
    World w(wp);
    const auto fixed = w.add_grain(Shape::disc(kD), {0, 0, 0});
    w.set_driven(fixed, true);
    const double theta = std::numbers::pi / 6, d = kD - 1e-6;
    w.add_grain(Shape::disc(kD), {d * std::sin(theta), d * std::cos(theta), 0});
    const std::vector<double> bfx{0, 0}, bfy{0, -kLoad}, none{0, 0};
    const std::vector<std::size_t> loaded{1};
    double peak = 0;  // m/s, the fastest surface speed
    for (int k = 0; k < 4000; ++k) {
      if (limit > 0) {
        limit_load_speed(w, {bfx, bfy, none, none}, loaded, limit);
      } else {
        w.fy_ext()[1] = -kLoad;
      }
      w.step(kDt);
      peak = std::max(peak, std::hypot(w.vx()[1], w.vy()[1]) + std::abs(w.omega()[1]) * 0.5 * kD);
    }
    return std::pair{peak, w.mass()[1]};
  };
  const auto [free, mass] = run(0);
  const double limited = run(kLimit).first;
  // A disc's surface gains (1 + 2) F / m dt a step at most: translation and spin.
  const double gain = 3 * kLoad / mass * kDt;
  std::cout << "[ measured ] surface speed rolling off: free " << free << " m/s, limited " << limited
            << " m/s (limit " << kLimit << ", a step's gain " << gain << ")\n";
  EXPECT_GT(free, 10 * kLimit);
  EXPECT_LE(limited, kLimit + gain);
}

// ring_outline: discs whose centres lie on a circle reach equally far in
// every sector; on an axis-aligned square the diagonal sectors reach farther
// than the axis ones, and the other way round for the square turned by 45
// degrees.
TEST(Specimen, RingOutlineTellsACircleFromASquare) {
  const double rd = 1e-3;
  const auto discs_at = [&](const std::vector<Vec2>& centres) {
    auto w = std::make_unique<World>(WorldParams{});
    for (Vec2 c : centres) w->add_grain(Shape::disc(2 * rd), {c.x, c.y, 0});
    return w;
  };
  const double r_circle = 0.05;
  std::vector<Vec2> circle;
  for (int k = 0; k < 180; ++k) {
    const double a = 2 * kPi * (k + 0.5) / 180;
    circle.push_back({r_circle * std::cos(a), r_circle * std::sin(a)});
  }
  const RingOutline oc = ring_outline(*discs_at(circle), {0, 0});
  EXPECT_NEAR(oc.reach_min, r_circle + rd, 1e-12);
  EXPECT_NEAR(oc.reach_max, r_circle + rd, 1e-12);
  EXPECT_NEAR(oc.fourfold, 1.0, 1e-12);

  const double half = 0.04;
  for (const double turn : {0.0, kPi / 4}) {
    std::vector<Vec2> square;
    for (int side = 0; side < 4; ++side)
      for (int k = 0; k < 40; ++k) {
        const double t = -half + 2 * half * k / 40.0;  // along the side, the corner at k = 0
        const Vec2 local = side == 0 ? Vec2{half, t} : side == 1 ? Vec2{-t, half} : side == 2 ? Vec2{-half, -t} : Vec2{t, -half};
        square.push_back({local.x * std::cos(turn) - local.y * std::sin(turn),
                          local.x * std::sin(turn) + local.y * std::cos(turn)});
      }
    const RingOutline os = ring_outline(*discs_at(square), {0, 0});
    EXPECT_NEAR(os.reach_max, half * std::sqrt(2.0) + rd, 1e-12) << "turn " << turn;  // a corner
    EXPECT_GE(os.reach_min, half + rd - 1e-12) << "turn " << turn;
    if (turn == 0) {
      EXPECT_GT(os.fourfold, 1.25);
    } else {
      EXPECT_LT(os.fourfold, 1 / 1.25);
    }
  }
  EXPECT_THROW(ring_outline(*discs_at(circle), {0, 0}, 4), std::invalid_argument);
  EXPECT_THROW(ring_outline(*discs_at(circle), {0, 0}, 38), std::invalid_argument);  // not a multiple of 4
  EXPECT_THROW(ring_outline(*discs_at(circle), {0, 0}, 12), std::invalid_argument);  // no middle near an axis
  EXPECT_NEAR(ring_outline(*discs_at(circle), {0, 0}, 72).fourfold, 1.0, 1e-12);
  EXPECT_THROW(ring_outline(World(WorldParams{}), {0, 0}), std::invalid_argument);
}

TEST(Specimen, RectangleSettlesUnderServoWalls) {
  World w(WorldParams{});
  const Placement pl = place_in_rectangle(small(200, 3), 1.0, {0, 0});
  add_grains(w, pl);
  const RectangleWalls walls = add_rectangle_walls(w, {0, 0}, pl.width, pl.height, 12.5e3);
  CompactionParams c;
  c.target_void_ratio = 0.24;  // 200 grains: the layer along the walls adds voids
  c.friction = 0.05;
  const CompactionResult r = compact_rectangle(w, walls, c);
  std::cout << "[ measured ] rectangle, friction 0.05: void ratio " << r.void_ratio << " after " << r.cycles
            << " cycles, " << r.width << " x " << r.height << " m, wall stress " << r.boundary_stress << " Pa\n";
  EXPECT_TRUE(r.settled);
  EXPECT_TRUE(r.within_tolerance);
  EXPECT_LT(r.void_ratio, 0.3);
  EXPECT_NEAR(r.boundary_stress, 12.5e3, 0.01 * 12.5e3);
  EXPECT_NEAR(r.void_ratio, rectangle_void_ratio(w, walls), 1e-12);
  EXPECT_NEAR(r.width, rectangle_width(w, walls), 1e-15);
  EXPECT_LT(r.width, 0.85 * pl.width);
  EXPECT_LT(r.height, 0.85 * pl.height);
  // The walls close in with speed caps in proportion to the sides.
  EXPECT_NEAR(r.height / r.width, pl.height / pl.width, 0.1 * pl.height / pl.width);
  for (std::size_t i : walls.index) EXPECT_EQ(w.wall(i).mode, WallMode::servo);
}

}  // namespace
}  // namespace bdl::dem
