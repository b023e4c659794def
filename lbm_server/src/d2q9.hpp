// D2Q9 lattice constants and the per-node collision, shared by the bulk
// kernel and the boundary paths. Internal to bdl::lbm.
#pragma once

#include <array>
#include <cstddef>

namespace bdl::lbm::d2q9 {

inline constexpr int Q = 9;
// Order: rest, the four axis directions, the four diagonals.
inline constexpr std::array<int, Q> ex{0, 1, 0, -1, 0, 1, -1, -1, 1};
inline constexpr std::array<int, Q> ey{0, 0, 1, 0, -1, 1, 1, -1, -1};
inline constexpr std::array<int, Q> opp{0, 3, 4, 1, 2, 7, 8, 5, 6};
inline constexpr double w0 = 4.0 / 9.0, w1 = 1.0 / 9.0, w2 = 1.0 / 36.0;
inline constexpr std::array<double, Q> w{w0, w1, w1, w1, w1, w2, w2, w2, w2};

// feq_q(rho, u) = w_q rho (1 + 3 e.u + 9/2 (e.u)^2 - 3/2 u^2), lattice units.
inline void equilibrium(double rho, double ux, double uy, double (&feq)[Q]) {
  const double u2 = 1.5 * (ux * ux + uy * uy);
  for (int q = 0; q < Q; ++q) {
    const double eu = ex[q] * ux + ey[q] * uy;
    feq[q] = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - u2);
  }
}

// Density and momentum of node n in q-major storage f[q * N + n].
inline void moments(const double* f, std::size_t N, std::size_t n, double& rho, double& jx, double& jy) {
  rho = jx = jy = 0;
  for (int q = 0; q < Q; ++q) {
    const double v = f[q * N + n];
    rho += v;
    jx += ex[q] * v;
    jy += ey[q] * v;
  }
}

enum class Op { sc1, sc2, sc3 };

struct Relax {
  double omega_plus;   // 1 / tau
  double omega_minus;  // equal to omega_plus for BGK
  double fx, fy;       // body force, lattice units (per node per step)
};

// Result of one node's update besides the new populations.
struct NodeOut {
  double rho, ux, uy;  // velocity of the node (with half the body force)
  double mx, my;       // momentum the solid term gave the fluid (B sum_q Omega^s_q e_q)
};

// One node: in `f` the streamed (pre-collision) populations, out the
// post-collision ones. B is the solid weight, (usx, usy) the solid velocity.
// kTrt selects two relaxation rates, kForce Guo forcing, kPsm the solid term.
template <bool kTrt, bool kForce, bool kPsm, Op kOp>
inline NodeOut collide(double (&f)[Q], const Relax& r, double B, double usx, double usy) {
  double rho = 0, jx = 0, jy = 0;
  for (int q = 0; q < Q; ++q) {
    rho += f[q];
    jx += ex[q] * f[q];
    jy += ey[q] * f[q];
  }
  const double inv_rho = 1.0 / rho;
  double ux = jx * inv_rho, uy = jy * inv_rho;
  if constexpr (kForce) {
    ux += 0.5 * r.fx * inv_rho;
    uy += 0.5 * r.fy * inv_rho;
  }
  double feq[Q];
  equilibrium(rho, ux, uy, feq);

  double post[Q];
  if constexpr (kTrt) {
    for (int q = 0; q < Q; ++q) {
      const int o = opp[q];
      const double fp = 0.5 * (f[q] + f[o]), fm = 0.5 * (f[q] - f[o]);
      const double ep = 0.5 * (feq[q] + feq[o]), em = 0.5 * (feq[q] - feq[o]);
      post[q] = -r.omega_plus * (fp - ep) - r.omega_minus * (fm - em);
    }
  } else {
    for (int q = 0; q < Q; ++q) post[q] = -r.omega_plus * (f[q] - feq[q]);
  }
  if constexpr (kForce) {
    // Guo et al. (2002): the odd part of the source relaxes with omega_minus,
    // the even part with omega_plus (identical for BGK).
    const double am = 1.0 - 0.5 * r.omega_minus, ap = 1.0 - 0.5 * r.omega_plus;
    const double uf = ux * r.fx + uy * r.fy;
    for (int q = 0; q < Q; ++q) {
      const double ef = ex[q] * r.fx + ey[q] * r.fy;
      const double eu = ex[q] * ux + ey[q] * uy;
      post[q] += w[q] * (am * 3.0 * ef + ap * (9.0 * eu * ef - 3.0 * uf));
    }
  }

  NodeOut out{rho, ux, uy, 0.0, 0.0};
  if constexpr (kPsm) {
    double fs[Q];
    equilibrium(rho, usx, usy, fs);
    double mx = 0, my = 0;
    const double fluid = 1.0 - B;
    double g[Q];  // Omega^s reads opposite populations: update out of place
    for (int q = 0; q < Q; ++q) {
      const int o = opp[q];
      double omega_s;
      if constexpr (kOp == Op::sc1) {
        omega_s = f[o] - f[q] + fs[q] - feq[o];
      } else if constexpr (kOp == Op::sc2) {
        omega_s = fs[q] - f[q] + (1.0 - r.omega_plus) * (f[q] - feq[q]);
      } else {
        omega_s = f[o] - f[q] + 6.0 * w[q] * rho * (ex[q] * usx + ey[q] * usy);
      }
      const double s = B * omega_s;
      mx += ex[q] * s;
      my += ey[q] * s;
      g[q] = f[q] + fluid * post[q] + s;
    }
    for (int q = 0; q < Q; ++q) f[q] = g[q];
    out.mx = mx;
    out.my = my;
  } else {
    for (int q = 0; q < Q; ++q) f[q] += post[q];
  }
  return out;
}

}  // namespace bdl::lbm::d2q9
