// Solver invariants: mass and momentum bookkeeping with a moving particle,
// a checkpoint read back stepping on to the bit,
// the sign of force and torque, and the configuration checks.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "bdl/lbm/solver.hpp"

namespace bdl::lbm {
namespace {

// h = 1 mm, tau = 0.8, nu = 1e-6: dt = 0.1 s, c = 1 cm/s.
SolverParams box(int nx, int ny) {
  SolverParams p;
  p.spacing_m = 1e-3;
  p.tau = 0.8;
  p.viscosity_m2_s = 1e-6;
  p.density_kg_m3 = 1000;
  p.domain = {0, 0, nx * 1e-3, ny * 1e-3};
  p.hydraulic_radius_multiplier = 1.0;
  return p;
}

Shape octagon(double r_m) {
  Shape s;
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * std::numbers::pi * k / 8 + 0.1;
    s.vertices.push_back({r_m * std::cos(a), r_m * std::sin(a)});
  }
  return s;
}

// One particle's state and its force, as the views need them.
struct One {
  std::uint32_t id = 1, shape = 0;
  double x = 0, y = 0, angle = 0, vx = 0, vy = 0, omega = 0;
  double fx = 0, fy = 0, torque = 0;
  ParticleView view() const {
    return {{&id, 1}, {&shape, 1}, {&x, 1}, {&y, 1}, {&angle, 1}, {&vx, 1}, {&vy, 1}, {&omega, 1}};
  }
  ForceView forces() { return {{&fx, 1}, {&fy, 1}, {&torque, 1}}; }
};

TEST(Solver, RejectsBadSetups) {
  auto p = box(20, 20);
  p.tau = 0.5;
  EXPECT_THROW(Solver{p}, std::invalid_argument);
  p = box(20, 20);
  p.domain.x_max = 20.5e-3;
  EXPECT_THROW(Solver{p}, std::invalid_argument);
  p = box(20, 20);
  p.periodic_x = true;
  p.walls[static_cast<int>(Side::x_min)] = true;
  EXPECT_THROW(Solver{p}, std::invalid_argument);
  p = box(20, 20);
  p.pressure_regions.push_back({"nowhere", false, {1, 1, 2, 2}, 0.0});
  EXPECT_THROW(Solver{p}, std::invalid_argument);
  Solver s(box(20, 20));
  Shape clockwise = octagon(2e-3);
  std::reverse(clockwise.vertices.begin(), clockwise.vertices.end());
  EXPECT_THROW(s.register_shape(3, clockwise), std::invalid_argument);
  One o;
  o.shape = 42;  // never registered
  EXPECT_THROW(s.step(o.view(), o.forces()), std::invalid_argument);
}

TEST(Solver, MassConservedInClosedBoxWithMovingParticle) {
  for (auto op : {SolidOperator::sc1, SolidOperator::sc2, SolidOperator::sc3}) {
    auto p = box(40, 40);
    p.walls = {true, true, true, true};
    p.solid_operator = op;
    Solver s(p);
    s.register_shape(0, octagon(6e-3));
    const double m0 = s.fluid_mass_kg();
    One o;
    const double c = s.units().c(), dt = s.units().dt_s;
    // The octagon circles the centre and spins: cells are covered and uncovered every step.
    const double R = 5e-3, period = 2000 * dt;
    for (int n = 0; n < 10000; ++n) {
      const double t = n * dt, w = 2 * std::numbers::pi / period;
      o.x = 20e-3 + R * std::cos(w * t);
      o.y = 20e-3 + R * std::sin(w * t);
      o.vx = -R * w * std::sin(w * t);
      o.vy = R * w * std::cos(w * t);
      o.omega = 0.02 * c / 6e-3;
      o.angle = o.omega * t;
      s.step(o.view(), o.forces());
    }
    ASSERT_GT(s.psm_cell_count(), 100u);
    EXPECT_NEAR(s.fluid_mass_kg() / m0, 1.0, 1e-12) << "operator " << static_cast<int>(op);
    EXPECT_LT(s.max_mach(), 0.1);
  }
}

TEST(Solver, FluidMomentumChangeEqualsMinusParticleForce) {
  auto p = box(50, 50);
  p.periodic_x = p.periodic_y = true;
  Solver s(p);
  s.register_shape(0, octagon(5e-3));
  One o;
  o.x = 25e-3;
  o.y = 25e-3;
  o.vx = 0.03 * s.units().c();
  o.vy = -0.01 * s.units().c();
  o.omega = 0.01 * s.units().c() / 5e-3;  // rim speed 0.01 c
  const double dt = s.units().dt_s;
  double fx_sum = 0, fy_sum = 0, ref = 0;
  const auto p0 = s.fluid_momentum();
  for (int n = 0; n < 600; ++n) {
    s.step(o.view(), o.forces());
    fx_sum += o.fx * dt;
    fy_sum += o.fy * dt;
    ref = std::max(ref, std::hypot(o.fx, o.fy) * dt);
    o.x += o.vx * dt;  // it crosses the periodic boundary on the way
    o.y += o.vy * dt;
    o.angle += o.omega * dt;
  }
  const auto p1 = s.fluid_momentum();
  ASSERT_GT(std::hypot(fx_sum, fy_sum), 10 * ref);  // a real exchange happened
  EXPECT_NEAR(p1[0] - p0[0], -fx_sum, 1e-9 * std::hypot(fx_sum, fy_sum));
  EXPECT_NEAR(p1[1] - p0[1], -fy_sum, 1e-9 * std::hypot(fx_sum, fy_sum));
}

// A fixed disc in a periodic stream driven by a body force: steady drag.
double steady_drag(double body_force_n_m3, double* balance) {
  auto p = box(60, 30);
  p.periodic_x = p.periodic_y = true;
  p.body_force_n_m3 = {body_force_n_m3, 0};
  Solver s(p);
  Shape disc;
  disc.radius_m = 5e-3;
  s.register_shape(0, disc);
  One o;
  o.x = 30e-3;
  o.y = 15e-3;
  for (int n = 0; n < 6000; ++n) s.step(o.view(), o.forces());
  // At steady state the body force on the fluid outside the solid is all
  // taken by the disc; the fluid inside the disc carries (1 - B) of it.
  const auto f = s.fields();
  double fluid = 0;
  for (double g : f.solid_fraction) fluid += 1.0 - g;
  *balance = o.fx / (body_force_n_m3 * fluid * 1e-6 * p.depth_m);
  EXPECT_NEAR(o.fy, 0.0, 1e-6 * std::abs(o.fx));
  return o.fx;
}

TEST(Solver, FixedDiscIsPushedDownstreamAndDragRisesWithSpeed) {
  double b1 = 0, b2 = 0;
  const double f1 = steady_drag(1e-3, &b1);
  const double f2 = steady_drag(2e-3, &b2);
  EXPECT_GT(f1, 0.0);
  EXPECT_GT(f2, 1.9 * f1);
  // Force balance at steady state, within the 5 % that B-weighting of the
  // forcing in partly covered cells leaves open.
  EXPECT_NEAR(b1, 1.0, 0.05);
  EXPECT_NEAR(b2, 1.0, 0.05);
}

TEST(Solver, SpinningDiscInStillFluidFeelsOpposingTorque) {
  auto p = box(60, 60);
  p.walls = {true, true, true, true};
  Solver s(p);
  Shape disc;
  disc.radius_m = 8e-3;
  s.register_shape(0, disc);
  for (double sign : {1.0, -1.0}) {
    One o;
    o.x = o.y = 30e-3;
    o.omega = sign * 0.02 * s.units().c() / 8e-3;
    for (int n = 0; n < 300; ++n) s.step(o.view(), o.forces());
    EXPECT_LT(o.torque * sign, 0.0);
    EXPECT_NEAR(o.fx, 0.0, 1e-3 * std::abs(o.torque) / 8e-3);
  }
}

TEST(Solver, ParticlesOutsideTheLatticeAreIgnoredAndPeriodicImagesWrap) {
  auto p = box(30, 30);
  p.periodic_x = true;
  p.walls[static_cast<int>(Side::y_min)] = p.walls[static_cast<int>(Side::y_max)] = true;
  Solver s(p);
  Shape disc;
  disc.radius_m = 3e-3;
  s.register_shape(0, disc);
  One o;
  o.x = 0.5e-3;  // straddles the periodic seam
  o.y = 15e-3;
  s.step(o.view(), o.forces());
  const auto f = s.fields();
  double covered = 0;
  for (double g : f.solid_fraction) covered += g;
  EXPECT_NEAR(covered, std::numbers::pi * 9.0, 1e-10);
}

}  // namespace
}  // namespace bdl::lbm

