#include "bdl/orchestrator/poiseuille.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/orchestrator/progress.hpp"
#include "bdl/orchestrator/recording.hpp"

namespace bdl::orchestrator {

namespace v1 = bdl::v1;
using json = nlohmann::ordered_json;

PoiseuilleAnalytic PoiseuilleAnalytic::of(const Case& c) {
  const PoiseuilleParams p = c.poiseuille.value_or(PoiseuilleParams{});
  PoiseuilleAnalytic a;
  a.gradient_pa_m = p.pressure_difference_pa / p.length_m;
  a.viscosity_pa_s = c.lbm.density_kg_m3 * c.lbm.viscosity_m2_s;
  a.width_m = p.width_m;
  return a;
}

v1::LbmConfig poiseuille_lbm_config(const Case& c) {
  const PoiseuilleParams p = c.poiseuille.value_or(PoiseuilleParams{});
  const double h = c.lbm.spacing_m;
  const double a = p.width_m;
  const double L = p.length_m;
  v1::LbmConfig cfg = lbm_config_base(c);
  auto* d = cfg.mutable_domain();
  const bool pressure = p.drive == ChannelDrive::pressure;
  // Pressure lines sit on the first and last columns, whose centres are L
  // apart; a body-force channel is periodic and L long.
  d->set_x_min(pressure ? -0.5 * h : 0.0);
  d->set_x_max(pressure ? L + 0.5 * h : L);
  d->set_y_min(0.0);
  d->set_y_max(a);
  cfg.add_walls(v1::SIDE_Y_MIN);
  cfg.add_walls(v1::SIDE_Y_MAX);
  cfg.set_periodic_x(!pressure);
  cfg.set_periodic_y(false);
  if (pressure) {
    auto add_region = [&](const char* name, double x_centre, double pa) {
      auto* r = cfg.add_pressure_regions();
      r->set_name(name);
      r->set_kind(v1::PressureRegion::KIND_RECT);
      r->mutable_box()->set_x_min(x_centre - 0.5 * h);
      r->mutable_box()->set_x_max(x_centre + 0.5 * h);
      r->mutable_box()->set_y_min(0.0);
      r->mutable_box()->set_y_max(a);
      r->set_pressure_pa(pa);
    };
    add_region("inlet", 0.0, p.pressure_difference_pa);
    add_region("outlet", L, 0.0);
  } else {
    cfg.mutable_body_force_n_m3()->set_x(p.pressure_difference_pa / L);
  }
  cfg.set_expected_velocity_m_s(PoiseuilleAnalytic::of(c).u_max());
  cfg.set_characteristic_length_m(a);
  return cfg;
}

std::vector<ProfileSample> extract_profile(const v1::FieldReply& f, double x_m,
                                           const PoiseuilleAnalytic& analytic) {
  const std::size_t nx = f.nx(), ny = f.ny();
  const double h = f.spacing_m();
  if (nx == 0 || ny == 0 || !(h > 0)) throw RunError("the field reply is empty");
  const std::size_t cells = nx * ny;
  if (static_cast<std::size_t>(f.ux_m_s_size()) != cells) {
    throw RunError("the field reply has " + std::to_string(f.ux_m_s_size()) + " x-velocities for " +
                   std::to_string(nx) + " x " + std::to_string(ny) + " cells");
  }
  // Fractional column index of x: cell i is centred at origin + (i + 1/2) h.
  const double s = (x_m - f.origin_m().x()) / h - 0.5;
  std::vector<std::size_t> cols;
  const double rounded = std::round(s);
  if (std::fabs(s - rounded) < 0.5 - 1e-9 || nx == 1) {
    cols.push_back(static_cast<std::size_t>(std::clamp(rounded, 0.0, static_cast<double>(nx - 1))));
  } else {  // half-way between two columns: their mean
    const double lo = std::floor(s);
    cols.push_back(static_cast<std::size_t>(std::clamp(lo, 0.0, static_cast<double>(nx - 1))));
    cols.push_back(static_cast<std::size_t>(std::clamp(lo + 1, 0.0, static_cast<double>(nx - 1))));
  }
  std::vector<ProfileSample> out(ny);
  for (std::size_t j = 0; j < ny; ++j) {
    double u = 0;
    for (std::size_t i : cols) u += f.ux_m_s(static_cast<int>(i + nx * j));
    u /= static_cast<double>(cols.size());
    const double y = f.origin_m().y() + (static_cast<double>(j) + 0.5) * h;
    out[j] = ProfileSample{y, u, analytic.u(y)};
  }
  return out;
}

double quadratic_at(const std::vector<ProfileSample>& p, double y) {
  if (p.size() < 3) throw RunError("a centreline fit needs at least three cells across the channel");
  std::vector<std::size_t> idx(p.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  // Nearest first; equally near cells keep their order (the lower one first).
  const double tol = 1e-9 * std::fabs(p.back().y_m - p.front().y_m);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return std::fabs(p[a].y_m - y) < std::fabs(p[b].y_m - y) - tol;
  });
  double value = 0;
  for (int k = 0; k < 3; ++k) {  // Lagrange form
    const auto& pk = p[idx[k]];
    double w = 1;
    for (int m = 0; m < 3; ++m) {
      if (m == k) continue;
      const auto& pm = p[idx[m]];
      w *= (y - pm.y_m) / (pk.y_m - pm.y_m);
    }
    value += w * pk.u_numeric_m_s;
  }
  return value;
}

