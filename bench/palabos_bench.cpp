// palabos_bench: the LBM peer benchmark. Runs a periodic nx x ny D2Q9 BGK lattice
// in double precision with Palabos 1.5 (Debian's libplb) and reports million
// lattice-node updates per second (MLUPS) of collideAndStream().
//
//   palabos_bench [--nx N] [--ny N] [--steps N] [--warmup N] [--tau T] [--threads 1]
//
// Palabos 1.5 has no thread parallelism: only --threads 1 is accepted. (This
// library is built with MPI, so several processes under an MPI launcher also
// work; the figure then covers all ranks and "ranks" says how many.)
//
// Standard output carries exactly one JSON object. Everything else that writes
// to standard output (Palabos's pcout, the MPI library) is sent to standard
// error instead.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "palabos2D.h"
#include "palabos2D.hh"

namespace {

using T = double;
#define BDL_DESCRIPTOR plb::descriptors::D2Q9Descriptor

// Equilibrium at rest density with a small sinusoidal shear wave u_x(y), so the
// collision has real work to do and the result can be checked (the wave decays).
struct ShearWave {
  plb::plint ny;
  T amplitude;
  void operator()(plb::plint /*iX*/, plb::plint iY, T& rho, plb::Array<T, 2>& u) const {
    rho = 1.0;
    u[0] = amplitude * std::sin(2.0 * M_PI * static_cast<T>(iY) / static_cast<T>(ny));
    u[1] = 0.0;
  }
};

[[noreturn]] void fail(int out_fd, const std::string& msg) {
  (void)out_fd;
  std::fflush(stdout);
  std::fprintf(stderr, "palabos_bench: %s\n", msg.c_str());
  std::fprintf(stderr,
               "usage: palabos_bench [--nx N] [--ny N] [--steps N] [--warmup N] [--tau T] "
               "[--threads 1]\n");
  std::exit(2);
}

long parse_long(int fd, const std::string& opt, const char* value, long min) {
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (end == value || *end != '\0' || v < min)
    fail(fd, opt + " needs an integer >= " + std::to_string(min));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  // Keep the real standard output for the JSON line; route fd 1 to stderr.
  std::fflush(stdout);
  const int json_fd = dup(STDOUT_FILENO);
  if (json_fd < 0 || dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
    std::perror("palabos_bench: dup");
    return 1;
  }

  long nx = 650, ny = -1, steps = 500, warmup = 20, threads = 1;
  T tau = 0.521;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") fail(json_fd, "help");
    if (i + 1 >= argc) fail(json_fd, "missing value after " + a);
    const char* v = argv[++i];
    if (a == "--nx") nx = parse_long(json_fd, a, v, 2);
    else if (a == "--ny") ny = parse_long(json_fd, a, v, 2);
    else if (a == "--steps") steps = parse_long(json_fd, a, v, 1);
    else if (a == "--warmup") warmup = parse_long(json_fd, a, v, 0);
    else if (a == "--threads") threads = parse_long(json_fd, a, v, 1);
    else if (a == "--tau") {
      char* end = nullptr;
      tau = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(tau > 0.5)) fail(json_fd, "--tau needs a number > 0.5");
    } else {
      fail(json_fd, "unknown option " + a);
    }
  }
  if (threads != 1)
    fail(json_fd, "Palabos 1.5 runs one thread per process; only --threads 1 is supported");
  if (ny < 0) ny = nx;

  // plbInit sees only the program name: our options are not Palabos's.
  int plb_argc = 1;
  char** plb_argv = argv;
  plb::plbInit(&plb_argc, &plb_argv);
  const int rank = plb::global::mpi().getRank();
  const int ranks = plb::global::mpi().getSize();

  const T omega = 1.0 / tau;
  plb::MultiBlockLattice2D<T, BDL_DESCRIPTOR> lattice(
      nx, ny, new plb::BGKdynamics<T, BDL_DESCRIPTOR>(omega));
  lattice.periodicity().toggleAll(true);
  plb::initializeAtEquilibrium(lattice, lattice.getBoundingBox(), ShearWave{ny, 0.01});
  lattice.initialize();

  for (long s = 0; s < warmup; ++s) lattice.collideAndStream();

  plb::global::mpi().barrier();
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; ++s) lattice.collideAndStream();
  plb::global::mpi().barrier();
  const auto t1 = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(t1 - t0).count();

  // Sanity check: the shear wave's kinetic energy decays but stays finite.
  const T energy = plb::computeAverageEnergy(lattice);
  if (!std::isfinite(energy) || energy <= 0) {
    if (rank == 0) std::fprintf(stderr, "palabos_bench: lattice diverged (energy %g)\n", energy);
    return 1;
  }

  const double mlups =
      static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(steps) / seconds * 1e-6;
  std::cout.flush();
  std::fflush(stdout);
  if (rank == 0) {
    std::fprintf(stderr, "palabos_bench: mean energy after %ld steps: %.6e\n", warmup + steps,
                 energy);
    char buf[512];
    const int len = std::snprintf(
        buf, sizeof buf,
        "{\"peer\":\"palabos\",\"version\":\"1.5\",\"nx\":%ld,\"ny\":%ld,\"steps\":%ld,"
        "\"threads\":1,\"ranks\":%d,\"tau\":%.6g,\"mlups\":%.2f,\"seconds\":%.6f}\n",
        nx, ny, steps, ranks, tau, mlups, seconds);
    if (len <= 0 || write(json_fd, buf, static_cast<size_t>(len)) != len) {
      std::perror("palabos_bench: write");
      return 1;
    }
  }
  close(json_fd);
  return 0;
}