namespace bdl::lbm {
namespace {

// Threads map particles by strips; every cell must still sum its
// contributions in one order, so forces are bit-identical for 1 and 2 threads.
TEST(Solver, ForcesAreBitIdenticalForOneAndTwoThreads) {
  std::vector<std::array<double, 3>> result[2];
  for (int t = 1; t <= 2; ++t) {
    auto p = box(96, 48);
    p.periodic_x = p.periodic_y = true;
    p.threads = t;
    Solver s(p);
    s.register_shape(0, octagon(3e-3));
    std::vector<std::uint32_t> id, shape;
    std::vector<double> x, y, a, vx, vy, om;
    for (int k = 0; k < 60; ++k) {  // overlapping grains, some across the seam
      id.push_back(static_cast<std::uint32_t>(k));
      shape.push_back(0);
      x.push_back(1.6e-3 * k);
      y.push_back(24e-3 + 8e-3 * std::sin(0.7 * k));
      a.push_back(0.3 * k);
      vx.push_back(1e-4 * std::cos(0.1 * k));
      vy.push_back(-1e-4);
      om.push_back(0.01 * (k % 5));
    }
    std::vector<double> fx(60), fy(60), tq(60);
    for (int n = 0; n < 50; ++n) s.step({id, shape, x, y, a, vx, vy, om}, {fx, fy, tq});
    for (int k = 0; k < 60; ++k) result[t - 1].push_back({fx[k], fy[k], tq[k]});
  }
  for (int k = 0; k < 60; ++k) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(result[0][k][c], result[1][k][c]) << "grain " << k;
  }
  EXPECT_NE(result[0][10][0], 0.0);
}

// The sweep's fluid mass and Mach number are bit-identical for 1, 2 and 3
// threads: a resumed run may use other thread counts and must write the same
// rows (its fluid_mass column). A pressure strip sends a wave through a
// periodic box so that the rows' masses differ.
TEST(Solver, TheSweepsMassAndMachAreBitIdenticalForAnyThreadCount) {
  double mass[3], mach[3];
  for (int t = 1; t <= 3; ++t) {
    auto p = box(64, 131);
    p.periodic_x = p.periodic_y = true;
    p.pressure_regions.push_back({"strip", false, {0, 0, 64e-3, 3e-3}, 0.0});
    p.threads = t;
    Solver s(p);
    s.set_pressure("strip", 1e-3);  // 3 % of rho c_s^2 here
    for (int n = 0; n < 300; ++n) s.step();
    mass[t - 1] = s.swept_fluid_mass_kg();
    mach[t - 1] = s.max_mach();
  }
  for (int t = 2; t <= 3; ++t) {
    EXPECT_EQ(mass[t - 1], mass[0]) << t << " threads";
    EXPECT_EQ(mach[t - 1], mach[0]) << t << " threads";
  }
  EXPECT_GT(mach[0], 1e-3);
}

}  // namespace
}  // namespace bdl::lbm

