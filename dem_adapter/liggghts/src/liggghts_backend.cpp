#include "bdl/dem_adapter/liggghts_backend.hpp"

#include <mpi.h>

// LIGGGHTS's headers (SYSTEM includes through bdl::liggghts).
#include "atom.h"
#include "compute.h"
#include "domain.h"
#include "fix_lb_coupling_onetoone.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>

#include <spdlog/spdlog.h>

#include "bdl/dem/specimen.hpp"
#include "bdl/dem_adapter/native_backend.hpp"

namespace bdl::dem_adapter {

namespace {

constexpr double kPi = std::numbers::pi;
// Cycles between re-detections of the ring's boundary grains, as native.
constexpr std::uint64_t kReloadEvery = 500;

// MPI is process-wide: initialised once, on first use, finalised at exit.
void ensure_mpi() {
  static const bool ready = [] {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      MPI_Init(nullptr, nullptr);
      std::atexit([] {
        int finalised = 0;
        MPI_Finalized(&finalised);
        if (!finalised) MPI_Finalize();
      });
    }
    return true;
  }();
  (void)ready;
}

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument("dem_adapter: " + what); }

std::string fmt_double(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Grains that touch another one (centre distance below the sum of radii),
// by a cell grid: the ring boundary prefers them over loose grains outside.
void touching_of(std::span<const double> x, std::span<const double> y, std::span<const double> r,
                 std::vector<char>& out) {
  const std::size_t n = x.size();
  out.assign(n, 0);
  if (n < 2) return;
  double rmax = 0, xlo = x[0], ylo = y[0], xhi = x[0], yhi = y[0];
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, r[i]);
    xlo = std::min(xlo, x[i]);
    xhi = std::max(xhi, x[i]);
    ylo = std::min(ylo, y[i]);
    yhi = std::max(yhi, y[i]);
  }
  const double cell = 2 * rmax;
  const auto nx = static_cast<std::size_t>((xhi - xlo) / cell) + 1;
  const auto ny = static_cast<std::size_t>((yhi - ylo) / cell) + 1;
  std::vector<std::vector<std::size_t>> grid(nx * ny);
  const auto cx = [&](double v) { return static_cast<std::size_t>((v - xlo) / cell); };
  const auto cy = [&](double v) { return static_cast<std::size_t>((v - ylo) / cell); };
  for (std::size_t i = 0; i < n; ++i) grid[cy(y[i]) * nx + cx(x[i])].push_back(i);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t ix = cx(x[i]), iy = cy(y[i]);
    for (std::size_t jy = iy > 0 ? iy - 1 : 0; jy <= std::min(ny - 1, iy + 1) && !out[i]; ++jy)
      for (std::size_t jx = ix > 0 ? ix - 1 : 0; jx <= std::min(nx - 1, ix + 1) && !out[i]; ++jx)
        for (std::size_t j : grid[jy * nx + jx])
          if (j != i && std::hypot(x[i] - x[j], y[i] - y[j]) < r[i] + r[j]) {
            out[i] = 1;
            break;
          }
  }
}

}  // namespace

struct LiggghtsBackend::Impl {
  std::optional<Config> config;
  NativeBackend preparer;  // places and compacts the discs
  double dt0 = 0;
  double mean_diameter = 0;

  LAMMPS_NS::LAMMPS* lmp = nullptr;
  FILE* log = nullptr;  // LIGGGHTS's log, muted while stepping
  LAMMPS_NS::FixLbCouplingOnetoone* fix = nullptr;
  LAMMPS_NS::Compute* stress_sum = nullptr;
  bool specimen = false;
  bool setup_due = true;  // the next run must set LIGGGHTS up again (atoms or time step changed)

  SpecimenKind kind = SpecimenKind::ring;
  bool fixed = false;  // layout grains that never move
  double cavity_radius = 0;
  std::optional<dem::RingBoundary> ring;

