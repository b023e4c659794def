// dem_bench: particle-steps per second of the native DEM on the study's
// specimen, with LIGGGHTS stepping a sphere monolayer of the same size and
// stiffness as the peer, in the same run.
//
//   dem_bench [--grains 2000] [--threads 1] [--cycles 20000] [--no-peer] [--peer-only]
//
// Native: the bonded ring of the study (octagons of 2.14-3.56 mm, Table 2
// material, compacted frictionless at 12.5 kPa on the boundary grains to a
// planar void ratio of 0.20, bonded at 500 N, the 20 mm cavity drilled) is
// prepared once (not timed), then loaded at 50 kPa and stepped. The timed loop
// is what a run does: every 500 cycles the boundary grains are found again and
// reloaded (as the native backend does), the rest is World::step.
//
// Peer: LIGGGHTS 3.8 (Debian's libliggghts), a square lattice of about
// `grains` spheres of the octagons' mean size in a periodic 2D box,
// `hooke/stiffness` with the same k_n = k_t and friction, the same time step
// rule (0.2 sqrt(m_min / k)), one MPI rank. The lattice spacing is a little
// under a diameter, so every sphere has its four contacts for the whole run,
// each carrying about the force of the ring stress on one grain (sigma * d * depth).
// It runs twice, just before and just after the native loop (the JSON gives
// both runs and their mean).
//
// particle_steps_per_s = grains present * timed cycles / wall time of the
// timed loop. Prints one JSON object (one line) on standard output.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "bdl/dem/specimen.hpp"
#include "bdl/dem/world.hpp"

#ifdef BDL_DEM_BENCH_LIGGGHTS
#include <mpi.h>

#include "atom.h"
#include "domain.h"
#include "input.h"
#include "lammps.h"
#include "timer.h"
#endif

namespace dem = bdl::dem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU time of the process (all threads), s. Next to the wall time it shows
// whether the process had its cores: on one thread cpu_s well below wall_s
// means it was descheduled for other work on the machine.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// 1-minute load average, so that a report says how busy the shared machine was.
double load_average() {
  std::ifstream f("/proc/loadavg");
  double l = -1;
  f >> l;
  return l;
}

// ---- native -------------------------------------------------------------------

struct NativeParams {
  std::size_t grains = 2000;     // placed; the cavity takes a few
  int threads = 1;
  std::uint64_t cycles = 20000;  // timed
  std::uint64_t warmup = 500;    // under the test load, before the clock starts
  std::uint64_t seed = 42;
  double compaction_stress = 12.5e3;  // Pa
  double target_void_ratio = 0.20;
  double bond_strength = 500;         // N, tensile = shear
  dem::BondModel bond_model = dem::BondModel::contact;
  double cavity_diameter = 0.020;     // m
  double ring_stress = 50e3;          // Pa, the test load
  std::uint64_t reload_every = 500;   // cycles between boundary re-detections (the backend's)
  double time_step_safety = 0.2;
  // Number the grains in the order they were placed (largest first,
  // anywhere in the disc), as every specimen was numbered before
  // 2026-12-13, instead of along space (dem::add_grains). The same
  // trajectory to the bit (the rank keys are the placement order either
  // way), so the two differ only in where each grain's data lies in memory.
  bool placement_order = false;
};

// Table 2 of the study.
dem::WorldParams table2(int threads) {
  dem::WorldParams p;
  p.depth = 1.0;
  p.material = {3000, 2e8, 2e8, 0.6, 0.1};
  p.threads = threads;
  return p;
}

// The prepared specimen: compacted, bonded and drilled (its boundary still
// loaded at the compaction stress).
struct NativeSpecimen {
  dem::World world;
  dem::RingBoundary ring;
  double dt = 0;  // s
  nlohmann::ordered_json report;
  std::vector<std::uint32_t> placed;  // ids in placement order (the drilled ones among them)
};