namespace bdl::lbm {
namespace {

TEST(Solver, RejectsNonFiniteParticlesAndIgnoresFarAwayOnes) {
  auto p = box(30, 30);
  p.walls = {true, true, true, true};
  Solver s(p);
  s.register_shape(0, octagon(3e-3));
  One o;
  o.x = std::nan("");
  EXPECT_THROW(s.step(o.view(), o.forces()), std::invalid_argument);
  o.x = 1e30;  // far outside a walled lattice: no cell, no force
  o.y = 15e-3;
  s.step(o.view(), o.forces());
  EXPECT_EQ(s.psm_cell_count(), 0u);
  EXPECT_EQ(o.fx, 0.0);
}

TEST(Solver, PeriodicImagesMapLikeTheOriginal) {
  auto p = box(40, 40);
  p.periodic_x = p.periodic_y = true;
  double f[2][3];
  for (int image = 0; image < 2; ++image) {
    Solver s(p);
    s.register_shape(0, octagon(4e-3));
    One o;
    o.x = 10e-3 + image * 3 * 40e-3;  // three periods away
    o.y = 20e-3 - image * 40e-3;
    o.vx = 1e-4;
    for (int n = 0; n < 20; ++n) s.step(o.view(), o.forces());
    f[image][0] = o.fx;
    f[image][1] = o.fy;
    f[image][2] = o.torque;
  }
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(f[0][c], f[1][c], 1e-12 * std::abs(f[0][0]));
  EXPECT_LT(f[0][0], 0.0);  // moving +x through still fluid: dragged back
}

}  // namespace
}  // namespace bdl::lbm