  // Live grains, ascending id; tag = LIGGGHTS's atom id. Per live grain the
  // disc's radius, mass and inertia, and the scale factors to LIGGGHTS's.
  std::vector<std::uint32_t> id;
  std::vector<int> tag;
  std::vector<double> radius, mass_disc, inertia_disc, force_scale, torque_scale, angle;
  std::vector<double> boundary_fx, boundary_fy, hydro_fx, hydro_fy, hydro_t;
  // Scratch for the ring boundary's view.
  mutable std::vector<double> sx, sy, half;
  mutable std::vector<char> touching;

  std::uint64_t cycle = 0, reloaded_at = 0;
  double time = 0, last_dt = 0;
  bool reload_due = true;
  std::optional<double> ring_stress;

  ~Impl() { close(); }

  void close() {
    if (lmp) {
      lmp->logfile = log;  // LIGGGHTS closes its own log
      delete lmp;
      lmp = nullptr;
      log = nullptr;
    }
    fix = nullptr;
    stress_sum = nullptr;
    specimen = false;
  }

  const Config& need_config() const {
    if (!config) throw BadState("dem_adapter: not configured yet (send DemConfig first)");
    return *config;
  }
  void need_specimen() const {
    if (!specimen) throw BadState("dem_adapter: no specimen yet (send DemPrepare first)");
  }

  // Output on: the script, set-up and status runs go to the log and to
  // stdout (the adapter's log, whose last line an orchestrator quotes if
  // LIGGGHTS stops the process on an error). Off while stepping, where each
  // short run would otherwise write several lines.
  void loud(bool on) {
    lmp->screen = on ? stdout : nullptr;
    lmp->logfile = on ? log : nullptr;
  }
  void command(const std::string& c) { lmp->input->one(c.c_str()); }

  int local_index(std::size_t k) const {
    const int i = lmp->atom->map(tag[k]);
    if (i < 0) invalid("LIGGGHTS lost grain " + std::to_string(id[k]) + " (atom " + std::to_string(tag[k]) + ")");
    return i;
  }

