#include "bdl/orchestrator/biaxial.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bdl/orchestrator/dem_link.hpp"
#include "bdl/orchestrator/progress.hpp"
#include "bdl/orchestrator/recording.hpp"

namespace bdl::orchestrator {

namespace v1 = bdl::v1;
using json = nlohmann::ordered_json;

double axial_strain(double h0, double h) {
  if (!(h0 > 0)) throw std::invalid_argument("axial_strain: the initial height must be > 0");
  return (h0 - h) / h0;
}

double volumetric_strain(double a0, double a) {
  if (!(a0 > 0)) throw std::invalid_argument("volumetric_strain: the initial area must be > 0");
  return (a0 - a) / a0;
}

PeakInfo find_peak(const std::vector<StressStrainRow>& rows, double drop) {
  if (rows.empty()) throw std::invalid_argument("find_peak: no stress-strain rows");
  PeakInfo p;
  p.deviatoric_stress = rows[0].deviatoric_stress;
  p.max_axial_stress = rows[0].axial_stress;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].deviatoric_stress > p.deviatoric_stress) {
      p.deviatoric_stress = rows[k].deviatoric_stress;
      p.index = k;
    }
    p.max_axial_stress = std::max(p.max_axial_stress, rows[k].axial_stress);
  }
  p.axial_strain = rows[p.index].axial_strain;
  p.axial_stress = rows[p.index].axial_stress;
  double after_min = std::numeric_limits<double>::infinity();
  for (std::size_t k = p.index + 1; k < rows.size(); ++k) after_min = std::min(after_min, rows[k].deviatoric_stress);
  p.softened = p.deviatoric_stress > 0 && std::isfinite(after_min) &&
               after_min <= (1.0 - drop) * p.deviatoric_stress;
  return p;
}

double post_peak_drop(const std::vector<StressStrainRow>& rows, std::size_t peak_index, double window) {
  if (rows.empty()) throw std::invalid_argument("post_peak_drop: no stress-strain rows");
  if (peak_index >= rows.size()) throw std::invalid_argument("post_peak_drop: the peak index is past the curve");
  const double q_peak = rows[peak_index].deviatoric_stress;
  if (!(q_peak > 0)) return 0.0;
  const double until = rows[peak_index].axial_strain + window;
  double q_min = q_peak;
  for (std::size_t k = peak_index + 1; k < rows.size() && rows[k].axial_strain <= until + 1e-12; ++k) {
    q_min = std::min(q_min, rows[k].deviatoric_stress);
  }
  return (q_peak - q_min) / q_peak;
}

double residual_deviatoric_stress(const std::vector<StressStrainRow>& rows, double fraction) {
  if (rows.empty()) throw std::invalid_argument("residual_deviatoric_stress: no stress-strain rows");
  if (!(fraction > 0 && fraction <= 1)) throw std::invalid_argument("residual_deviatoric_stress: fraction not in (0, 1]");
  const double first = rows.front().axial_strain, last = rows.back().axial_strain;
  const double from = last - fraction * (last - first);
  double sum = 0;
  std::size_t n = 0;
  for (const auto& r : rows) {
    if (r.axial_strain >= from - 1e-12) {
      sum += r.deviatoric_stress;
      ++n;
    }
  }
  return sum / static_cast<double>(n);  // n >= 1: the last row always counts
}

namespace {

// Platens and side walls are smooth: with the grains' friction the side
// walls would carry part of the platen load during confinement.
v1::DemWall servo(double stress) {
  v1::DemWall w;
  w.set_mode(v1::DemWall::MODE_SERVO);
  w.set_target_stress_pa(stress);
  w.set_friction(0.0);
  return w;
}

v1::DemWall moving(double velocity) {
  v1::DemWall w;
  w.set_mode(v1::DemWall::MODE_VELOCITY);
  w.set_velocity_m_s(velocity);
  w.set_friction(0.0);
  return w;
}

}  // namespace

v1::DemLoad confinement_load(double side_stress_pa) {
  v1::DemLoad l;
  l.set_kind(v1::DemLoad::KIND_WALLS);
  for (int k = 0; k < 4; ++k) *l.add_walls() = servo(side_stress_pa);
  return l;
}

v1::DemLoad compression_load(double side_stress_pa, double platen_velocity_m_s) {
  v1::DemLoad l;
  l.set_kind(v1::DemLoad::KIND_WALLS);
  *l.add_walls() = servo(side_stress_pa);        // left
  *l.add_walls() = servo(side_stress_pa);        // right
  *l.add_walls() = moving(platen_velocity_m_s);  // bottom, upwards
  *l.add_walls() = moving(platen_velocity_m_s);  // top, downwards
  return l;
}

