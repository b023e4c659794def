#include "bdl/orchestrator/sedimentation.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "bdl/orchestrator/biaxial.hpp"  // dem_config_of
#include "bdl/orchestrator/dem_link.hpp"
#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/orchestrator/progress.hpp"
#include "bdl/orchestrator/recording.hpp"

namespace bdl::orchestrator {

namespace v1 = bdl::v1;
using json = nlohmann::ordered_json;

SettlingResult settling_of(const std::vector<TrajectorySample>& samples) {
  if (samples.empty()) throw std::invalid_argument("settling_of: no trajectory samples");
  SettlingResult r;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    // The speed, not |vy|: DESIGN.md asks for the magnitude, and gravity may
    // be given at an angle.
    const double v = std::hypot(samples[k].vx, samples[k].vy);
    if (v > r.terminal_velocity) {
      r.terminal_velocity = v;
      r.index = k;
    }
  }
  for (const auto& s : samples) {
    if (std::hypot(s.vx, s.vy) >= 0.99 * r.terminal_velocity) {
      r.time_to_terminal = s.time;
      break;
    }
  }
  return r;
}

double expected_settling_speed(const Case& c) {
  const double d = c.dem.particles.diameter.max_m;
  const double g = std::hypot(c.sedimentation->gravity_m_s2[0], c.sedimentation->gravity_m_s2[1]);
  const double excess = std::fabs(c.dem.density_kg_m3 / c.lbm.density_kg_m3 - 1.0);
  // (rho_p - rho_f) g pi d^2 / 4 = 1/2 rho_f U^2 d C_D with C_D = 2.
  return std::sqrt(excess * g * std::numbers::pi * d / 4.0);
}

v1::LbmConfig sedimentation_lbm_config(const Case& c) {
  const auto& s = c.sedimentation.value();
  v1::LbmConfig cfg = lbm_config_base(c);
  auto* d = cfg.mutable_domain();
  d->set_x_min(0.0);
  d->set_y_min(0.0);
  d->set_x_max(s.container_m[0]);
  d->set_y_max(s.container_m[1]);
  for (auto side : {v1::SIDE_X_MIN, v1::SIDE_X_MAX, v1::SIDE_Y_MIN, v1::SIDE_Y_MAX}) cfg.add_walls(side);
  cfg.set_expected_velocity_m_s(expected_settling_speed(c));
  cfg.set_characteristic_length_m(c.dem.particles.diameter.max_m);
  return cfg;
}

namespace {

v1::DemPrepare layout_of(const Case& c) {
  const auto& s = c.sedimentation.value();
  v1::DemPrepare p;
  auto* l = p.mutable_layout();
  l->add_x(s.start_m[0]);
  l->add_y(s.start_m[1]);
  l->add_angle(0.0);
  l->add_diameter_m(c.dem.particles.diameter.max_m);
  auto* box = l->mutable_container();
  box->set_x_min(0.0);
  box->set_y_min(0.0);
  box->set_x_max(s.container_m[0]);
  box->set_y_max(s.container_m[1]);
  return p;
}

}  // namespace