  dem::RingGrains ring_view(bool with_touching) const {
    const std::size_t n = id.size();
    sx.resize(n);
    sy.resize(n);
    half.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const int i = local_index(k);
      sx[k] = lmp->atom->x[i][0];
      sy[k] = lmp->atom->x[i][1];
    }
    if (with_touching) {
      touching_of(sx, sy, radius, touching);
    } else {
      touching.clear();
    }
    return {id, sx, sy, radius, radius, touching};
  }

  void reload_ring(double stress) {
    const dem::RingGrains g = ring_view(true);
    boundary_fx.resize(id.size());
    boundary_fy.resize(id.size());
    ring->detect(g);
    ring->forces(g, stress, config->depth, boundary_fx, boundary_fy);
    reloaded_at = cycle;
    reload_due = false;
  }

  // Writes every grain's external load into the coupling fix.
  void write_loads() {
    const Config& c = *config;
    const double reduced = c.fluid_density > 0 ? 1.0 - c.fluid_density / c.density : 1.0;
    double** f = fix->get_force_ptr();
    double** t = fix->get_torque_ptr();
    const double* m = lmp->atom->rmass;
    for (std::size_t k = 0; k < id.size(); ++k) {
      const int i = local_index(k);
      const double s = force_scale[k];
      f[i][0] = s * (boundary_fx[k] + hydro_fx[k]) + m[i] * reduced * c.gravity.x;
      f[i][1] = s * (boundary_fy[k] + hydro_fy[k]) + m[i] * reduced * c.gravity.y;
      f[i][2] = 0;
      t[i][0] = t[i][1] = 0;
      t[i][2] = torque_scale[k] * hydro_t[k];
    }
  }

  // Advances LIGGGHTS by `n` steps of `dt` (the loads already written).
  void step(std::uint64_t n, double dt) {
    const double before = static_cast<double>(lmp->atom->natoms);
    const bool setup = setup_due;
    loud(setup);
    command("run " + std::to_string(n) + (setup ? " pre yes post no" : " pre no post no"));
    loud(true);
    setup_due = false;
    if (static_cast<double>(lmp->atom->natoms) != before)
      invalid("LIGGGHTS lost " + std::to_string(static_cast<long long>(before - static_cast<double>(lmp->atom->natoms))) +
              " grain(s): a grain left the box of the script (bdl_xlo .. bdl_yhi)");
    cycle += n;
    time += static_cast<double>(n) * dt;
    for (std::size_t k = 0; k < id.size(); ++k) angle[k] += lmp->atom->omega[local_index(k)][2] * static_cast<double>(n) * dt;
  }

  void set_time_step(double dt) {
    if (dt == last_dt && !setup_due) return;
    command("timestep " + fmt_double(dt));
    last_dt = dt;
    setup_due = true;
  }

  // Runs the case's script, line by line ('&' continues a line).
  void run_script(const Config& c, const std::vector<std::pair<std::string, double>>& vars) {
    close();
    ensure_mpi();
    // LIGGGHTS ends the process when it cannot open its log; an adapter in
    // another container may not see the orchestrator's run folder, so the
    // path is tried first and dropped (with a warning) if it cannot be written.
    std::string log_path = c.log_path;
    if (!log_path.empty()) {
      if (FILE* probe = std::fopen(log_path.c_str(), "a")) {
        std::fclose(probe);
      } else {
        spdlog::warn("cannot write the LIGGGHTS log {}: LIGGGHTS runs without a log", log_path);
        log_path.clear();
      }
    }
    std::vector<std::string> args{"liggghts", "-screen", "none", "-log", log_path.empty() ? "none" : log_path};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    lmp = new LAMMPS_NS::LAMMPS(static_cast<int>(argv.size()), argv.data(), MPI_COMM_WORLD);
    log = lmp->logfile;
    loud(true);
    for (const auto& [name, value] : vars) command("variable " + name + " equal " + fmt_double(value));
    std::istringstream in(c.script);
    std::string line, pending;
    while (std::getline(in, line)) {
      const auto last = line.find_last_not_of(" \t\r");
      if (last != std::string::npos && line[last] == '&') {
        pending += line.substr(0, last) + " ";
        continue;
      }
      pending += line;
      command(pending);
      pending.clear();
    }
    if (!pending.empty()) command(pending);

    const std::string where = c.script_name.empty() ? "the LIGGGHTS script" : c.script_name;
    LAMMPS_NS::Atom* a = lmp->atom;
    if (!lmp->domain->box_exist) invalid(where + " creates no simulation box (create_box)");
    if (!a->radius_flag || !a->rmass_flag || !a->omega_flag || !a->torque_flag)
      invalid(where + " must use atom_style granular (spheres with radius, mass and angular velocity)");
    if (a->natoms != 0) invalid(where + " creates atoms; bdl creates the grains itself");
    for (int k = 0; k < lmp->modify->nfix; ++k)
      if (std::strcmp(lmp->modify->fix[k]->style, "couple/lb/onetoone") == 0)
        fix = dynamic_cast<LAMMPS_NS::FixLbCouplingOnetoone*>(lmp->modify->fix[k]);
    if (!fix) invalid(where + " defines no 'fix ID all couple/lb/onetoone' (bdl hands the fluid force to it)");
    if (lmp->atom->map_style == 0) command("atom_modify map array");
  }
};

LiggghtsBackend::LiggghtsBackend() : impl_(std::make_unique<Impl>()) {}
LiggghtsBackend::~LiggghtsBackend() = default;

Configured LiggghtsBackend::configure(const Config& config) {
  if (config.bond)
    invalid("the liggghts backend has no breakable bonds (LIGGGHTS-PUBLIC has none): leave dem.bond out, or use "
            "dem.backend native");
  if (config.particles.kind != ShapeKind::circle)
    invalid("the liggghts backend models spheres: set dem.particles.shape to {circle: true}");
  if (config.script.empty()) invalid("the liggghts backend needs a LIGGGHTS script (dem.liggghts.script)");
  if (config.threads > 1) invalid("the liggghts backend runs on one thread (set threads to 1)");
  Config native = config;
  native.script.clear();
  const Configured out = impl_->preparer.configure(native);
  impl_->close();
  impl_->config = config;
  impl_->dt0 = out.dt_dem0;
  impl_->mean_diameter = 0.5 * (config.particles.diameter_min + config.particles.diameter_max);
  return out;
}