v1::DemConfig dem_config_of(const Case& c) {
  const DemParams& d = c.dem;
  v1::DemConfig cfg;
  cfg.set_depth_m(d.depth_m);
  auto* m = cfg.mutable_material();
  m->set_density_kg_m3(d.density_kg_m3);
  m->set_normal_stiffness_n_m(d.normal_stiffness_n_m);
  m->set_shear_stiffness_n_m(d.shear_stiffness_n_m);
  m->set_friction(d.friction);
  m->set_local_damping(d.local_damping);
  cfg.set_time_step_safety(d.time_step_safety);
  if (d.bond) {
    cfg.mutable_bond()->set_tensile_strength_n(d.bond->tensile_strength_n);
    cfg.mutable_bond()->set_shear_strength_n(d.bond->shear_strength_n);
    cfg.mutable_bond()->set_model(d.bond->model == BondModel::beam ? v1::BOND_MODEL_BEAM : v1::BOND_MODEL_CONTACT);
    cfg.mutable_bond()->set_shear_law(d.bond->shear_law == BondShearLaw::mohr_coulomb ? v1::BOND_SHEAR_LAW_MOHR_COULOMB
                                                                                       : v1::BOND_SHEAR_LAW_CONSTANT);
  }
  auto* p = cfg.mutable_particles();
  switch (d.particles.shape.type) {
    case ShapeType::polygon: p->set_polygon_sides(static_cast<std::uint32_t>(d.particles.shape.polygon_sides)); break;
    case ShapeType::vertices:
      for (const auto& v : d.particles.shape.vertices_m) {
        p->mutable_vertices()->add_x(v[0]);
        p->mutable_vertices()->add_y(v[1]);
      }
      break;
    case ShapeType::circle: p->set_circle(true); break;
  }
  p->set_diameter_min_m(d.particles.diameter.min_m);
  p->set_diameter_max_m(d.particles.diameter.max_m);
  p->set_count(static_cast<std::uint32_t>(d.particles.count));
  cfg.set_seed(c.seed);
  cfg.set_threads(static_cast<std::uint32_t>(d.threads));
  return cfg;
}

v1::DemPrepare dem_rectangle_prepare_of(const Case& c) {
  const SpecimenParams& s = c.dem.specimen;
  v1::DemPrepare p;
  p.mutable_rectangle()->set_width_m(s.width_m.value_or(0.0));
  p.mutable_rectangle()->set_height_m(s.height_m.value_or(0.0));
  p.mutable_compaction()->set_stress_pa(s.compaction.stress_pa);
  p.mutable_compaction()->set_friction(s.compaction.friction);
  p.mutable_compaction()->set_target_void_ratio(s.compaction.target_void_ratio);
  if (s.compaction.local_damping) p.mutable_compaction()->set_local_damping(*s.compaction.local_damping);
  p.set_bond(c.dem.bond.has_value());
  p.set_drill(false);
  return p;
}

namespace {

// Confinement has settled when the wall box area changes by less than this
// per 500 cycles (twice in a row).
constexpr double kSettleAreaChange = 1e-5;

// The summary's brittleness and residual strength (docs/validation.md):
// the fall within 2 % axial strain after the peak, the mean over the last
// 10 % of the axial strain range.
constexpr double kPostPeakWindow = 0.02;
constexpr double kResidualFraction = 0.10;

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

struct Span {
  double x = 0, y = 0;
};

Span centroid_span(const v1::DemState& s) {
  if (s.x_size() == 0) throw RunError("dem_adapter reports a specimen without grains");
  const auto [xmin, xmax] = std::minmax_element(s.x().begin(), s.x().end());
  const auto [ymin, ymax] = std::minmax_element(s.y().begin(), s.y().end());
  return {*xmax - *xmin, *ymax - *ymin};
}

}  // namespace

