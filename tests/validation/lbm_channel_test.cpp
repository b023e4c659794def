// Body-force driven channel between half-way bounce-back walls.
//
// Reference: the analytic lattice solution of D2Q9 BGK with half-way
// bounce-back for Poiseuille flow (He, Zou, Luo & Dembo 1997; Ginzburg &
// d'Humieres 2003), as summarised in ../shared REFERENCES "Poiseuille":
//   u(y) = G y (a - y) / (2 mu) + G h^2 (16 L - 3) / (24 mu),  L = (tau - 1/2)^2,
// a parabola plus a uniform offset that vanishes at tau = 1/2 + sqrt(3/16).
// TRT with the magic parameter Lambda = 3/16 has no offset for any tau.
// The lattice solution is exact up to the steady-state residual, so the
// tolerance is 1e-6 of u_max (the run stops at a relative change of 1e-11 per
// step, which bounds the distance from steady state to about 1e-11 T / dt
// with T the viscous time a^2 / (pi^2 nu): below 1e-6 here).
#include <gtest/gtest.h>

#include <cmath>

#include "bdl/lbm/solver.hpp"

namespace bdl::lbm {
namespace {

struct Channel {
  std::vector<double> u;  // cell-centred x velocity across the channel, m/s
  double G, mu, h, a;
};

Channel run_channel(Collision collision, double tau, int ny) {
  SolverParams p;
  p.spacing_m = 1e-3;
  p.tau = tau;
  p.viscosity_m2_s = 1e-6 * (tau - 0.5) / 0.3;  // keeps dt = 0.1 s
  p.density_kg_m3 = 1000;
  p.collision = collision;
  p.domain = {0, 0, 4e-3, ny * 1e-3};
  p.periodic_x = true;
  p.walls[static_cast<int>(Side::y_min)] = p.walls[static_cast<int>(Side::y_max)] = true;
  const double G = 1e-4;  // N/m3
  p.body_force_n_m3 = {G, 0};
  Solver s(p);
  // Rounding sets a floor near 1e-14 on the per-step change at these speeds.
  for (int k = 0; k < 2000; ++k) {
    for (int n = 0; n < 500; ++n) s.step();
    if (s.relative_change() < 1e-11) break;
  }
  EXPECT_LT(s.relative_change(), 1e-9);  // the design's steady criterion
  const auto f = s.fields();
  Channel c{{}, G, p.density_kg_m3 * p.viscosity_m2_s, p.spacing_m, ny * p.spacing_m};
  for (int j = 0; j < ny; ++j) c.u.push_back(f.ux_m_s[1 + s.nx() * j]);
  return c;
}

double analytic(const Channel& c, int j, double offset_factor) {
  const double y = (j + 0.5) * c.h;
  return c.G * y * (c.a - y) / (2 * c.mu) + offset_factor * c.G * c.h * c.h / (24 * c.mu);
}

TEST(Channel, BgkMatchesParabolaPlusItsBounceBackOffset) {
  for (double tau : {0.6, 0.8, 1.2}) {
    const Channel c = run_channel(Collision::bgk, tau, 16);
    const double L = (tau - 0.5) * (tau - 0.5);
    const double umax = c.G * c.a * c.a / (8 * c.mu);
    for (int j = 0; j < 16; ++j) {
      EXPECT_NEAR(c.u[j], analytic(c, j, 16 * L - 3), 1e-6 * umax) << "tau " << tau << " cell " << j;
    }
  }
}

TEST(Channel, TrtWithMagicParameterHasNoOffset) {
  for (double tau : {0.6, 0.8, 1.2}) {
    const Channel c = run_channel(Collision::trt, tau, 16);
    const double umax = c.G * c.a * c.a / (8 * c.mu);
    for (int j = 0; j < 16; ++j) {
      EXPECT_NEAR(c.u[j], analytic(c, j, 0.0), 1e-6 * umax) << "tau " << tau << " cell " << j;
    }
  }
}

}  // namespace
}  // namespace bdl::lbm