Prepared LiggghtsBackend::prepare(const PrepareSpec& spec) {
  Impl& m = *impl_;
  const Config& c = m.need_config();
  if (spec.bond) invalid("the liggghts backend cannot bond a specimen (LIGGGHTS-PUBLIC has no breakable bond)");
  if (spec.drill_loose) invalid("drill_loose needs bonds, which the liggghts backend does not have");
  if (spec.kind == SpecimenKind::rectangle)
    invalid("the liggghts backend has no rectangle specimen (biaxial, ucs): use dem.backend native");
  const auto t0 = std::chrono::steady_clock::now();

  // The box: around the ring (its radius is not known before compaction, so
  // with room to spare) or the layout's container or grains.
  const double dmax = c.particles.diameter_max;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  if (spec.kind == SpecimenKind::ring) {
    const double h = 1.5 * spec.outer_radius + 4 * dmax;
    xlo = ylo = -h;
    xhi = yhi = h;
  } else {
    const Layout& l = spec.layout;
    if (l.has_container) {
      xlo = l.x_min, xhi = l.x_max, ylo = l.y_min, yhi = l.y_max;
    } else if (!l.x.empty()) {
      xlo = *std::min_element(l.x.begin(), l.x.end()), xhi = *std::max_element(l.x.begin(), l.x.end());
      ylo = *std::min_element(l.y.begin(), l.y.end()), yhi = *std::max_element(l.y.begin(), l.y.end());
    }
    const double margin = l.has_container ? 0.0 : 4 * dmax;
    xlo -= margin, xhi += margin, ylo -= margin, yhi += margin;
  }

  const Prepared out_native = m.preparer.prepare(spec);
  State st;
  m.preparer.state(st);
  std::vector<GrainShape> shapes;
  m.preparer.shapes(shapes);

  // Damping ratio local_damping / pi: the viscous dashpot losing, per cycle,
  // the share of energy that local damping does (4 alpha against 4 pi xi).
  const double r_mean = 0.25 * (c.particles.diameter_min + c.particles.diameter_max);
  const double m_mean = kPi * r_mean * r_mean * c.density * c.depth;
  const double xi = c.local_damping / kPi;
  const double gamman = 2 * xi * std::sqrt(c.normal_stiffness / (0.5 * m_mean));
  m.run_script(c, {{"bdl_xlo", xlo},
                   {"bdl_xhi", xhi},
                   {"bdl_ylo", ylo},
                   {"bdl_yhi", yhi},
                   {"bdl_dmax", dmax},
                   {"bdl_density", c.density * c.depth},
                   {"bdl_kn", c.normal_stiffness},
                   {"bdl_kt", c.shear_stiffness},
                   {"bdl_friction", c.friction},
                   {"bdl_gamman", gamman},
                   {"bdl_depth", c.depth},
                   {"bdl_equivalent_depth", 4.0 * r_mean / 3.0}});
  const int dim = m.lmp->domain->dimension;
  const double* lo = m.lmp->domain->boxlo;
  const double* hi = m.lmp->domain->boxhi;

  const std::size_t n = st.id.size();
  m.id = st.id;
  m.tag.resize(n);
  m.radius.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    m.radius[k] = shapes[k].radius;
    const double x = st.x[k], y = st.y[k], r = m.radius[k];
    if (x - r < lo[0] || x + r > hi[0] || y - r < lo[1] || y + r > hi[1])
      invalid("grain " + std::to_string(st.id[k]) + " at (" + fmt_double(x) + ", " + fmt_double(y) +
              ") m lies outside the LIGGGHTS box; make the script's box from bdl_xlo .. bdl_yhi");
    m.command("create_atoms 1 single " + fmt_double(x) + " " + fmt_double(y) + " 0 units box");
    m.tag[k] = static_cast<int>(m.lmp->atom->natoms);
  }
  // The density LIGGGHTS is given: in 2D its masses are per metre of depth.
  const double rho = dim == 2 ? c.density * c.depth : c.density;
  for (std::size_t k = 0; k < n; ++k)
    m.command("set atom " + std::to_string(m.tag[k]) + " diameter " + fmt_double(2 * m.radius[k]) + " density " +
              fmt_double(rho));
  if (spec.kind == SpecimenKind::layout && spec.layout.has_container) {
    const Layout& l = spec.layout;
    const auto wall = [&](const char* name, const char* plane, double at) {
      m.command(std::string("fix ") + name + " all wall/gran model hooke/stiffness tangential history primitive type 1 " +
                plane + " " + fmt_double(at));
    };
    wall("bdl_wall_left", "xplane", l.x_min);
    wall("bdl_wall_right", "xplane", l.x_max);
    wall("bdl_wall_bottom", "yplane", l.y_min);
    wall("bdl_wall_top", "yplane", l.y_max);
  }
  m.command("compute bdl_stress_atom all stress/atom pair");
  m.command("compute bdl_stress all reduce sum c_bdl_stress_atom[1] c_bdl_stress_atom[2] c_bdl_stress_atom[4]");
  m.command("thermo_style custom step atoms ke c_bdl_stress[1] c_bdl_stress[2] c_bdl_stress[3]");
  m.command("thermo_modify lost ignore norm no");
  m.command("thermo 0");
  m.command("timestep " + fmt_double(m.dt0));
  m.command("run 0 pre yes post no");  // creates the coupling fix's per-atom arrays
  m.stress_sum = m.lmp->modify->compute[m.lmp->modify->find_compute("bdl_stress")];

  // Velocities carry over (the native preparation ends at rest, near enough).
  m.mass_disc.resize(n);
  m.inertia_disc.resize(n);
  m.force_scale.resize(n);
  m.torque_scale.resize(n);
  m.angle = st.angle;
  const double inertia_factor = dim == 2 ? 0.5 : 0.4;  // LIGGGHTS's nve/sphere, measured
  for (std::size_t k = 0; k < n; ++k) {
    const int i = m.local_index(k);
    const double r = m.radius[k];
    m.mass_disc[k] = kPi * r * r * c.density * c.depth;
    m.inertia_disc[k] = 0.5 * m.mass_disc[k] * r * r;
    const double ml = m.lmp->atom->rmass[i];
    m.force_scale[k] = ml / m.mass_disc[k];
    m.torque_scale[k] = inertia_factor * ml * r * r / m.inertia_disc[k];
    m.lmp->atom->v[i][0] = st.vx[k];
    m.lmp->atom->v[i][1] = st.vy[k];
    m.lmp->atom->omega[i][2] = st.omega[k];
  }
  m.kind = spec.kind;
  m.fixed = spec.kind == SpecimenKind::layout && spec.layout.fixed;
  m.cavity_radius = spec.drill ? 0.5 * spec.cavity_diameter : 0.0;
  m.boundary_fx.assign(n, 0.0);
  m.boundary_fy.assign(n, 0.0);
  m.hydro_fx.assign(n, 0.0);
  m.hydro_fy.assign(n, 0.0);
  m.hydro_t.assign(n, 0.0);
  m.cycle = 0;
  m.time = 0;
  m.last_dt = m.dt0;
  m.specimen = true;
  m.setup_due = true;
  m.ring.reset();
  m.ring_stress.reset();
  if (spec.kind == SpecimenKind::ring) {
    m.ring.emplace(dem::Vec2{0, 0}, m.mean_diameter);
    m.ring->set_prefer_touching(true);  // compacted and at rest
    m.ring->set_balanced(spec.balanced_load);
    m.reload_ring(spec.compaction_stress);
    m.ring_stress = spec.compaction_stress;
  }
  m.write_loads();

  Prepared out = out_native;
  out.grains = n;
  out.dt_dem0 = m.dt0;
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void LiggghtsBackend::run(std::uint64_t cycles, const Load& load, double time_step) {
  Impl& m = *impl_;
  m.need_specimen();
  const double dt = time_step > 0 ? time_step : m.dt0;
  if (!std::isfinite(dt) || !(dt > 0)) invalid("time step must be > 0");
  if (cycles == 0) return;
  switch (load.kind) {
    case LoadKind::ring_stress:
      if (m.kind != SpecimenKind::ring) invalid("RING_STRESS needs a ring specimen");
      if (!(load.stress >= 0)) invalid("ring stress must be >= 0");
      // The boundary forces are handed to LIGGGHTS once per chunk of up to
      // kReloadEvery cycles; a limit needs them set again every step.
      if (load.boundary_speed_limit != 0) invalid("the liggghts backend has no boundary speed limit (native only)");
      break;
    case LoadKind::walls: invalid("the liggghts backend has no walls to load (rectangle specimens are native only)");
    case LoadKind::none: break;
  }
  if (load.kind != LoadKind::ring_stress) {
    std::fill(m.boundary_fx.begin(), m.boundary_fx.end(), 0.0);
    std::fill(m.boundary_fy.begin(), m.boundary_fy.end(), 0.0);
  } else if (!m.ring_stress || *m.ring_stress != load.stress) {
    m.reload_due = true;
  }
  m.ring_stress = load.kind == LoadKind::ring_stress ? std::optional<double>(load.stress) : std::nullopt;
  if (m.fixed) {  // grains at rest for good: only the clock moves
    m.cycle += cycles;
    m.time += static_cast<double>(cycles) * dt;
    m.last_dt = dt;
    return;
  }
  m.set_time_step(dt);
  // Re-detection on the cycle count, so that a coupled run's short calls
  // keep the rhythm of one long call (as native).
  std::uint64_t left = cycles;
  while (left > 0) {
    std::uint64_t chunk = left;
    if (load.kind == LoadKind::ring_stress) {
      if (m.reload_due || m.cycle - m.reloaded_at >= kReloadEvery) m.reload_ring(load.stress);
      chunk = std::min(left, kReloadEvery - (m.cycle - m.reloaded_at));
    }
    m.write_loads();
    m.step(chunk, dt);
    left -= chunk;
  }
}