namespace bdl::lbm {
namespace {

// solver.hpp, "Checkpoints": a channel driven by a pressure region past a
// moving octagon, written after 300 steps and read into a fresh Solver of
// the same parameters, steps on as the original does: forces, fields and
// mass the same to the bit. A Solver of another lattice, or of other
// pressure regions, refuses the file with its name.
TEST(Solver, ACheckpointReadBackStepsOnToTheBit) {
  auto p = box(60, 30);
  p.periodic_y = true;
  p.pressure_regions.push_back({"inlet", false, {0, 0, 2e-3, 30e-3}, 0.0});
  const std::string path = testing::TempDir() + "solver_test_checkpoint.bin";
  One o;
  o.y = 15e-3;
  const auto move = [&](Solver& s, int n0, int steps, std::vector<double>& forces) {
    for (int n = n0; n < n0 + steps; ++n) {
      o.x = 20e-3 + 2e-3 * std::sin(0.01 * n);
      o.vx = 2e-3 * 0.01 * std::cos(0.01 * n) / s.units().dt_s;
      o.angle = 0.002 * n;
      o.omega = 0.002 / s.units().dt_s;
      s.step(o.view(), o.forces());
      forces.insert(forces.end(), {o.fx, o.fy, o.torque});
    }
  };
  Solver a(p);
  a.register_shape(0, octagon(4e-3));
  a.set_pressure("inlet", 1e-3);
  std::vector<double> fa, fb;
  move(a, 0, 300, fa);
  {
    archive::Writer out(path, "solver_test", 1);
    a.save(out);
    out.commit();
  }
  fa.clear();
  move(a, 300, 400, fa);

  Solver b(p);
  b.register_shape(0, octagon(4e-3));  // shapes are not in the file
  archive::Reader in(path, "solver_test", 1);
  b.load(in);
  EXPECT_EQ(b.step_count(), 300u);
  move(b, 300, 400, fb);
  EXPECT_EQ(fa, fb);
  EXPECT_NE(fa.back(), 0.0);
  const Fields x = a.fields(), y = b.fields();
  EXPECT_EQ(x.density_kg_m3, y.density_kg_m3);
  EXPECT_EQ(x.ux_m_s, y.ux_m_s);
  EXPECT_EQ(a.fluid_mass_kg(), b.fluid_mass_kg());

  auto other = box(61, 30);
  other.periodic_y = true;
  other.pressure_regions = p.pressure_regions;
  Solver c(other);
  archive::Reader again(path, "solver_test", 1);
  EXPECT_THROW(c.load(again), archive::Error);
  auto no_inlet = box(60, 30);
  no_inlet.periodic_y = true;
  Solver d(no_inlet);
  archive::Reader third(path, "solver_test", 1);
  EXPECT_THROW(d.load(third), archive::Error);
}

}  // namespace
}  // namespace bdl::lbm