NativeSpecimen prepare_native(const NativeParams& np) {
  const auto t_prep = Clock::now();
  dem::World w(table2(np.threads));
  dem::PlacementParams pp;
  pp.count = np.grains;
  pp.seed = np.seed;
  dem::Placement placement = dem::place_in_disc(pp, {0, 0});
  std::vector<std::uint32_t> placed;
  if (np.placement_order) {
    for (const auto& g : placement.grains) placed.push_back(w.add_grain(g.shape, g.pose));
  } else {
    placed = dem::add_grains(w, placement);
  }
  const double mean_diameter = 0.5 * (pp.sizes.diameter_min + pp.sizes.diameter_max);
  dem::RingBoundary ring({0, 0}, mean_diameter);
  dem::CompactionParams cp;
  cp.stress = np.compaction_stress;
  cp.friction = 0.0;
  cp.target_void_ratio = np.target_void_ratio;
  cp.tolerance = 0.02;
  cp.time_step_safety = np.time_step_safety;
  cp.check_every = np.reload_every;
  const dem::CompactionResult r = dem::compact_ring(w, ring, cp);
  const std::size_t bonds = w.bond_all_contacts({np.bond_strength, np.bond_strength, np.bond_model});
  // The time step of the whole assembly, as the backend's (it is fixed at configure).
  const double dt = w.stable_time_step(np.time_step_safety);
  const std::size_t drilled = dem::remove_inside(w, {0, 0}, 0.5 * np.cavity_diameter).size();
  const std::size_t bonds_drilled = w.bonds_intact();  // the drilled grains' bonds went with them
  const double prepare_wall = seconds_since(t_prep);
  std::cerr << "dem_bench: native: prepared " << w.size() << " grains in " << prepare_wall << " s (void ratio "
            << r.void_ratio << ", " << bonds << " bonds, " << drilled << " drilled)\n";
  nlohmann::ordered_json j;
  j["wall_s"] = prepare_wall;
  j["placed"] = np.grains;
  j["compaction_cycles"] = r.cycles;
  j["void_ratio"] = r.void_ratio;
  j["settled"] = r.settled;
  j["radius_m"] = r.radius;
  j["bonds"] = bonds;
  j["bond_model"] = dem::to_string(np.bond_model);
  j["placement_order"] = np.placement_order;
  j["drilled"] = drilled;
  j["bonds_after_drilling"] = bonds_drilled;
  return {std::move(w), ring, dt, std::move(j), std::move(placed)};
}

// Finds the boundary grains again and loads them, as the native backend does
// every `reload_every` cycles; returns the cycle it did so at.
std::uint64_t reload_ring(NativeSpecimen& s, const NativeParams& np) {
  s.ring.detect(s.world);
  s.ring.apply(s.world, np.ring_stress);
  return s.world.cycle();
}