void LiggghtsBackend::state(State& out) const {
  const Impl& m = *impl_;
  m.need_specimen();
  const std::size_t n = m.id.size();
  out.cycle = m.cycle;
  out.time = m.time;
  out.id.assign(m.id.begin(), m.id.end());
  out.x.resize(n);
  out.y.resize(n);
  out.vx.resize(n);
  out.vy.resize(n);
  out.omega.resize(n);
  out.angle.assign(m.angle.begin(), m.angle.end());
  out.broken_bond_fraction.assign(n, 0.0);
  const LAMMPS_NS::Atom* a = m.lmp->atom;
  for (std::size_t k = 0; k < n; ++k) {
    const int i = m.local_index(k);
    out.x[k] = a->x[i][0];
    out.y[k] = a->x[i][1];
    out.vx[k] = a->v[i][0];
    out.vy[k] = a->v[i][1];
    out.omega[k] = a->omega[i][2];
  }
}

void LiggghtsBackend::outlines(std::vector<std::uint32_t>& offset, std::vector<Point>& points,
                               std::vector<double>& radius) const {
  impl_->need_specimen();
  offset.assign(impl_->id.size() + 1, 0);
  points.clear();
  radius.assign(impl_->radius.begin(), impl_->radius.end());
}

void LiggghtsBackend::remove(const std::vector<std::uint32_t>& ids) {
  Impl& m = *impl_;
  m.need_specimen();
  std::vector<std::uint32_t> v = ids;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  std::vector<std::size_t> gone;
  for (std::uint32_t g : v) {
    const auto it = std::lower_bound(m.id.begin(), m.id.end(), g);
    if (it == m.id.end() || *it != g) invalid("no grain with id " + std::to_string(g));
    gone.push_back(static_cast<std::size_t>(it - m.id.begin()));
  }
  if (gone.empty()) return;
  std::string group = "group bdl_gone id";
  for (std::size_t k : gone) {
    group += ' ';
    group += std::to_string(m.tag[k]);
  }
  m.command(group);
  m.command("delete_atoms group bdl_gone compress no");
  m.command("group bdl_gone delete");
  // Drop the entries, keeping the boundary part with its grains; the fluid
  // part is cleared (the next exchange sets it for the grains left).
  std::vector<char> drop(m.id.size(), 0);
  for (std::size_t k : gone) drop[k] = 1;
  const auto thin = [&](auto& vec) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < drop.size(); ++k)
      if (!drop[k]) vec[w++] = vec[k];
    vec.resize(w);
  };
  thin(m.id);
  thin(m.tag);
  thin(m.radius);
  thin(m.mass_disc);
  thin(m.inertia_disc);
  thin(m.force_scale);
  thin(m.torque_scale);
  thin(m.angle);
  thin(m.boundary_fx);
  thin(m.boundary_fy);
  m.hydro_fx.assign(m.id.size(), 0.0);
  m.hydro_fy.assign(m.id.size(), 0.0);
  m.hydro_t.assign(m.id.size(), 0.0);
  m.setup_due = true;
}

