// triad_bench: STREAM-like triad a[i] = b[i] + s * c[i] to measure the memory
// bandwidth that the LBM kernels are bound by.
//
//   triad_bench [--threads N] [--mib M] [--reps R]
//
// --mib is the size of each of the three arrays (default: large enough that the
// three together are at least four times the last-level cache, and no less than
// 256 MiB each). Prints one JSON object on stdout. The figure counts 24 bytes per
// element (read b, read c, write a), as STREAM does: the write-allocate read of
// `a` that a plain store causes is NOT counted, so the real traffic is up to 4/3
// of the figure. The best of R repetitions is reported.
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

namespace {

struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};
using Array = std::unique_ptr<double[], FreeDeleter>;

Array allocate(std::size_t n) {
  void* p = std::aligned_alloc(64, ((n * sizeof(double) + 63) / 64) * 64);
  if (p == nullptr) {
    std::fprintf(stderr, "triad_bench: cannot allocate %zu doubles\n", n);
    std::exit(1);
  }
  return Array(static_cast<double*>(p));
}

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr, "triad_bench: %s\nusage: triad_bench [--threads N] [--mib M] [--reps R]\n",
               msg);
  std::exit(2);
}

long parse_positive(const char* opt, const char* value) {
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (end == value || *end != '\0' || v <= 0) usage((std::string(opt) + " needs a positive integer").c_str());
  return v;
}

std::size_t last_level_cache_bytes() {
  long l3 = -1;
#ifdef _SC_LEVEL3_CACHE_SIZE
  l3 = sysconf(_SC_LEVEL3_CACHE_SIZE);
#endif
  return l3 > 0 ? static_cast<std::size_t>(l3) : std::size_t{64} << 20;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 1;
  long mib = 0;
  int reps = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") usage("help");
    if (i + 1 >= argc) usage(("missing value after " + a).c_str());
    if (a == "--threads") threads = static_cast<int>(parse_positive("--threads", argv[++i]));
    else if (a == "--mib") mib = parse_positive("--mib", argv[++i]);
    else if (a == "--reps") reps = static_cast<int>(parse_positive("--reps", argv[++i]));
    else usage(("unknown option " + a).c_str());
  }

  const std::size_t llc = last_level_cache_bytes();
  std::size_t bytes_per_array = mib > 0 ? static_cast<std::size_t>(mib) << 20
                                        : std::max<std::size_t>(std::size_t{256} << 20, (4 * llc) / 3);
  const std::size_t n = bytes_per_array / sizeof(double);
  bytes_per_array = n * sizeof(double);

  omp_set_dynamic(0);
  omp_set_num_threads(threads);

  Array a = allocate(n), b = allocate(n), c = allocate(n);
  double* __restrict pa = a.get();
  double* __restrict pb = b.get();
  double* __restrict pc = c.get();
  const double s = 3.0;

  // First touch with the same static schedule as the timed loop, so pages sit
  // with the thread that uses them.
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    pa[i] = 0.0;
    pb[i] = 1.0;
    pc[i] = 2.0;
  }

  double best = std::numeric_limits<double>::infinity();
  double total = 0.0;
  for (int r = 0; r < reps + 1; ++r) {  // the first pass is a warm-up
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for simd schedule(static)
    for (std::size_t i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
    const auto t1 = std::chrono::steady_clock::now();
    const double sec = std::chrono::duration<double>(t1 - t0).count();
    if (r > 0) {
      best = std::min(best, sec);
      total += sec;
    }
  }

  // Check the result so the loop cannot be optimised away.
  double sum = 0.0;
  for (std::size_t i = 0; i < n; i += 4096) sum += pa[i];
  const double expect = static_cast<double>((n + 4095) / 4096) * (1.0 + s * 2.0);
  if (std::abs(sum - expect) > 1e-6 * expect) {
    std::fprintf(stderr, "triad_bench: wrong result %.17g (expected %.17g)\n", sum, expect);
    return 1;
  }

  const double bytes = 24.0 * static_cast<double>(n);
  std::printf(
      "{\"bench\":\"triad\",\"threads\":%d,\"elements\":%zu,\"array_mib\":%.1f,"
      "\"last_level_cache_mib\":%.1f,\"bytes_per_element\":24,\"write_allocate_counted\":false,"
      "\"reps\":%d,\"best_seconds\":%.6f,\"mean_seconds\":%.6f,\"triad_gb_s\":%.2f,"
      "\"mean_gb_s\":%.2f}\n",
      threads, n, static_cast<double>(bytes_per_array) / (1 << 20),
      static_cast<double>(llc) / (1 << 20), reps, best, total / reps, bytes / best * 1e-9,
      bytes / (total / reps) * 1e-9);
  return 0;
}