nlohmann::ordered_json run_native(NativeSpecimen& s, const NativeParams& np) {
  dem::World& w = s.world;
  std::uint64_t loaded_at = 0;
  auto reload = [&] { loaded_at = reload_ring(s, np); };
  // Contacts per grain, sampled at every reload of the timed loop: all contact
  // records (touching pairs and intact bonds, also those whose grains have a
  // gap) and the touching ones alone.
  double sum_all = 0, sum_touching = 0;
  std::uint64_t samples = 0;
  auto sample = [&] {
    std::size_t touching = 0;
    for (const dem::Contact& c : w.contacts())
      if (c.overlap > 0) ++touching;
    const double n = static_cast<double>(w.size());
    sum_all += 2.0 * static_cast<double>(w.contacts().size()) / n;
    sum_touching += 2.0 * static_cast<double>(touching) / n;
    ++samples;
  };

  reload();
  for (std::uint64_t k = 0; k < np.warmup; ++k) {
    if (w.cycle() - loaded_at >= np.reload_every) reload();
    w.step(s.dt);
  }
  const std::size_t bonds_before = w.bonds_intact();
  const std::uint64_t builds_before = w.neighbour_list_builds();
  const double cpu0 = cpu_seconds();
  const auto t0 = Clock::now();
  for (std::uint64_t k = 0; k < np.cycles; ++k) {
    if (w.cycle() - loaded_at >= np.reload_every) {
      sample();  // of the last step: a pass over the contact list every 500 cycles
      reload();
    }
    w.step(s.dt);
  }
  const double wall = seconds_since(t0);
  const double cpu = cpu_seconds() - cpu0;
  sample();

  const double steps = static_cast<double>(w.size()) * static_cast<double>(np.cycles);
  // Checksums of the final state, to compare two builds: equal bit for bit
  // (as printed with 17 digits) when the stepping is the same.
  // Summed in placement order, so that the numbering does not show.
  double sum_xy = 0, sum_angle = 0;
  for (const std::uint32_t gid : s.placed) {
    if (!w.contains(gid)) continue;
    const std::size_t i = w.index_of(gid);
    sum_xy += w.x()[i] + w.y()[i];
    sum_angle += w.angle()[i];
  }
  char sums[96];
  std::snprintf(sums, sizeof sums, "%.17g %.17g", sum_xy, sum_angle);
  nlohmann::ordered_json j;
  j["particle_steps_per_s"] = steps / wall;
  j["grains"] = w.size();
  j["threads"] = np.threads;
  j["cycles"] = np.cycles;
  j["warmup_cycles"] = np.warmup;
  j["wall_s"] = wall;
  j["cpu_s"] = cpu;
  j["contacts_per_grain"] = sum_all / static_cast<double>(samples);
  j["touching_contacts_per_grain"] = sum_touching / static_cast<double>(samples);
  j["time_step_s"] = s.dt;
  j["ring_stress_pa"] = np.ring_stress;
  j["reload_every"] = np.reload_every;
  j["neighbour_list_builds"] = w.neighbour_list_builds() - builds_before;
  j["bonds_intact_start"] = bonds_before;
  j["bonds_intact_end"] = w.bonds_intact();
  j["checksum_sum_x_plus_y_m"] = sum_xy;
  j["checksum_sum_angle_rad"] = sum_angle;
  j["checksum"] = sums;
  j["prepare_wall_s"] = s.report["wall_s"];
  j["prepare"] = s.report;
  std::cerr << "dem_bench: native: " << np.cycles << " cycles in " << wall << " s (cpu " << cpu << " s), "
            << j["particle_steps_per_s"].get<double>() / 1e6 << " M particle-steps/s, "
            << j["contacts_per_grain"].get<double>() << " contacts per grain, checksum " << sums << "\n";
  return j;
}

// One and `threads` threads in turn on the same trajectory (the stepping is
// the same to the bit for any count), `rounds` times, each segment
// `cycles / (2 rounds)` long: on a machine whose speed drifts from minute to
// minute, each round's ratio compares neighbours in time. The median round is
// the figure.
nlohmann::ordered_json run_scaling(NativeSpecimen& s, const NativeParams& np, int rounds) {
  dem::World& w = s.world;
  const std::uint64_t segment = std::max<std::uint64_t>(1, np.cycles / (2 * static_cast<std::uint64_t>(rounds)));
  std::uint64_t loaded_at = reload_ring(s, np);
  const auto rate_with = [&](int threads) {
    w.set_threads(threads);
    const auto t0 = Clock::now();
    for (std::uint64_t k = 0; k < segment; ++k) {
      if (w.cycle() - loaded_at >= np.reload_every) loaded_at = reload_ring(s, np);
      w.step(s.dt);
    }
    return static_cast<double>(w.size()) * static_cast<double>(segment) / seconds_since(t0);
  };
  nlohmann::ordered_json one = nlohmann::json::array(), many = nlohmann::json::array();
  std::vector<double> ratios;
  for (int r = 0; r < rounds; ++r) {
    const double a = rate_with(1), b = rate_with(np.threads);
    one.push_back(a);
    many.push_back(b);
    ratios.push_back(b / a);
  }
  w.set_threads(np.threads);
  std::vector<double> sorted = ratios;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  const double median = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  nlohmann::ordered_json j;
  j["threads"] = np.threads;
  j["rounds"] = rounds;
  j["cycles_per_segment"] = segment;
  j["particle_steps_per_s_1_thread"] = one;
  j["particle_steps_per_s_threads"] = many;
  j["ratio_per_round"] = ratios;
  j["ratio_median"] = median;
  std::cerr << "dem_bench: native: " << np.threads << " threads against 1, " << rounds << " rounds of " << segment
            << " cycles each: median ratio " << median << "\n";
  return j;
}