void run_biaxial(const Case& c, DemLink& dem, const RunFolder& folder, json& summary,
                 const BiaxialRunOptions& options) {
  const bool ucs = c.kind == Kind::ucs;
  const char* kind = ucs ? "ucs" : "biaxial";
  const double rate = ucs ? c.ucs.value().strain_rate_1_s.value() : c.biaxial.value().strain_rate_1_s.value();
  const double max_strain =
      ucs ? c.ucs.value().max_axial_strain.value() : c.biaxial.value().max_axial_strain.value();
  const double side_stress = ucs ? 0.0 : c.biaxial.value().confining_stress_pa;

  // What the report and the trend tests group runs by.
  summary["confining_stress"] = side_stress;
  summary["bond_tensile_strength"] = c.dem.bond ? json(c.dem.bond->tensile_strength_n) : json(nullptr);
  summary["bond_model"] = c.dem.bond ? json(std::string(to_string(c.dem.bond->model))) : json(nullptr);
  summary["bond_shear_law"] = c.dem.bond ? json(std::string(to_string(c.dem.bond->shear_law))) : json(nullptr);
  summary["bond_shear_strength"] = c.dem.bond ? json(c.dem.bond->shear_strength_n) : json(nullptr);
  summary["max_axial_strain"] = max_strain;

  const v1::DemConfigured conf = dem.configure(dem_config_of(c));
  const double dt = conf.dt_dem0_s();
  json numerics;
  numerics["dt_dem_s"] = dt;
  numerics["grains"] = conf.grains();
  numerics["mass_min_kg"] = conf.mass_min_kg();
  numerics["strain_rate_1_s"] = rate;
  numerics["dt_lb_s"] = nullptr;
  numerics["n_sub"] = nullptr;
  numerics["max_mach"] = nullptr;
  summary["numerics"] = numerics;
  const double compression_cycles_f = max_strain / rate / dt;
  spdlog::info("{} grains, dt_dem = {:.4e} s; compression to axial strain {} at {} 1/s: {:.0f} cycles", conf.grains(),
               dt, max_strain, rate, std::ceil(compression_cycles_f));
  if (compression_cycles_f > static_cast<double>(options.max_compression_cycles)) {
    throw RunError("the compression would take " + std::to_string(static_cast<std::uint64_t>(compression_cycles_f)) +
                   " DEM cycles (max_axial_strain / strain_rate / dt_dem), more than " +
                   std::to_string(options.max_compression_cycles) + "; raise " + kind + ".strain_rate");
  }
  const std::uint64_t compression_cycles = static_cast<std::uint64_t>(std::ceil(compression_cycles_f - 1e-9));

  // ---- preparation
  const auto t_prep = std::chrono::steady_clock::now();
  spdlog::info("preparing a rectangle of {} grains (compaction at {} Pa, target void ratio {}{})", conf.grains(),
               c.dem.specimen.compaction.stress_pa, c.dem.specimen.compaction.target_void_ratio,
               c.dem.bond ? ", then bonds" : ", unbonded");
  const v1::DemPrepared prep = dem.prepare(dem_rectangle_prepare_of(c));
  json specimen;
  specimen["grains"] = prep.grains();
  specimen["void_ratio"] = prep.void_ratio();
  specimen["within_tolerance"] = prep.within_tolerance();
  specimen["width_m"] = prep.width_m();
  specimen["height_m"] = prep.height_m();
  specimen["compaction_cycles"] = prep.cycles();
  specimen["bonds"] = prep.bonds();
  specimen["preparation_wall_time_s"] = prep.wall_time_s();
  summary["specimen"] = specimen;
  spdlog::info("prepared: {} grains, void ratio {:.3f}{}, {:.1f} x {:.1f} mm, {} bonds, {} cycles, {}", prep.grains(),
               prep.void_ratio(), prep.within_tolerance() ? "" : " (not within 0.02 of the target)",
               1e3 * prep.width_m(), 1e3 * prep.height_m(), prep.bonds(), prep.cycles(),
               format_duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - t_prep).count()));
  if (!(prep.width_m() > 0 && prep.height_m() > 0)) throw RunError("dem_adapter reports an empty rectangle");
  v1::DemState state;
  dem.state(state);
  const Span span0 = centroid_span(state);

  CsvWriter timeseries(folder.path("timeseries.csv"), timeseries_columns());
  CsvWriter events(folder.path("events.csv"), events_columns());
  std::uint64_t breaks_written = 0;
  auto record = [&](const v1::DemStatus& st, double confining) {
    for (int k = 0; k < st.event_cycle_size(); ++k) {
      events.row_text({std::to_string(st.event_cycle(k)), "bond_broken", std::to_string(st.event_grain(k)),
                       format_number(st.event_x(k)), format_number(st.event_y(k)),
                       st.event_type(k) == v1::BOND_BREAK_SHEAR ? "shear" : "tensile"});
      ++breaks_written;
    }
    TimeseriesRow row = dem_status_row(st);
    row.set("confining_stress", confining);
    // Before the first break of a kind its mean distance is undefined: left
    // empty, as in sand_production's rows (0 would read as the centre).
    if (st.bonds_broken_tensile() > 0) row.set("r_tensile", st.r_tensile_m());
    if (st.bonds_broken_shear() > 0) row.set("r_shear", st.r_shear_m());
    timeseries.row(row.values());
  };
  auto check_finite = [&](const v1::DemStatus& st) {
    if (!std::isfinite(st.sxx_pa()) || !std::isfinite(st.syy_pa()) || !std::isfinite(st.area_m2()) ||
        !(st.area_m2() > 0)) {
      throw RunError("the DEM diverged at cycle " + std::to_string(st.cycle()) + " (stress or area not finite)");
    }
  };
  record(dem.status(), c.dem.specimen.compaction.stress_pa);

  // ---- confinement: all four walls servo at the confining stress (ucs: 0)
  // until the specimen has settled (the study's criterion: the void ratio,
  // here the wall box area, no longer changes; and the stresses steady).
  constexpr std::uint64_t kConfineChunk = 500, kConfineMin = 2000, kConfineMax = 100000;
  const double stress_scale = ucs ? c.dem.specimen.compaction.stress_pa : side_stress;
  std::uint64_t confine_cycles = 0;
  v1::DemStatus st, prev;
  bool settled = false;
  int steady_in_row = 0;
  while (confine_cycles < kConfineMax) {
    prev = st;
    st = dem.run(kConfineChunk, confinement_load(side_stress), dt);
    confine_cycles += kConfineChunk;
    check_finite(st);
    if (confine_cycles % static_cast<std::uint64_t>(c.output.every) < kConfineChunk) record(st, side_stress);
    const bool steady = confine_cycles > kConfineChunk &&
                        std::fabs(st.area_m2() - prev.area_m2()) <= kSettleAreaChange * st.area_m2() &&
                        std::fabs(st.sxx_pa() - prev.sxx_pa()) <= 0.01 * stress_scale &&
                        std::fabs(st.syy_pa() - prev.syy_pa()) <= 0.01 * stress_scale;
    steady_in_row = steady ? steady_in_row + 1 : 0;
    if (confine_cycles >= kConfineMin && steady_in_row >= 2) {
      settled = true;
      break;
    }
  }
  record(st, side_stress);
  summary["confinement"] = {{"cycles", confine_cycles}, {"settled", settled}, {"sxx_pa", st.sxx_pa()},
                            {"syy_pa", st.syy_pa()}, {"area_m2", st.area_m2()}};
  spdlog::info("confinement at {} Pa: {} after {} cycles: sxx {:.0f} Pa, syy {:.0f} Pa, {} bonds intact", side_stress,
               settled ? "settled" : "not settled", confine_cycles, st.sxx_pa(), st.syy_pa(), st.bonds_intact());
  if (!ucs && (std::fabs(st.sxx_pa() - side_stress) > 0.1 * side_stress ||
               std::fabs(st.syy_pa() - side_stress) > 0.1 * side_stress)) {
    spdlog::warn("the averaged stress is more than 10 % off the confining stress: the grain-grain contacts miss the "
                 "wall contacts, and the walls are frictional (dem_adapter offers no wall friction setting)");
  }
  dem.state(state);
  const Span span1 = centroid_span(state);
  // The height at the start of compression: the prepared height scaled by
  // the change of the grains' vertical span (the walls' positions are not
  // reported by dem_adapter).
  const double h1 = prep.height_m() * (span0.y > 0 ? span1.y / span0.y : 1.0);
  const double a1 = st.area_m2();
  const double t1 = st.time_s();
  const double v = 0.5 * rate * h1;
  summary["specimen"]["height_at_compression_m"] = h1;
  summary["specimen"]["width_at_compression_m"] = a1 / h1;
  summary["platen_velocity_m_s"] = v;

  // ---- compression
  std::vector<StressStrainRow> rows;
  auto add_row = [&](const v1::DemStatus& s) {
    StressStrainRow r;
    r.axial_strain = rate * (s.time_s() - t1);  // = axial_strain(h1, h1 - 2 v (t - t1))
    r.deviatoric_stress = s.syy_pa() - s.sxx_pa();
    r.volumetric_strain = volumetric_strain(a1, s.area_m2());
    r.axial_stress = s.syy_pa();
    rows.push_back(r);
  };
  add_row(st);
  spdlog::info("compression: platens at {:.4g} m/s each (H = {:.2f} mm), sides {}", v, 1e3 * h1,
               ucs ? "servo at 0 Pa (unconfined)" : "servo at " + std::to_string(static_cast<long long>(side_stress)) + " Pa");
  const std::uint64_t every = static_cast<std::uint64_t>(c.output.every);
  Progress progress(options.terminal, options.log_interval_s);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t done = 0;
  const v1::DemLoad load = compression_load(side_stress, v);
  ParticleSnapshots particles(folder, c.output.snapshot_every);
  v1::DemState snapshot;
  // At the start of compression, every snapshot_every cycles and at the end.
  const auto snap = [&](std::uint64_t cycle, bool last) {
    if (!particles.due(cycle, last)) return;
    dem.state(snapshot, /*outlines=*/true);
    particles.write(snapshot);
  };
  snap(st.cycle(), false);
  while (done < compression_cycles) {
    const std::uint64_t n = std::min(every, compression_cycles - done);
    st = dem.run(n, load, dt);
    done += n;
    check_finite(st);
    add_row(st);
    record(st, side_stress);
    snap(st.cycle(), done >= compression_cycles);
    summary["steps"] = st.cycle();  // DEM cycles so far, preparation included
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cps = elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
    const auto& r = rows.back();
    progress.update(std::string(kind) + ": compression, cycle " + std::to_string(done) + "/" +
                    std::to_string(compression_cycles) + ", axial strain " + fixed(r.axial_strain, 4) + " / " +
                    fixed(max_strain, 4) + ", q = " + fixed(1e-3 * r.deviatoric_stress, 1) + " kPa, " +
                    std::to_string(st.bonds_intact()) + " bonds, " + fixed(cps, 0) + " cycles/s" +
                    (cps > 0 ? ", about " + format_duration(static_cast<double>(compression_cycles - done) / cps) +
                                   " left"
                             : std::string()));
  }
  progress.done();

  {
    std::ostringstream csv;
    csv << "axial_strain,deviatoric_stress,volumetric_strain\n";
    for (const auto& r : rows) {
      csv << format_number(r.axial_strain) << ',' << format_number(r.deviatoric_stress) << ','
          << format_number(r.volumetric_strain) << '\n';
    }
    folder.write_file("stress_strain.csv", csv.str());
  }
  const PeakInfo peak = find_peak(rows);
  summary["peak_deviatoric_stress"] = peak.deviatoric_stress;
  summary["axial_strain_at_peak"] = peak.axial_strain;
  if (ucs) summary["ucs"] = peak.max_axial_stress;
  summary["peak_before_max_strain"] = peak.softened;
  summary["post_peak_drop"] = post_peak_drop(rows, peak.index, kPostPeakWindow);
  summary["residual_deviatoric_stress"] = residual_deviatoric_stress(rows, kResidualFraction);
  summary["final_deviatoric_stress"] = rows.back().deviatoric_stress;
  summary["final_volumetric_strain"] = rows.back().volumetric_strain;
  summary["max_volumetric_strain"] =
      std::max_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
        return a.volumetric_strain < b.volumetric_strain;
      })->volumetric_strain;
  summary["bonds_intact"] = st.bonds_intact();
  summary["bonds_broken_tensile"] = st.bonds_broken_tensile();
  summary["bonds_broken_shear"] = st.bonds_broken_shear();
  summary["conventions"] =
      "compression positive: axial_strain = (H1 - H) / H1 from the platen motion, volumetric_strain = (A1 - A) / A1 "
      "of the wall box (dilation negative), deviatoric_stress = syy - sxx of the averaged contact stress; "
      "1 = start of compression";
  spdlog::info("peak q = {:.1f} kPa at axial strain {:.4f}{}{}; post-peak drop {:.3f}, residual q {:.1f} kPa, final "
               "volumetric strain {:.4f}; {} bonds broken ({} tensile, {} shear)",
               1e-3 * peak.deviatoric_stress, peak.axial_strain,
               peak.softened ? " (softening after it)" : " (no softening before the end)",
               ucs ? ", UCS = " + fixed(1e-3 * peak.max_axial_stress, 1) + " kPa" : std::string(),
               summary["post_peak_drop"].get<double>(), 1e-3 * summary["residual_deviatoric_stress"].get<double>(),
               rows.back().volumetric_strain, st.bonds_broken_tensile() + st.bonds_broken_shear(), st.bonds_broken_tensile(),
               st.bonds_broken_shear());
  (void)breaks_written;
}

}  // namespace bdl::orchestrator
