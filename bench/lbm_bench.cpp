// lbm_bench: MLUPS of the bdl D2Q9 kernels on the study's TWHC lattice.
//
//   lbm_bench [--nx 650] [--steps 200] [--threads 1] [--grains 2000]
//
// Prints one JSON object on standard output:
//   mlups_bgk  plain BGK, periodic nx x nx, FP64
//   mlups_trt  plain TRT, same lattice
//   mlups_psm  the same lattice with `grains` octagons (2.14-3.56 mm, h = 0.2 mm,
//              hydraulic radius multiplier 0.8) mapped and moving every step:
//              coverage, solid velocity, the PSM collision and the forces
// MLUPS counts every lattice node once per step (nx * nx * steps / s).
// --only fluid|psm runs one part (for profiling); the other reads 0.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "bdl/lbm/solver.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using bdl::lbm::Solver;
using bdl::lbm::SolverParams;

struct Args {
  int nx = 650;
  int steps = 200;
  int threads = 1;
  int grains = 2000;
  bool fluid = true, psm = true;  // --only fluid|psm for profiling one part
};

Args parse(int argc, char** argv) {
  Args a;
  for (int k = 1; k < argc; ++k) {
    auto next = [&]() {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "lbm_bench: %s needs a value\n", argv[k]);
        std::exit(2);
      }
      return std::atoi(argv[++k]);
    };
    if (!std::strcmp(argv[k], "--nx")) a.nx = next();
    else if (!std::strcmp(argv[k], "--steps")) a.steps = next();
    else if (!std::strcmp(argv[k], "--threads")) a.threads = next();
    else if (!std::strcmp(argv[k], "--grains")) a.grains = next();
    else if (!std::strcmp(argv[k], "--only") && k + 1 < argc) {
      const std::string what = argv[++k];
      a.fluid = what == "fluid";
      a.psm = what == "psm";
    }
    else {
      std::fprintf(stderr, "usage: lbm_bench [--nx N] [--steps N] [--threads N] [--grains N] [--only fluid|psm]\n");
      std::exit(2);
    }
  }
  if (a.nx < 16 || a.steps < 1 || a.threads < 1 || a.grains < 0) {
    std::fprintf(stderr, "lbm_bench: bad arguments\n");
    std::exit(2);
  }
  return a;
}

SolverParams lattice(const Args& a, bdl::lbm::Collision c) {
  SolverParams p;  // the study's Table 4 fluid: h = 0.2 mm, tau = 0.521
  const double half = 0.5 * a.nx * p.spacing_m;
  p.domain = {-half, -half, half, half};
  p.periodic_x = p.periodic_y = true;
  p.collision = c;
  p.threads = a.threads;
  return p;
}

double time_fluid_only(const Args& a, bdl::lbm::Collision c) {
  Solver s(lattice(a, c));
  for (int k = 0; k < 10; ++k) s.step();  // first touch of the pages
  const auto t0 = Clock::now();
  for (int k = 0; k < a.steps; ++k) s.step();
  const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
  return static_cast<double>(a.nx) * a.nx * a.steps / sec / 1e6;
}

struct Grains {
  std::vector<std::uint32_t> id, shape;
  std::vector<double> x, y, angle, vx, vy, omega, fx, fy, torque;
};

// Grains on a jittered square grid inside the ring 10 mm < r < 0.48 * width,
// one registered octagon per grain (sizes uniform in 2.14-3.56 mm), moving
// slowly and rotating so that coverage changes every step.
Grains make_grains(const Args& a, Solver& s) {
  Grains g;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double h = 2.0e-4, outer = 0.48 * a.nx * h, inner = 0.010;
  const double area = std::numbers::pi * (outer * outer - inner * inner);
  const double pitch = std::sqrt(area / std::max(a.grains, 1)) * 0.97;
  const int m = static_cast<int>(outer / pitch) + 1;
  for (int j = -m; j <= m && static_cast<int>(g.id.size()) < a.grains; ++j) {
    for (int i = -m; i <= m && static_cast<int>(g.id.size()) < a.grains; ++i) {
      const double x = pitch * (i + 0.2 * (u(rng) - 0.5)), y = pitch * (j + 0.2 * (u(rng) - 0.5));
      const double r = std::hypot(x, y);
      if (r < inner || r > outer) continue;
      const auto k = static_cast<std::uint32_t>(g.id.size());
      const double radius = 0.5 * (2.14e-3 + (3.56e-3 - 2.14e-3) * u(rng));
      bdl::lbm::Shape oct;
      for (int v = 0; v < 8; ++v) {
        oct.vertices.push_back({radius * std::cos(std::numbers::pi * v / 4),
                                radius * std::sin(std::numbers::pi * v / 4)});
      }
      s.register_shape(k, oct);
      g.id.push_back(k);
      g.shape.push_back(k);
      g.x.push_back(x);
      g.y.push_back(y);
      g.angle.push_back(u(rng));
      g.vx.push_back(-0.02 * x / r);  // inward, 2 cm/s
      g.vy.push_back(-0.02 * y / r);
      g.omega.push_back(2.0 * (u(rng) - 0.5));
    }
  }
  const std::size_t n = g.id.size();
  g.fx.assign(n, 0);
  g.fy.assign(n, 0);
  g.torque.assign(n, 0);
  return g;
}

struct PsmResult {
  double mlups;
  std::size_t grains, psm_cells;
};

PsmResult time_psm(const Args& a) {
  Solver s(lattice(a, bdl::lbm::Collision::bgk));
  Grains g = make_grains(a, s);
  const double dt = s.units().dt_s;
  auto step = [&] {
    s.step({g.id, g.shape, g.x, g.y, g.angle, g.vx, g.vy, g.omega}, {g.fx, g.fy, g.torque});
    for (std::size_t k = 0; k < g.id.size(); ++k) {
      g.x[k] += g.vx[k] * dt;
      g.y[k] += g.vy[k] * dt;
      g.angle[k] += g.omega[k] * dt;
    }
  };
  for (int k = 0; k < 10; ++k) step();
  const auto t0 = Clock::now();
  for (int k = 0; k < a.steps; ++k) step();
  const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
  return {static_cast<double>(a.nx) * a.nx * a.steps / sec / 1e6, g.id.size(), s.psm_cell_count()};
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const double bgk = a.fluid ? time_fluid_only(a, bdl::lbm::Collision::bgk) : 0.0;
  const double trt = a.fluid ? time_fluid_only(a, bdl::lbm::Collision::trt) : 0.0;
  const PsmResult psm = a.psm ? time_psm(a) : PsmResult{0.0, 0, 0};
  std::printf(
      "{\"bench\":\"lbm\",\"nx\":%d,\"ny\":%d,\"steps\":%d,\"threads\":%d,\"precision\":\"fp64\","
      "\"mlups_bgk\":%.2f,\"mlups_trt\":%.2f,\"mlups_psm\":%.2f,\"grains\":%zu,\"psm_cells\":%zu,"
      "\"psm_cell_fraction\":%.4f,\"psm_over_bgk\":%.3f}\n",
      a.nx, a.nx, a.steps, a.threads, bgk, trt, psm.mlups, psm.grains, psm.psm_cells,
      static_cast<double>(psm.psm_cells) / (static_cast<double>(a.nx) * a.nx), bgk > 0 ? psm.mlups / bgk : 0.0);
  return 0;
}