Status LiggghtsBackend::status() {
  Impl& m = *impl_;
  m.need_specimen();
  Status s;
  s.cycle = m.cycle;
  s.time = m.time;
  s.grains = m.id.size();
  s.time_step = m.last_dt;
  const LAMMPS_NS::Atom* a = m.lmp->atom;
  for (std::size_t k = 0; k < m.id.size(); ++k) {
    const int i = m.local_index(k);
    const double v2 = a->v[i][0] * a->v[i][0] + a->v[i][1] * a->v[i][1];
    s.kinetic_energy += 0.5 * m.mass_disc[k] * v2 + 0.5 * m.inertia_disc[k] * a->omega[i][2] * a->omega[i][2];
  }
  if (m.kind == SpecimenKind::ring) {
    // The area follows the grains: the boundary is found again for it, as native does.
    const dem::RingGrains g = m.ring_view(true);
    m.ring->detect(g);
    s.area = m.ring->area(g) - kPi * m.cavity_radius * m.cavity_radius;
  }
  if (s.area > 0) {
    // The contact virial of this instant: a set-up run tallies it (the
    // thermo output asks for it) without moving anything.
    m.write_loads();
    m.command("run 0 pre yes post no");
    m.setup_due = false;
    m.stress_sum->compute_vector();
    double scale = 0;
    for (double f : m.force_scale) scale += f;
    scale = m.force_scale.empty() ? 1.0 : scale / static_cast<double>(m.force_scale.size());
    const double d = s.area * m.config->depth * scale;
    s.sxx = -m.stress_sum->vector[0] / d;
    s.syy = -m.stress_sum->vector[1] / d;
    s.sxy = -m.stress_sum->vector[2] / d;
    s.mean_stress = 0.5 * (s.sxx + s.syy);
  }
  return s;
}

void LiggghtsBackend::shapes(std::vector<GrainShape>& out) const {
  const Impl& m = *impl_;
  m.need_specimen();
  out.resize(m.id.size());
  for (std::size_t k = 0; k < m.id.size(); ++k) {
    out[k].id = m.id[k];
    out[k].radius = m.radius[k];
    out[k].vertices.clear();
  }
}

void LiggghtsBackend::set_hydro(std::span<const double> fx, std::span<const double> fy, std::span<const double> torque) {
  Impl& m = *impl_;
  m.need_specimen();
  const std::size_t n = m.id.size();
  if (fx.size() != n || fy.size() != n || torque.size() != n)
    invalid("hydrodynamic loads for " + std::to_string(fx.size()) + " grains, " + std::to_string(n) + " present");
  m.hydro_fx.assign(fx.begin(), fx.end());
  m.hydro_fy.assign(fy.begin(), fy.end());
  m.hydro_t.assign(torque.begin(), torque.end());
}

}  // namespace bdl::dem_adapter
