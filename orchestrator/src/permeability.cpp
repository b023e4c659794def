#include "bdl/orchestrator/permeability.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "bdl/orchestrator/biaxial.hpp"  // dem_config_of, dem_rectangle_prepare_of
#include "bdl/orchestrator/dem_link.hpp"
#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/orchestrator/progress.hpp"
#include "bdl/orchestrator/recording.hpp"

namespace bdl::orchestrator {

namespace v1 = bdl::v1;
using json = nlohmann::ordered_json;

namespace {

constexpr double kPi = std::numbers::pi;

double closest_packing(LayoutArray a) { return a == LayoutArray::hex ? kPi / (2 * std::sqrt(3.0)) : kPi / 4; }

}  // namespace

double gebart_permeability(LayoutArray array, double vf, double r) {
  if (!(vf > 0 && vf < closest_packing(array))) throw std::invalid_argument("gebart: solid fraction out of range");
  const double c1 = array == LayoutArray::hex ? 16 / (9 * kPi * std::sqrt(6.0)) : 16 / (9 * kPi * std::sqrt(2.0));
  return c1 * std::pow(std::sqrt(closest_packing(array) / vf) - 1, 2.5) * r * r;
}

double kozeny_carman_permeability(double n, double d) {
  if (!(n > 0 && n < 1)) throw std::invalid_argument("kozeny_carman: porosity must lie in (0, 1)");
  return n * n * n * d * d / (16 * 5.0 * (1 - n) * (1 - n));
}

ArrayLayout array_layout(LayoutArray array, double porosity, double d, double h) {
  const double r = 0.5 * d;
  const double vf = 1 - porosity;
  if (!(vf < closest_packing(array)))
    throw std::invalid_argument("porosity " + std::to_string(porosity) + " is below the closest packing of the " +
                                std::string(to_string(array)) + " array (" +
                                std::to_string(1 - closest_packing(array)) + ")");
  ArrayLayout l;
  l.radius = r;
  const int discs = array == LayoutArray::hex ? 2 : 1;
  const double aspect = array == LayoutArray::hex ? std::sqrt(3.0) : 1.0;
  // discs * pi r^2 = vf * a * (aspect a)
  const double a = std::sqrt(discs * kPi * r * r / (vf * aspect));
  l.width = std::max(1.0, std::round(a / h)) * h;
  l.height = std::max(1.0, std::round(aspect * a / h)) * h;
  if (array == LayoutArray::hex) {
    l.x = {0.25 * l.width, 0.75 * l.width};
    l.y = {0.25 * l.height, 0.75 * l.height};
  } else {
    l.x = {0.5 * l.width};
    l.y = {0.5 * l.height};
  }
  l.porosity = 1 - discs * kPi * r * r / (l.width * l.height);
  // Neighbours must not touch: hex nearest distance is min(w, half diagonal).
  const double gap = array == LayoutArray::hex ? std::min(l.width, std::hypot(0.5 * l.width, 0.5 * l.height))
                                               : std::min(l.width, l.height);
  if (!(gap > d)) throw std::invalid_argument("the rounded array cell is too small: the discs touch");
  return l;
}

void run_permeability(const Case& c, LbmLink& lbm, DemLink& dem, const RunFolder& folder, json& summary,
                      const PermeabilityRunOptions& options) {
  const auto& pp = c.permeability.value();
  const double G = pp.pressure_gradient_pa_m.value();
  const double mu = c.lbm.density_kg_m3 * c.lbm.viscosity_m2_s;
  const double h = c.lbm.spacing_m;
  const bool along_x = pp.axis == Axis::x;

  // ---- the medium, in the DEM
  dem.configure(dem_config_of(c));
  double porosity = 0, diameter = 0, reference = 0, dt_dem0 = 0;
  const char* reference_name = "";
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool array = c.dem.particles.layout.has_value();
  json medium;
  if (array) {
    const auto& lay = *c.dem.particles.layout;
    diameter = c.dem.particles.diameter.max_m;
    const ArrayLayout al = array_layout(lay.array, lay.porosity.value(), diameter, h);
    v1::DemPrepare p;
    auto* l = p.mutable_layout();
    for (std::size_t k = 0; k < al.x.size(); ++k) {
      l->add_x(al.x[k]);
      l->add_y(al.y[k]);
      l->add_diameter_m(diameter);
    }
    l->set_fixed(true);
    dt_dem0 = dem.prepare(p).dt_dem0_s();
    porosity = al.porosity;
    x1 = al.width;
    y1 = al.height;
    reference = gebart_permeability(lay.array, 1 - porosity, al.radius);
    reference_name = "Gebart (1992)";
    medium["array"] = std::string(to_string(lay.array));
    medium["porosity_requested"] = *lay.porosity;
    medium["cells_per_diameter"] = diameter / h;
    medium["box_m"] = {al.width, al.height};
    summary["gebart"] = reference;
  } else {
    const v1::DemPrepared prep = dem.prepare(dem_rectangle_prepare_of(c));
    dt_dem0 = prep.dt_dem0_s();
    porosity = prep.void_ratio() / (1 + prep.void_ratio());
    diameter = 0.5 * (c.dem.particles.diameter.min_m + c.dem.particles.diameter.max_m);
    v1::DemState st;
    dem.state(st);
    if (st.x_size() == 0) throw RunError("dem_adapter prepared no grains");
    // The lattice spans the grains: centroids plus half the largest diameter.
    const double pad = 0.5 * c.dem.particles.diameter.max_m;
    x0 = *std::min_element(st.x().begin(), st.x().end()) - pad;
    x1 = *std::max_element(st.x().begin(), st.x().end()) + pad;
    y0 = *std::min_element(st.y().begin(), st.y().end()) - pad;
    y1 = *std::max_element(st.y().begin(), st.y().end()) + pad;
    // Whole cells.
    x1 = x0 + std::max(1.0, std::round((x1 - x0) / h)) * h;
    y1 = y0 + std::max(1.0, std::round((y1 - y0) / h)) * h;
    medium["grains"] = prep.grains();
    medium["void_ratio"] = prep.void_ratio();
    medium["size_m"] = {x1 - x0, y1 - y0};
    medium["hydraulic_radius_multiplier"] = c.lbm.hydraulic_radius_multiplier;
  }
  const double kc = kozeny_carman_permeability(porosity, diameter);
  if (!array) {
    reference = kc;
    reference_name = "Kozeny-Carman";
  }
  summary["medium"] = medium;

  // ---- the fluid
  v1::LbmConfig cfg = lbm_config_base(c);
  cfg.mutable_domain()->set_x_min(x0);
  cfg.mutable_domain()->set_y_min(y0);
  cfg.mutable_domain()->set_x_max(x1);
  cfg.mutable_domain()->set_y_max(y1);
  cfg.set_periodic_x(array || along_x);
  cfg.set_periodic_y(array || !along_x);
  if (!array) {
    if (along_x) {
      cfg.add_walls(v1::SIDE_Y_MIN);
      cfg.add_walls(v1::SIDE_Y_MAX);
    } else {
      cfg.add_walls(v1::SIDE_X_MIN);
      cfg.add_walls(v1::SIDE_X_MAX);
    }
  }
  if (along_x) cfg.mutable_body_force_n_m3()->set_x(G);
  else cfg.mutable_body_force_n_m3()->set_y(G);
  // The fastest pore velocity is a few times the mean pore velocity q / n.
  cfg.set_expected_velocity_m_s(3 * reference * G / (mu * porosity));
  cfg.set_characteristic_length_m(diameter);
  const v1::ConfigureReply lconf = lbm.configure(cfg);
  spdlog::info("permeability: porosity {:.4f}, lattice {} x {}, h = {:.4g} m, tau = {}, dt_lb = {:.4e} s, "
               "G = {:.4g} Pa/m, {} estimate {:.4e} m2",
               porosity, lconf.nx(), lconf.ny(), h, c.lbm.tau, lconf.dt_s(), G, reference_name, reference);

  const v1::DemCoupled coupled = dem.couple(lbm.endpoint(), lconf.dt_s(), options.exchange_timeout);
  json numerics = coupled_numerics(c, lconf, coupled, dt_dem0);
  summary["numerics"] = numerics;

  // ---- to the steady state
  CsvWriter conv(folder.path("convergence.csv"),
                 {"step", "time", "superficial_velocity", "permeability", "fluid_mass", "max_mach"});
  CsvWriter timeseries(folder.path("timeseries.csv"), timeseries_columns());
  CsvWriter events(folder.path("events.csv"), events_columns());
  // The grains do not move: one particle snapshot. The flow every
  // output.snapshot_every LBM steps (at the first check past each) and at
  // the steady state.
  ParticleSnapshots particle_snaps(folder, c.output.snapshot_every);
  FluidSnapshots fluid_snaps(folder, c.output.snapshot_every);
  if (particle_snaps.enabled()) {
    v1::DemState outlines;
    dem.state(outlines, /*outlines=*/true);
    particle_snaps.write(outlines);
  }
  Progress progress(options.terminal, options.log_interval_s);
  v1::FieldReply field;
  double q = 0, q_prev = 0, change = 1, max_mach = 0, lattice_porosity = 0;
  std::uint64_t steps = 0;
  bool steady = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (steps < options.max_steps) {
    const std::uint64_t k = std::min<std::uint64_t>(options.check_every, options.max_steps - steps);
    const v1::DemStatus st = dem.run_coupled(k * coupled.sub_steps(), v1::DemLoad{}, /*frozen=*/true);
    steps += k;
    max_mach = std::max(max_mach, st.max_mach());
    lbm.field(field);
    const auto& u = along_x ? field.ux_m_s() : field.uy_m_s();
    double sum = 0, solid = 0;
    for (double v : u) sum += v;
    for (double g : field.solid_fraction()) solid += g;
    q = sum / static_cast<double>(u.size());
    lattice_porosity = 1 - solid / static_cast<double>(field.solid_fraction_size());
    const double perm = mu * q / G;
    conv.row({static_cast<double>(steps), field.time_s(), q, perm, st.fluid_mass_kg(), st.max_mach()});
    TimeseriesRow row;
    // The grains are held still: no DEM cycles pass; the LBM step stands in.
    row.set("cycle", static_cast<double>(st.lbm_step()))
        .set("time", field.time_s())
        .set("max_mach", st.max_mach())
        .set("fluid_mass", st.fluid_mass_kg());
    timeseries.row(row.values());
    if (fluid_snaps.due(st.lbm_step())) fluid_snaps.write(field, st.lbm_step());
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.update(fmt::format("permeability: step {}, q = {:.5e} m/s, K = {:.5e} m2, change {:.2e}, {:.0f} steps/s",
                                steps, q, perm, change,
                                static_cast<double>(steps) / std::max(elapsed, 1e-9)));
    if (max_mach > 0.1) throw RunError("the Mach number reached " + format_number(max_mach) + ": lower the pressure gradient");
    change = q_prev != 0 && q != 0 ? std::fabs(q - q_prev) / std::fabs(q) : 1.0;
    if (change <= options.tolerance) {
      steady = true;
      if (fluid_snaps.due(st.lbm_step(), /*last=*/true)) fluid_snaps.write(field, st.lbm_step());
      break;
    }
    q_prev = q;
  }
  progress.done();
  if (!steady) {
    throw RunError("no steady state within " + std::to_string(options.max_steps) + " LBM steps (q changed by " +
                   format_number(change) + " of itself over the last " + std::to_string(options.check_every) +
                   " steps)");
  }
  const double perm = mu * q / G;
  const double d_pore = diameter * porosity / (1 - porosity);  // hydraulic diameter of the pores (Carman)
  summary["permeability"] = perm;
  summary["porosity"] = porosity;
  summary["kozeny_carman"] = kc;
  summary["lattice_porosity"] = lattice_porosity;
  summary["superficial_velocity_m_s"] = q;
  summary["ratio_to_reference"] = perm / reference;
  summary["reference"] = reference_name;
  summary["reynolds_pore"] = c.lbm.density_kg_m3 * (q / porosity) * d_pore / mu;
  summary["steps"] = steps;
  summary["numerics"]["max_mach"] = max_mach;
  spdlog::info("permeability {:.5e} m2 at porosity {:.4f} (lattice {:.4f}): {:.4f} x {} ({:.4e}), Kozeny-Carman "
               "{:.4e}; {} steps",
               perm, porosity, lattice_porosity, perm / reference, reference_name, reference, kc, steps);
}

}  // namespace bdl::orchestrator
