// Moments of the D2Q9 equilibrium: sum feq = rho, sum feq e = rho u,
// sum feq e e = rho (c_s^2 I + u u) with c_s^2 = 1/3 (lattice units).
#include <gtest/gtest.h>

#include "bdl/lbm/units.hpp"
#include "d2q9.hpp"

namespace bdl::lbm {
namespace {

using namespace d2q9;

TEST(D2q9, WeightsSumToOneAndOppositesReverse) {
  double s = 0;
  for (int q = 0; q < Q; ++q) {
    s += w[q];
    EXPECT_EQ(ex[opp[q]], -ex[q]);
    EXPECT_EQ(ey[opp[q]], -ey[q]);
    EXPECT_EQ(w[opp[q]], w[q]);
  }
  EXPECT_NEAR(s, 1.0, 1e-15);
}

TEST(D2q9, EquilibriumMoments) {
  for (const auto [rho, ux, uy] : {std::array{1.0, 0.0, 0.0}, std::array{1.02, 0.05, -0.03},
                                   std::array{0.97, -0.08, 0.06}}) {
    double feq[Q];
    equilibrium(rho, ux, uy, feq);
    double m0 = 0, mx = 0, my = 0, pxx = 0, pxy = 0, pyy = 0;
    for (int q = 0; q < Q; ++q) {
      m0 += feq[q];
      mx += feq[q] * ex[q];
      my += feq[q] * ey[q];
      pxx += feq[q] * ex[q] * ex[q];
      pxy += feq[q] * ex[q] * ey[q];
      pyy += feq[q] * ey[q] * ey[q];
    }
    EXPECT_NEAR(m0, rho, 1e-15);
    EXPECT_NEAR(mx, rho * ux, 1e-15);
    EXPECT_NEAR(my, rho * uy, 1e-15);
    EXPECT_NEAR(pxx, rho * (1.0 / 3.0 + ux * ux), 1e-15);
    EXPECT_NEAR(pxy, rho * ux * uy, 1e-15);
    EXPECT_NEAR(pyy, rho * (1.0 / 3.0 + uy * uy), 1e-15);
  }
}

TEST(D2q9, CollisionConservesMassAndMomentum) {
  double f[Q];
  for (int q = 0; q < Q; ++q) f[q] = w[q] * (1.0 + 0.1 * q);
  double m0 = 0, mx = 0, my = 0;
  for (int q = 0; q < Q; ++q) {
    m0 += f[q];
    mx += f[q] * ex[q];
    my += f[q] * ey[q];
  }
  for (bool trt : {false, true}) {
    double g[Q];
    std::copy(f, f + Q, g);
    const Relax r{1.0 / 0.8, trt ? 1.3 : 1.0 / 0.8, 0.0, 0.0};
    if (trt) {
      collide<true, false, false, Op::sc1>(g, r, 0, 0, 0);
    } else {
      collide<false, false, false, Op::sc1>(g, r, 0, 0, 0);
    }
    double n0 = 0, nx = 0, ny = 0;
    for (int q = 0; q < Q; ++q) {
      n0 += g[q];
      nx += g[q] * ex[q];
      ny += g[q] * ey[q];
    }
    EXPECT_NEAR(n0, m0, 1e-14);
    EXPECT_NEAR(nx, mx, 1e-14);
    EXPECT_NEAR(ny, my, 1e-14);
  }
}

TEST(Units, StudyLatticeNumbers) {
  // The study's Table 4: h = 0.2 mm, tau = 0.521, nu = 3e-5 m2/s.
  const Units u = Units::from(2.0e-4, 0.521, 3.0e-5, 803, 1.0);
  EXPECT_NEAR(u.dt_s, 0.021 * 4e-8 / 9e-5, 1e-18);
  EXPECT_NEAR(u.c(), 2.0e-4 / u.dt_s, 1e-9);
  EXPECT_NEAR(u.cs() * u.cs() * 3.0, u.c() * u.c(), 1e-6);
  // Round trips.
  EXPECT_NEAR(u.density_lattice_to_gauge_pressure(u.gauge_pressure_to_density_lattice(6.0e3)), 6.0e3, 1e-8);
  EXPECT_NEAR(u.velocity_to_si(u.velocity_to_lattice(0.05)), 0.05, 1e-15);
  // A node of lattice density 1 weighs rho0 h^2 depth.
  EXPECT_NEAR(u.node_mass_to_si(1.0), 803 * 4e-8, 1e-15);
}

}  // namespace
}  // namespace bdl::lbm