// ---- peer ---------------------------------------------------------------------

struct PeerParams {
  std::size_t spheres = 2000;   // about: the nearest square
  std::uint64_t cycles = 20000; // timed
  std::uint64_t warmup = 500;
  double diameter = 2.85e-3;    // m, the octagons' mean circumscribed diameter
  double density = 3000;        // kg/m^3
  double stiffness = 2e8;       // N/m, k_n = k_t
  double friction = 0.6;
  double contact_force = 50e3 * 2.85e-3;  // N, the ring stress on one grain's width (1 m deep)
  double time_step_safety = 0.2;
};

#ifdef BDL_DEM_BENCH_LIGGGHTS

// One LIGGGHTS instance, set up and warmed up once, measured as often as asked
// (a second instance in the same process would register its styles again).
class LiggghtsPeer {
 public:
  explicit LiggghtsPeer(const PeerParams& p) : p_(p) {
    const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(p.spheres)))));
    // Overlap of the pre-compression: each of the four contacts carries contact_force.
    overlap_ = p.contact_force / p.stiffness;
    const double spacing = p.diameter - overlap_;
    const double length = side * spacing;
    // In dimension 2 LIGGGHTS gives a sphere the disc's mass per metre, pi r^2 rho.
    const double mass = std::numbers::pi * 0.25 * p.diameter * p.diameter * p.density;
    dt_ = p.time_step_safety * std::sqrt(mass / p.stiffness);

    char a0[] = "dem_bench", a1[] = "-screen", a2[] = "none", a3[] = "-log", a4[] = "none";
    char* args[] = {a0, a1, a2, a3, a4};
    lmp_ = std::make_unique<LAMMPS_NS::LAMMPS>(5, args, MPI_COMM_WORLD);
    auto num = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      return std::string(buf);
    };
    cmd("units si");
    cmd("atom_style granular");
    cmd("atom_modify map array");
    cmd("dimension 2");
    cmd("boundary p p p");
    cmd("newton off");
    cmd("communicate single vel yes");
    cmd("region box block 0 " + num(length) + " 0 " + num(length) + " " + num(-0.5 * spacing) + " " +
        num(0.5 * spacing) + " units box");  // one lattice plane in z (z = 0)
    cmd("create_box 1 box");
    // A skin of a tenth of a diameter, as the native DEM's default.
    cmd("neighbor " + num(0.1 * p.diameter) + " bin");
    cmd("neigh_modify delay 0");
    cmd("fix m1 all property/global youngsModulus peratomtype 5e6");
    cmd("fix m2 all property/global poissonsRatio peratomtype 0.3");
    cmd("fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5");
    cmd("fix m4 all property/global coefficientFriction peratomtypepair 1 " + num(p.friction));
    cmd("fix m5 all property/global kn peratomtypepair 1 " + num(p.stiffness));
    cmd("fix m6 all property/global kt peratomtypepair 1 " + num(p.stiffness));
    // No viscous damping: the lattice is in equilibrium and stays there.
    cmd("fix m7 all property/global gamman peratomtypepair 1 0");
    cmd("fix m8 all property/global gammat peratomtypepair 1 0");
    cmd("pair_style gran model hooke/stiffness tangential history");
    cmd("pair_coeff * *");
    cmd("timestep " + num(dt_));
    cmd("lattice sq " + num(spacing) + " origin 0.5 0.5 0");
    cmd("create_atoms 1 box");
    cmd("set group all diameter " + num(p.diameter) + " density " + num(p.density));
    cmd("fix integr all nve/sphere");
    cmd("fix 2d all enforce2d");
    cmd("run " + std::to_string(p.warmup));
  }

  nlohmann::ordered_json measure() {
    const double cpu0 = cpu_seconds();
    const auto t0 = Clock::now();
    cmd("run " + std::to_string(p_.cycles) + " pre no post no");
    const double wall = seconds_since(t0);
    const double cpu = cpu_seconds() - cpu0;
    const double* tm = lmp_->timer->array;  // of the last run
    const double n = static_cast<double>(lmp_->atom->natoms);
    nlohmann::ordered_json j;
    j["particle_steps_per_s"] = n * static_cast<double>(p_.cycles) / wall;
    j["wall_s"] = wall;
    j["cpu_s"] = cpu;
    j["contacts_per_sphere"] = contacts_per_sphere();
    j["pair_time_share"] = tm[TIME_LOOP] > 0 ? tm[TIME_PAIR] / tm[TIME_LOOP] : 0.0;
    std::cerr << "dem_bench: liggghts: " << p_.cycles << " cycles in " << wall << " s (cpu " << cpu << " s), "
              << j["particle_steps_per_s"].get<double>() / 1e6 << " M particle-steps/s, "
              << j["contacts_per_sphere"].get<double>() << " contacts per sphere\n";
    return j;
  }

  nlohmann::ordered_json describe() const {
    nlohmann::ordered_json j;
    j["spheres"] = lmp_->atom->natoms;
    j["threads"] = 1;
    j["cycles"] = p_.cycles;
    j["warmup_cycles"] = p_.warmup;
    j["diameter_m"] = p_.diameter;
    j["overlap_m"] = overlap_;
    j["time_step_s"] = dt_;
    j["model"] = "gran hooke/stiffness tangential history, periodic square lattice, dimension 2";
    return j;
  }

 private:
  void cmd(const std::string& line) { lmp_->input->one(line.c_str()); }

  // Touching pairs from the positions (periodic in x and y), per sphere.
  double contacts_per_sphere() const {
    const LAMMPS_NS::Atom& a = *lmp_->atom;
    const double lx = lmp_->domain->prd[0], ly = lmp_->domain->prd[1];
    const int n = a.nlocal;
    std::size_t pairs = 0;
    for (int i = 0; i < n; ++i) {
      for (int k = i + 1; k < n; ++k) {
        double dx = a.x[k][0] - a.x[i][0], dy = a.x[k][1] - a.x[i][1];
        dx -= lx * std::round(dx / lx);
        dy -= ly * std::round(dy / ly);
        const double reach = a.radius[i] + a.radius[k];
        if (dx * dx + dy * dy < reach * reach) ++pairs;
      }
    }
    return n > 0 ? 2.0 * static_cast<double>(pairs) / n : 0.0;
  }

  PeerParams p_;
  double overlap_ = 0, dt_ = 0;
  std::unique_ptr<LAMMPS_NS::LAMMPS> lmp_;
};
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"native DEM particle-steps per second on the study's ring, LIGGGHTS as the peer"};
  NativeParams np;
  PeerParams pp;
  bool no_peer = false, peer_only = false;
  int scaling_rounds = 0;
  app.add_option("--grains", np.grains, "grains placed (the peer gets about as many spheres)");
  app.add_option("--threads", np.threads, "native DEM threads (the peer runs one)")->check(CLI::PositiveNumber);
  app.add_option("--cycles", np.cycles, "timed cycles (both)")->check(CLI::PositiveNumber);
  app.add_option("--seed", np.seed, "placement seed");
  app.add_option("--bond-model", np.bond_model, "native bonds: contact (DESIGN.md 7) or beam")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, dem::BondModel>{{"contact", dem::BondModel::contact}, {"beam", dem::BondModel::beam}}));
  app.add_flag("--no-peer", no_peer, "skip LIGGGHTS");
  app.add_flag("--peer-only", peer_only, "skip the native DEM (and its preparation)");
  app.add_flag("--placement-order", np.placement_order,
               "number the grains in placement order instead of along space (the same trajectory; memory "
               "locality)");
  app.add_option("--scaling", scaling_rounds,
                 "after the timed loop, time 1 and --threads threads in turn on the same run, this many rounds "
                 "of --cycles / (2 rounds) cycles each")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (scaling_rounds > 0 && np.threads < 2) {
    std::cerr << "dem_bench: --scaling compares --threads with one thread: give --threads 2 or more\n";
    return 2;
  }
  pp.spheres = np.grains;
  pp.cycles = np.cycles;

  nlohmann::ordered_json out;
  out["bench"] = "dem";
  out["grains"] = np.grains;
  out["threads"] = np.threads;
  out["cycles"] = np.cycles;
  out["load_average_before"] = load_average();
  try {
#ifdef BDL_DEM_BENCH_LIGGGHTS
    if (!no_peer) MPI_Init(&argc, &argv);
#endif
    // The peer runs twice, just before and just after the native loop, and
    // its figure is the mean of the two: on a shared machine a change of load
    // during the run then weighs on both sides alike.
    nlohmann::ordered_json runs = nlohmann::json::array();
    {
#ifdef BDL_DEM_BENCH_LIGGGHTS
      std::unique_ptr<LiggghtsPeer> peer;
      auto run_peer = [&] {
        if (no_peer) return;
        if (!peer) peer = std::make_unique<LiggghtsPeer>(pp);
        runs.push_back(peer->measure());
      };
#else
      auto run_peer = [] {};
#endif
      if (peer_only) {
        run_peer();
      } else {
        NativeSpecimen specimen = prepare_native(np);
        run_peer();
        out["native"] = run_native(specimen, np);
        run_peer();
        if (scaling_rounds > 0) out["native_scaling"] = run_scaling(specimen, np, scaling_rounds);
      }
#ifdef BDL_DEM_BENCH_LIGGGHTS
      if (peer) out["liggghts"] = peer->describe();
#endif
    }
    if (no_peer) {
      out["liggghts"] = {{"skipped", "--no-peer"}};
    } else if (runs.empty()) {
      out["liggghts"] = {{"skipped", "built without LIGGGHTS (libliggghts-dev not found)"}};
    } else {
      double rate = 0, pair = 0, contacts = 0;
      const double k = static_cast<double>(runs.size());
      for (const auto& r : runs) {
        rate += r["particle_steps_per_s"].get<double>() / k;
        pair += r["pair_time_share"].get<double>() / k;
        contacts += r["contacts_per_sphere"].get<double>() / k;
      }
      out["liggghts"]["particle_steps_per_s"] = rate;
      out["liggghts"]["contacts_per_sphere"] = contacts;
      out["liggghts"]["pair_time_share"] = pair;
      out["liggghts"]["runs"] = runs;
    }
#ifdef BDL_DEM_BENCH_LIGGGHTS
    if (!no_peer) MPI_Finalize();
#endif
  } catch (const std::exception& e) {
    std::cerr << "dem_bench: " << e.what() << "\n";
    return 1;
  }
  out["load_average_after"] = load_average();
  if (out.contains("native") && out["liggghts"].contains("particle_steps_per_s"))
    out["ratio_native_to_liggghts"] =
        out["native"]["particle_steps_per_s"].get<double>() / out["liggghts"]["particle_steps_per_s"].get<double>();
  std::cout << out.dump() << "\n";  // one line: bench/run_all.sh reads the last JSON line
  return 0;
}