void run_sedimentation(const Case& c, LbmLink& lbm, DemLink& dem, const RunFolder& folder, json& summary,
                       const CoupledRunOptions& options) {
  const auto& sp = c.sedimentation.value();
  const double duration = sp.duration_s.value();
  const double d = c.dem.particles.diameter.max_m;

  const v1::ConfigureReply lconf = lbm.configure(sedimentation_lbm_config(c));
  spdlog::info("lattice {} x {}, h = {:.4g} m, tau = {}, dt_lb = {:.4e} s, c = {:.4g} m/s, expected Ma = {:.3f}, "
               "Re = {:.3g} (estimate)",
               lconf.nx(), lconf.ny(), c.lbm.spacing_m, c.lbm.tau, lconf.dt_s(), lconf.lattice_speed_m_s(),
               lconf.expected_mach(), lconf.reynolds());

  v1::DemConfig dcfg = dem_config_of(c);
  dcfg.mutable_gravity_m_s2()->set_x(sp.gravity_m_s2[0]);
  dcfg.mutable_gravity_m_s2()->set_y(sp.gravity_m_s2[1]);
  dcfg.set_fluid_density_kg_m3(c.lbm.density_kg_m3);
  dem.configure(dcfg);
  const v1::DemPrepared prep = dem.prepare(layout_of(c));
  const v1::DemCoupled coupled = dem.couple(lbm.endpoint(), lconf.dt_s(), options.exchange_timeout);
  const std::uint32_t n_sub = coupled.sub_steps();
  spdlog::info("grain of {} m at ({}, {}) m; dt_dem0 = {:.4e} s, n_sub = {}, dt_dem = {:.4e} s", d, sp.start_m[0],
               sp.start_m[1], prep.dt_dem0_s(), n_sub, coupled.dt_dem_s());

  json numerics = coupled_numerics(c, lconf, coupled, prep.dt_dem0_s());
  numerics["cells_per_diameter"] = d / c.lbm.spacing_m;
  summary["numerics"] = numerics;

  const auto exchanges_total = static_cast<std::uint64_t>(std::ceil(duration / lconf.dt_s() - 1e-9));
  const std::uint64_t every =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(c.output.every) / std::max<std::uint32_t>(n_sub, 1));
  CsvWriter trajectory(folder.path("trajectory.csv"), {"time", "x", "y", "vx", "vy", "omega"});
  CsvWriter timeseries(folder.path("timeseries.csv"), timeseries_columns());
  CsvWriter events(folder.path("events.csv"), events_columns());

  // The grain and the flow around it, at cycle 0, every output.snapshot_every
  // cycles (at the first row past each) and at the end.
  ParticleSnapshots particle_snaps(folder, c.output.snapshot_every);
  FluidSnapshots fluid_snaps(folder, c.output.snapshot_every);
  v1::DemState outlines;
  v1::FieldReply field;
  const auto snapshot = [&](std::uint64_t cycle, bool last) {
    if (particle_snaps.due(cycle, last)) {
      dem.state(outlines, /*outlines=*/true);
      particle_snaps.write(outlines);
    }
    if (fluid_snaps.due(cycle, last)) {
      lbm.field(field);
      fluid_snaps.write(field, cycle);
    }
  };

  std::vector<TrajectorySample> samples;
  v1::DemState state;
  dem.state(state);
  const auto record = [&](const v1::DemState& st, const v1::DemStatus* status) {
    if (st.x_size() != 1) throw RunError("dem_adapter reports " + std::to_string(st.x_size()) + " grains, expected 1");
    TrajectorySample s{st.time_s(), st.x(0), st.y(0), st.vx(0), st.vy(0), st.omega(0)};
    samples.push_back(s);
    trajectory.row({s.time, s.x, s.y, s.vx, s.vy, s.omega});
    TimeseriesRow row;
    row.set("cycle", static_cast<double>(st.cycle())).set("time", st.time_s());
    if (status) {
      row.set("max_mach", status->max_mach())
          .set("kinetic_energy", status->kinetic_energy_j())
          .set("fluid_mass", status->fluid_mass_kg());
    }
    timeseries.row(row.values());
  };
  record(state, nullptr);
  snapshot(state.cycle(), false);

  Progress progress(options.terminal, options.log_interval_s);
  const auto t0 = std::chrono::steady_clock::now();
  double max_mach = 0;
  v1::DemStatus st;
  for (std::uint64_t done = 0; done < exchanges_total;) {
    const std::uint64_t k = std::min(every, exchanges_total - done);
    st = dem.run_coupled(k * n_sub, v1::DemLoad{});
    done += k;
    max_mach = std::max(max_mach, st.max_mach());
    dem.state(state);
    record(state, &st);
    snapshot(state.cycle(), done == exchanges_total);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = static_cast<double>(done) / std::max(elapsed, 1e-9);
    progress.update(fmt::format("sedimentation: t = {:.4f} of {:.4g} s, y = {:.3f} mm, vy = {:.4f} m/s, "
                                "{:.0f} exchanges/s, {} left",
                                state.time_s(), duration, 1e3 * state.y(0), state.vy(0), rate,
                                format_duration(static_cast<double>(exchanges_total - done) / std::max(rate, 1e-9))));
    if (max_mach > 0.1) {
      throw RunError("the Mach number reached " + format_number(max_mach) +
                     " (above 0.1): refine lbm.spacing or raise lbm.tau");
    }
  }
  progress.done();

  const SettlingResult r = settling_of(samples);
  const double mu = c.lbm.density_kg_m3 * c.lbm.viscosity_m2_s;
  const double re = c.dem.density_kg_m3 * r.terminal_velocity * d / mu;
  summary["terminal_velocity"] = r.terminal_velocity;
  summary["time_to_terminal"] = r.time_to_terminal;
  summary["reynolds_terminal"] = re;
  summary["time_of_terminal"] = samples[r.index].time;
  summary["final_position"] = {samples.back().x, samples.back().y};
  summary["numerics"]["max_mach"] = max_mach;
  summary["numerics"]["exchanges"] = st.exchanges();
  summary["timing"] = {{"lbm_s", st.lbm_wall_s()}, {"dem_s", st.dem_wall_s()}, {"messaging_s", st.messaging_wall_s()}};
  spdlog::info("terminal velocity {:.5g} m/s (reached 99 % at t = {:.4g} s), Re = {:.4g}; wall time: LBM {:.2f} s, "
               "DEM {:.2f} s, messaging {:.2f} s",
               r.terminal_velocity, r.time_to_terminal, re, st.lbm_wall_s(), st.dem_wall_s(),
               st.messaging_wall_s());
}

}  // namespace bdl::orchestrator