ProfileStats profile_stats(const std::vector<ProfileSample>& p, const PoiseuilleAnalytic& analytic) {
  ProfileStats s;
  s.u_max_analytic = analytic.u_max();
  s.u_max_numeric = quadratic_at(p, 0.5 * analytic.width_m);
  s.relative_error_u_max = std::fabs(s.u_max_numeric - s.u_max_analytic) / s.u_max_analytic;
  double num = 0, den = 0;
  for (const auto& q : p) {
    num += (q.u_numeric_m_s - q.u_analytic_m_s) * (q.u_numeric_m_s - q.u_analytic_m_s);
    den += q.u_analytic_m_s * q.u_analytic_m_s;
  }
  s.l2_error_profile = den > 0 ? std::sqrt(num / den) : std::numeric_limits<double>::quiet_NaN();
  return s;
}

namespace {

std::string sci(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*e", digits, v);
  return buf;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

void run_poiseuille(const Case& c, LbmLink& lbm, const RunFolder& folder, json& summary,
                    const PoiseuilleRunOptions& options) {
  const PoiseuilleParams p = c.poiseuille.value_or(PoiseuilleParams{});
  const auto analytic = PoiseuilleAnalytic::of(c);
  const double h = c.lbm.spacing_m;

  const auto cfg = poiseuille_lbm_config(c);
  const v1::ConfigureReply conf = lbm.configure(cfg);
  json numerics;
  numerics["h_m"] = h;
  numerics["dt_lb_s"] = conf.dt_s();
  numerics["lattice_speed_m_s"] = conf.lattice_speed_m_s();
  numerics["tau"] = c.lbm.tau;
  numerics["collision"] = std::string(to_string(c.lbm.collision));
  numerics["nx"] = conf.nx();
  numerics["ny"] = conf.ny();
  numerics["expected_mach"] = conf.expected_mach();
  numerics["max_mach"] = nullptr;
  numerics["reynolds"] = conf.reynolds();
  numerics["dt_dem_s"] = nullptr;
  numerics["n_sub"] = nullptr;
  summary["numerics"] = numerics;
  spdlog::info("lattice {} x {}, h = {} m, dt_lb = {} s, c = {} m/s, expected Ma = {}, Re = {}", conf.nx(),
               conf.ny(), h, sci(conf.dt_s(), 4), sci(conf.lattice_speed_m_s(), 4), sci(conf.expected_mach(), 3),
               sci(conf.reynolds(), 3));
  spdlog::info("analytic u_max = {} m/s; running to a relative change below {} per step (at most {} steps)",
               sci(analytic.u_max(), 6), sci(p.tolerance, 1), p.max_steps);

  CsvWriter timeseries(folder.path("timeseries.csv"), timeseries_columns());
  CsvWriter events(folder.path("events.csv"), events_columns());
  (void)events;  // no grains, no bonds: the header only
  FluidSnapshots snapshots(folder, c.output.snapshot_every);

  const std::uint64_t max_steps = static_cast<std::uint64_t>(p.max_steps);
  const std::uint64_t every = static_cast<std::uint64_t>(c.output.every);
  const std::uint64_t snap_every = static_cast<std::uint64_t>(c.output.snapshot_every);
  v1::FieldReply field;

  Progress progress(options.terminal, options.log_interval_s);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t step = 0;
  std::uint64_t chunk = 100;
  v1::FluidStatus st;
  double prev_change = -1;
  std::uint64_t prev_step = 0;
  bool steady = false;
  auto write_row = [&] {
    TimeseriesRow row;
    row.set("cycle", static_cast<double>(step))
        .set("time", st.time_s())
        .set("pressure_difference", p.pressure_difference_pa)
        .set("max_mach", st.max_mach());
    timeseries.row(row.values());
  };
  while (true) {
    std::uint64_t n = std::min<std::uint64_t>(chunk, max_steps - step);
    n = std::min<std::uint64_t>(n, (step / every + 1) * every - step);
    if (snap_every > 0) n = std::min<std::uint64_t>(n, (step / snap_every + 1) * snap_every - step);
    st = lbm.advance(static_cast<std::uint32_t>(n));
    step += n;
    if (st.step() != step) {
      throw RunError("lbm_server reports step " + std::to_string(st.step()) + " after " + std::to_string(step) +
                     " steps were asked for");
    }
    if (!std::isfinite(st.relative_change()) || !std::isfinite(st.max_mach())) {
      throw RunError("the flow diverged at step " + std::to_string(step) + " (velocity not finite)");
    }
    summary["steps"] = step;
    summary["numerics"]["max_mach"] = st.max_mach();
    if (step % every == 0) write_row();
    // The chunks stop at every multiple of snapshot_every: a snapshot there.
    if (snap_every > 0 && step % snap_every == 0) {
      lbm.field(field);
      snapshots.write(field, step);
    }
    steady = st.relative_change() < p.tolerance && st.max_mach() > 0;
    if (steady || step >= max_steps) break;

    // Estimate: the change decays about exponentially towards the tolerance.
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = elapsed > 0 ? static_cast<double>(step) / elapsed : 0;
    std::string eta;
    if (prev_change > 0 && st.relative_change() > 0 && st.relative_change() < prev_change && rate > 0) {
      const double k = std::log(prev_change / st.relative_change()) / static_cast<double>(step - prev_step);
      const double left = std::log(st.relative_change() / p.tolerance) / k;
      eta = ", about " + format_duration(std::min(left, static_cast<double>(max_steps - step)) / rate) + " left";
    }
    progress.update("poiseuille: step " + std::to_string(step) + ", relative change " +
                    sci(st.relative_change()) + " (target " + sci(p.tolerance, 0) + "), " +
                    fixed(rate, 0) + " steps/s" + eta);
    prev_change = st.relative_change();
    prev_step = step;
    chunk = std::min<std::uint64_t>(chunk * 2, 2000);
  }
  progress.done();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["time_s"] = st.time_s();
  summary["relative_change"] = st.relative_change();
  if (!steady) {
    throw RunError("did not reach steady state within " + std::to_string(max_steps) +
                   " steps (relative change " + sci(st.relative_change()) + ", tolerance " + sci(p.tolerance, 1) +
                   "; raise poiseuille.max_steps)");
  }
  spdlog::info("steady after {} steps ({} s simulated, {} wall, relative change {})", step, fixed(st.time_s(), 2),
               format_duration(elapsed), sci(st.relative_change()));
  if (step % every != 0) write_row();

  lbm.field(field);
  if (field.nx() != conf.nx() || field.ny() != conf.ny()) {
    throw RunError("the field is " + std::to_string(field.nx()) + " x " + std::to_string(field.ny()) +
                   ", the lattice " + std::to_string(conf.nx()) + " x " + std::to_string(conf.ny()));
  }
  if (snapshots.due(field.step(), /*last=*/true)) snapshots.write(field, field.step());

  const auto profile = extract_profile(field, 0.5 * p.length_m, analytic);
  {
    std::ostringstream csv;
    csv << "y,u_numeric,u_analytic\n";
    for (const auto& q : profile) {
      csv << format_number(q.y_m) << ',' << format_number(q.u_numeric_m_s) << ',' << format_number(q.u_analytic_m_s)
          << '\n';
    }
    folder.write_file("profile.csv", csv.str());
  }
  const auto stats = profile_stats(profile, analytic);
  summary["u_max_numeric"] = stats.u_max_numeric;
  summary["u_max_analytic"] = stats.u_max_analytic;
  summary["relative_error_u_max"] = stats.relative_error_u_max;
  summary["l2_error_profile"] = stats.l2_error_profile;
  spdlog::info("u_max numeric {} m/s, analytic {} m/s: relative error {} %, profile L2 error {} %",
               sci(stats.u_max_numeric, 6), sci(stats.u_max_analytic, 6), fixed(100 * stats.relative_error_u_max, 3),
               fixed(100 * stats.l2_error_profile, 3));
}

}  // namespace bdl::orchestrator
