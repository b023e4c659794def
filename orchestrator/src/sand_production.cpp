#include "bdl/orchestrator/sand_production.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "bdl/orchestrator/biaxial.hpp"  // dem_config_of
#include "bdl/orchestrator/commands.hpp"  // version, build_id
#include "bdl/orchestrator/dem_link.hpp"
#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/orchestrator/progress.hpp"
#include "bdl/orchestrator/recording.hpp"
#include "bdl/protocol/archive.hpp"
#include "cli_util.hpp"  // read_file

namespace bdl::orchestrator {

namespace v1 = bdl::v1;
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::string sanding_type(const std::vector<std::uint64_t>& per_segment) {
  const auto with = static_cast<std::size_t>(
      std::count_if(per_segment.begin(), per_segment.end(), [](std::uint64_t n) { return n > 0; }));
  if (with == 0) return "none";
  if (with == 1) return "transient";
  if (with < per_segment.size()) return "semi-continuous";
  return "continuous";
}

v1::LbmConfig ring_lbm_config(const Case& c, double radius, double cavity_radius) {
  v1::LbmConfig cfg = lbm_config_base(c);
  const double frame = radius + 2e-3;
  const double half = frame + 3e-3;
  const double h = c.lbm.spacing_m;
  // Whole cells, symmetric about the ring's centre.
  const double cells = std::ceil(half / h);
  auto* d = cfg.mutable_domain();
  d->set_x_min(-cells * h);
  d->set_y_min(-cells * h);
  d->set_x_max(cells * h);
  d->set_y_max(cells * h);
  auto* outer = cfg.add_pressure_regions();
  outer->set_name("outer");
  outer->set_kind(v1::PressureRegion::KIND_FRAME);
  outer->mutable_box()->set_x_min(-frame);
  outer->mutable_box()->set_y_min(-frame);
  outer->mutable_box()->set_x_max(frame);
  outer->mutable_box()->set_y_max(frame);
  outer->set_pressure_pa(0);
  const double inner_half = 0.9 * cavity_radius / std::sqrt(2.0);
  auto* inner = cfg.add_pressure_regions();
  inner->set_name("inner");
  inner->set_kind(v1::PressureRegion::KIND_RECT);
  inner->mutable_box()->set_x_min(-inner_half);
  inner->mutable_box()->set_y_min(-inner_half);
  inner->mutable_box()->set_x_max(inner_half);
  inner->mutable_box()->set_y_max(inner_half);
  inner->set_pressure_pa(0);
  // For the Mach check: the study's pressures drive pore velocities of a few
  // cm/s at most; the run checks the measured Mach number every row.
  cfg.set_expected_velocity_m_s(0.05);
  cfg.set_characteristic_length_m(0.5 * (c.dem.particles.diameter.min_m + c.dem.particles.diameter.max_m));
  return cfg;
}

namespace {

constexpr std::uint64_t kErodeEvery = 500;  // DEM cycles between erosion checks
// Past this the lattice cannot carry the flow. dem_adapter ends a request at
// the first exchange past it, so the run records the state it was passed in.
constexpr double kMachLimit = 0.3;

struct StageRecord {
  double stress = 0;
  std::uint64_t produced = 0;
  std::vector<std::uint64_t> per_segment;
  double mean_stress = 0, relaxation = 0;
  // Mean distances of the bonds broken so far in tension and in shear; empty
  // until the first break of the kind (a 0 would read as a break at the centre).
  std::optional<double> r_tensile, r_shear;
  // Largest relative fluid mass drift over a segment's second half; empty when
  // no segment of the stage ran into its second half (a stage cut short).
  std::optional<double> mass_drift;
  std::string type;
  // Grain-cycles in which the boundary speed limit left a boundary grain
  // unloaded (with dem.specimen.boundary_speed_limit only).
  std::uint64_t unloaded = 0;
};

// run.json's layout; a resume refuses others. Format 1 (checkpoints at the
// ends of stages only) is read as a checkpoint with no segment of the next
// stage run.
constexpr int kCheckpointFormat = 2;

json pvd_json(const PvdCollection::Entries& entries) {
  json j = json::array();
  for (const auto& [t, file] : entries) j.push_back({t, file});
  return j;
}

PvdCollection::Entries pvd_entries(const json& j) {
  PvdCollection::Entries out;
  for (const auto& e : j) out.emplace_back(e.at(0).get<double>(), e.at(1).get<std::string>());
  return out;
}

json read_checkpoint(const std::string& dir) {
  const std::string path = (fs::path(dir) / "run.json").string();
  const auto text = read_file(path);
  if (!text) throw RunError("cannot read " + path);
  json j;
  try {
    j = json::parse(*text);
  } catch (const json::exception& e) {
    throw RunError(path + " is damaged: " + e.what());
  }
  const int format = j.value("format", 0);
  if (format != kCheckpointFormat && format != 1)
    throw RunError(path + " is not a checkpoint this version reads (format " + std::to_string(j.value("format", 0)) +
                   ")");
  return j;
}

}  // namespace

std::uint64_t LoadRamp::max_chunk() const {
  if (left_ == 0) return std::numeric_limits<std::uint64_t>::max();
  return std::min(std::max<std::uint64_t>(1, total_ / 10), left_);
}

double LoadRamp::advance(std::uint64_t chunk) {
  if (total_ == 0) return to_;
  left_ -= std::min(chunk, left_);
  const double f = 1.0 - static_cast<double>(left_) / static_cast<double>(total_);
  return from_ + f * (to_ - from_);
}

std::string case_fingerprint(Case c) {
  c.dem.threads = 1;
  c.lbm.threads = 1;
  c.output.dir.clear();
  return emit_case_yaml(c);
}

std::optional<std::string> checkpoint_dir(const RunFolder& folder) {
  // run.json is written last, after both servers have renamed their files
  // into place: a folder that has it is whole. Of those, the latest (a run
  // killed between writing checkpoint.new/ and swapping it in has two).
  std::optional<std::string> best;
  std::uint64_t best_cycle = 0;
  for (const char* name : {"checkpoint", "checkpoint.new", "checkpoint.old"}) {
    const fs::path d = folder.path(name);
    std::error_code ec;
    if (!fs::exists(d / "run.json", ec) || !fs::exists(d / "dem.state", ec) || !fs::exists(d / "lbm.state", ec))
      continue;
    const auto text = read_file((d / "run.json").string());
    const json j = text ? json::parse(*text, nullptr, /*allow_exceptions=*/false) : json();
    if (!j.is_object() || !j.contains("cycle") || !j["cycle"].is_number_unsigned()) continue;
    const auto cycle = j["cycle"].get<std::uint64_t>();
    if (!best || cycle > best_cycle) {
      best = d.string();
      best_cycle = cycle;
    }
  }
  return best;
}

void run_sand_production(const Case& c, LbmLink& lbm, DemLink& dem, const RunFolder& folder, json& summary,
                         const CoupledRunOptions& options) {
  const ScheduleParams& sch = c.schedule;
  const auto& cat = c.criteria.catastrophic;
  if (sch.pressure_ramp_pa.empty()) throw RunError("schedule.pressure_ramp is empty");
  const double cavity_r = 0.5 * c.dem.specimen.cavity_diameter_m;

  // ---- the specimen: prepared, or read back from the checkpoint
  const v1::DemConfigured conf = dem.configure(dem_config_of(c));
  json ck;             // the checkpoint's run.json (resume)
  std::string ck_dir;  // and its folder
  std::uint64_t after_drilling = 0;
  double radius_m = 0, dt_dem0 = 0;
  if (options.resume) {
    const auto d = checkpoint_dir(folder);
    if (!d)
      throw RunError("no checkpoint in " + folder.dir() +
                     " (one is written after every constant-pressure segment the run goes on from)");
    ck_dir = fs::absolute(*d).string();
    ck = read_checkpoint(ck_dir);
    if (ck.at("case").get<std::string>() != case_fingerprint(c))
      throw RunError(folder.path("case.yaml") + " is not the case the checkpoint was written for (only dem.threads "
                     "and lbm.threads may change)");
    if (ck.at("build").get<std::string>() != build_id())
      spdlog::warn("the checkpoint was written by build {}, this is {}: the run goes on, but not necessarily to the "
                   "digit as it would have",
                   ck.at("build").get<std::string>(), build_id());
    const v1::DemPrepared back = dem.load_state((fs::path(ck_dir) / "dem.state").string());
    after_drilling = ck.at("after_drilling").get<std::uint64_t>();
    radius_m = ck.at("radius_m").get<double>();
    dt_dem0 = back.dt_dem0_s();
    if (back.grains() != ck.at("grains_now").get<std::uint64_t>())
      throw RunError("dem_adapter read " + std::to_string(back.grains()) + " grains from the checkpoint, run.json says " +
                     std::to_string(ck.at("grains_now").get<std::uint64_t>()));
    // The summary as of the checkpoint; run_command's own keys (status, versions, wall time) stay this process's.
    for (const auto& [key, value] : ck.at("summary").items())
      if (key != "status" && key != "error" && key != "wall_time_s" && key != "versions") summary[key] = value;
    const auto segment_done = ck.value("next_segment", std::size_t{0});
    spdlog::info("resuming from {} after stage {} of {}{} (cycle {}): {} grains, {} produced", ck_dir,
                 ck.at("next_stage").get<std::size_t>(), c.schedule.confining_stress_pa.size(),
                 segment_done > 0 ? fmt::format(" and {} segments of the next", segment_done) : "",
                 ck.at("cycle").get<std::uint64_t>(), back.grains(), ck.at("produced_total").get<std::uint64_t>());
  } else {
    // Lattice settings the flow cannot run on (the Mach check) are refused
    // before the preparation's minutes, on the nominal ring; the lattice is
    // configured again around the ring the preparation gives.
    spdlog::info("checking the lattice on the nominal ring (radius {} m) before the preparation",
                 c.dem.specimen.outer_radius_m);
    lbm.configure(ring_lbm_config(c, c.dem.specimen.outer_radius_m, cavity_r));
    v1::DemPrepare p;
    p.mutable_ring()->set_outer_radius_m(c.dem.specimen.outer_radius_m);
    p.mutable_ring()->set_cavity_diameter_m(c.dem.specimen.cavity_diameter_m);
    p.mutable_ring()->set_balanced_load(c.dem.specimen.balanced_load);
    p.mutable_ring()->set_drill_loose(c.dem.specimen.drill_loose);
    p.mutable_compaction()->set_stress_pa(c.dem.specimen.compaction.stress_pa);
    p.mutable_compaction()->set_friction(c.dem.specimen.compaction.friction);
    p.mutable_compaction()->set_target_void_ratio(c.dem.specimen.compaction.target_void_ratio);
    if (const auto& d = c.dem.specimen.compaction.local_damping) p.mutable_compaction()->set_local_damping(*d);
    p.set_bond(c.dem.bond.has_value());
    p.set_drill(true);
    spdlog::info("preparing a ring of {} grains (compaction at {} Pa, target void ratio {}{}), cavity {} m", conf.grains(),
                 c.dem.specimen.compaction.stress_pa, c.dem.specimen.compaction.target_void_ratio,
                 c.dem.bond ? ", bonded" : ", unbonded", c.dem.specimen.cavity_diameter_m);
    const v1::DemPrepared prep = dem.prepare(p);
    after_drilling = prep.grains();
    radius_m = prep.radius_m();
    dt_dem0 = prep.dt_dem0_s();
    json specimen;
    specimen["grains_placed"] = conf.grains();
    specimen["grains_after_drilling"] = after_drilling;
    specimen["drilled"] = prep.drilled();
    specimen["cavity_diameter_m"] = c.dem.specimen.cavity_diameter_m;
    specimen["balanced_load"] = c.dem.specimen.balanced_load;
    specimen["drill_loose"] = c.dem.specimen.drill_loose;
    specimen["boundary_speed_limit_m_s"] =
        c.dem.specimen.boundary_speed_limit_m_s ? json(*c.dem.specimen.boundary_speed_limit_m_s) : json(nullptr);
    specimen["grains_drilled_loose"] = prep.drilled_loose();
    specimen["bond_model"] = c.dem.bond ? json(std::string(to_string(c.dem.bond->model))) : json(nullptr);
    specimen["bond_shear_law"] = c.dem.bond ? json(std::string(to_string(c.dem.bond->shear_law))) : json(nullptr);
    specimen["void_ratio"] = prep.void_ratio();
    specimen["void_ratio_within_tolerance"] = prep.within_tolerance();
    specimen["radius_m"] = prep.radius_m();
    specimen["outline"] = {{"reach_min_m", prep.outline_reach_min_m()},
                           {"reach_max_m", prep.outline_reach_max_m()},
                           {"fourfold", prep.outline_fourfold()}};
    specimen["bonds"] = prep.bonds();
    specimen["bonds_intact_after_drilling"] = prep.bonds_intact();
    specimen["preparation_cycles"] = prep.cycles();
    specimen["preparation_wall_time_s"] = prep.wall_time_s();
    summary["specimen"] = specimen;
    spdlog::info("ring: radius {:.4g} m (outer reach {:.4g}-{:.4g} m, diagonals over axes {:.3f}), void ratio {:.4f}, "
                 "{} grains after drilling ({} drilled), {} bonds, {:.1f} s",
                 prep.radius_m(), prep.outline_reach_min_m(), prep.outline_reach_max_m(), prep.outline_fourfold(),
                 prep.void_ratio(), after_drilling, prep.drilled(), prep.bonds(), prep.wall_time_s());
  }

  // ---- the fluid around it, and the coupling
  const v1::ConfigureReply lconf = lbm.configure(ring_lbm_config(c, radius_m, cavity_r));
  const v1::DemCoupled coupled = dem.couple(lbm.endpoint(), lconf.dt_s(), options.exchange_timeout);
  const std::uint32_t n_sub = coupled.sub_steps();
  if (options.resume) {
    if (n_sub != ck.at("n_sub").get<std::uint32_t>())
      throw RunError("the coupling gives n_sub = " + std::to_string(n_sub) + ", the checkpoint's run had " +
                     std::to_string(ck.at("n_sub").get<std::uint32_t>()));
    lbm.load_state((fs::path(ck_dir) / "lbm.state").string());
  } else {
    summary["numerics"] = coupled_numerics(c, lconf, coupled, dt_dem0);
  }
  spdlog::info("lattice {} x {}, h = {} m, tau = {}, dt_lb = {:.4e} s; n_sub = {}, dt_dem = {:.4e} s", lconf.nx(),
               lconf.ny(), c.lbm.spacing_m, c.lbm.tau, lconf.dt_s(), n_sub, coupled.dt_dem_s());
  if (c.dem.specimen.boundary_speed_limit_m_s)
    spdlog::info("boundary speed limit {} m/s (an extension): a boundary grain that its load drives and whose surface "
                 "moves faster is not loaded",
                 *c.dem.specimen.boundary_speed_limit_m_s);

  // A resumed run's files are cut back to the checkpoint: the rows after it
  // come again, from the same state.
  CsvWriter timeseries = options.resume ? CsvWriter::continuing(folder.path("timeseries.csv"), timeseries_columns(),
                                                                ck.at("timeseries_bytes").get<std::uint64_t>())
                                        : CsvWriter(folder.path("timeseries.csv"), timeseries_columns());
  CsvWriter events = options.resume ? CsvWriter::continuing(folder.path("events.csv"), events_columns(),
                                                            ck.at("events_bytes").get<std::uint64_t>())
                                    : CsvWriter(folder.path("events.csv"), events_columns());
  FluidSnapshots fluid(folder, c.output.snapshot_every);
  ParticleSnapshots particles(folder, c.output.snapshot_every);
  if (options.resume) {
    fluid.restore(ck.at("next_snapshot").get<std::uint64_t>(), pvd_entries(ck.at("fluid_pvd")));
    particles.restore(ck.at("particles_next").get<std::uint64_t>(), pvd_entries(ck.at("particles_pvd")));
  }
  v1::DemState snapshot;

  const std::size_t segments = sch.pressure_ramp_pa.size();
  const auto per_stage = static_cast<std::uint64_t>(sch.cycles_per_stage);
  const auto every = static_cast<std::uint64_t>(std::max<std::int64_t>(1, c.output.every));
  // The length of each stress and pressure ramp: one output interval unless
  // schedule.ramp_cycles says otherwise (so that a finer time series need not
  // change the loading).
  const std::uint64_t ramp = c.schedule.ramp_cycles ? static_cast<std::uint64_t>(*c.schedule.ramp_cycles) : every;
  const std::uint64_t total_cycles = per_stage * sch.confining_stress_pa.size();

  Progress progress(options.terminal, options.log_interval_s);
  const auto t0 = std::chrono::steady_clock::now();
  // The wall time of the sessions before a resume, for the time per million cycles.
  const double wall_before = options.resume ? ck.at("wall_s").get<double>() : 0.0;
  std::uint64_t produced_total = 0, done = 0;
  // DEM cycles as dem_adapter counts them (from the start of the
  // preparation); a coupled run rounds each request up to whole exchanges.
  std::uint64_t cycle_now = dem.status().cycle();
  double max_mach = 0;
  std::optional<double> initiation, catastrophic;
  json stages = json::array();  // stage_json of each completed stage
  v1::DemState state;
  v1::FieldReply field;
  std::vector<std::uint32_t> inside;

  // The summary as of now: a run that fails later keeps its finished stages.
  const bool limited = c.dem.specimen.boundary_speed_limit_m_s.has_value();
  const auto stage_json = [limited](const StageRecord& st) {
    json j;
    j["stress"] = st.stress;
    j["produced"] = st.produced;
    j["produced_per_segment"] = st.per_segment;
    j["mean_stress"] = st.mean_stress;
    j["stress_relaxation"] = st.relaxation;
    j["r_tensile"] = st.r_tensile ? json(*st.r_tensile) : json(nullptr);
    j["r_shear"] = st.r_shear ? json(*st.r_shear) : json(nullptr);
    j["sanding_type"] = st.type;
    j["fluid_mass_drift"] = st.mass_drift ? json(*st.mass_drift) : json(nullptr);
    if (limited) j["boundary_unloaded_grain_cycles"] = st.unloaded;
    return j;
  };
  // Grains in the ring as dem_adapter last counted them, less those removed since.
  std::uint64_t grains_now = after_drilling;
  // `ask_dem`: count the grains again (not after a signal, when the peers
  // may be gone or still busy with the interrupted request).
  const auto publish = [&](bool ask_dem = true) {
    summary["initiation_stress"] = initiation ? json(*initiation) : json(nullptr);
    summary["catastrophic_stress"] = catastrophic ? json(*catastrophic) : json(nullptr);
    summary["produced_total"] = produced_total;
    // Counted by dem_adapter, not derived: remaining + produced = after drilling.
    if (ask_dem) {
      dem.state(state);
      grains_now = static_cast<std::uint64_t>(state.id_size());
    }
    summary["grains_remaining"] = grains_now;
    summary["stages"] = stages;
  };
  // How far the run got, for a finished run and a failed or interrupted one.
  const auto record_totals = [&] {
    summary["cycles"] = done;
    summary["steps"] = cycle_now;  // DEM cycles so far, preparation included (as biaxial and ucs)
    summary["numerics"]["max_mach"] = max_mach;
    const double wall = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary["wall_time_per_million_cycles_s"] = done > 0 ? wall / (static_cast<double>(done) / 1e6) : 0.0;
  };
  double previous_sigma = c.dem.specimen.compaction.stress_pa;
  std::uint64_t last_row = 0;
  // The largest Mach number over the exchanges since the last row: a slip
  // that lasts tens of exchanges, between rows a thousand apart, would not
  // show in the last chunk's. Rows come right before checkpoints, so it
  // starts from 0 on a resume.
  double row_mach = 0;
  bool mach_warned = false;
  std::size_t first_stage = 0;
  // A checkpoint within a stage: the segments of it already run, and the
  // stage as it stood then (its counts, start and what was left of its ramp).
  std::size_t first_segment = 0;
  json in_progress;
  if (options.resume) {
    first_stage = ck.at("next_stage").get<std::size_t>();
    if (first_stage >= sch.confining_stress_pa.size())
      throw RunError("the checkpoint's run had no stage left (it was written after stage " +
                     std::to_string(first_stage) + " of " + std::to_string(sch.confining_stress_pa.size()) + ")");
    if (cycle_now != ck.at("cycle").get<std::uint64_t>())
      throw RunError("dem_adapter is at cycle " + std::to_string(cycle_now) + " after reading the checkpoint, run.json says " +
                     std::to_string(ck.at("cycle").get<std::uint64_t>()));
    produced_total = ck.at("produced_total").get<std::uint64_t>();
    done = ck.at("cycles").get<std::uint64_t>();
    max_mach = ck.at("max_mach").get<double>();
    if (!ck.at("initiation").is_null()) initiation = ck.at("initiation").get<double>();
    if (!ck.at("catastrophic").is_null()) catastrophic = ck.at("catastrophic").get<double>();
    stages = ck.at("stages");
    grains_now = ck.at("grains_now").get<std::uint64_t>();
    previous_sigma = ck.at("previous_sigma").get<double>();
    last_row = ck.at("last_row").get<std::uint64_t>();
    mach_warned = ck.at("mach_warned").get<bool>();
    first_segment = ck.value("next_segment", std::size_t{0});
    if (first_segment >= segments)
      throw RunError("the checkpoint was written after segment " + std::to_string(first_segment) + " of a stage, the "
                     "schedule has " + std::to_string(segments));
    if (first_segment > 0) in_progress = ck.at("stage_in_progress");
    summary["resumed"].push_back(
        {{"after_stage", first_stage}, {"segments_done", first_segment}, {"cycle", cycle_now}});
  }
  // The cycles run before this process started (a resume): the rate is this session's.
  const std::uint64_t done_before = done;
  // Both solvers' states and this loop's, after a completed segment
  // (sand_production.hpp, "Checkpoints").
  // `stage`: the stage in progress (null at a stage's end).
  const auto write_checkpoint = [&](std::size_t next_stage, std::size_t next_segment, const json& stage) {
    const auto w0 = std::chrono::steady_clock::now();
    const fs::path fresh = fs::absolute(folder.path("checkpoint.new"));
    fs::remove_all(fresh);
    fs::create_directories(fresh);
    dem.save_state((fresh / "dem.state").string());
    lbm.save_state((fresh / "lbm.state").string());
    json j;
    j["format"] = kCheckpointFormat;
    j["bdl"] = version();
    j["build"] = build_id();
    j["case"] = case_fingerprint(c);
    j["next_stage"] = next_stage;
    j["next_segment"] = next_segment;
    j["stage_in_progress"] = stage;
    j["cycle"] = cycle_now;
    j["cycles"] = done;
    j["n_sub"] = n_sub;
    j["after_drilling"] = after_drilling;
    j["radius_m"] = radius_m;
    j["grains_now"] = grains_now;
    j["produced_total"] = produced_total;
    j["next_snapshot"] = fluid.next_due();
    j["max_mach"] = max_mach;
    j["initiation"] = initiation ? json(*initiation) : json(nullptr);
    j["catastrophic"] = catastrophic ? json(*catastrophic) : json(nullptr);
    j["stages"] = stages;
    j["previous_sigma"] = previous_sigma;
    j["last_row"] = last_row;
    j["mach_warned"] = mach_warned;
    j["timeseries_bytes"] = timeseries.bytes();
    j["events_bytes"] = events.bytes();
    j["fluid_pvd"] = pvd_json(fluid.entries());
    j["particles_next"] = particles.next_due();
    j["particles_pvd"] = pvd_json(particles.entries());
    j["wall_s"] = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // The summary a resume starts from: as it will read once this checkpoint
    // is in place, so an earlier failure to write one does not travel on.
    const json written = {{"after_stage", next_stage}, {"segments_done", next_segment}, {"cycle", cycle_now}};
    j["summary"] = summary;
    j["summary"]["checkpoint"] = written;
    j["summary"].erase("checkpoint_error");
    {
      std::ofstream out(fresh / "run.json", std::ios::trunc);
      out << j.dump(2) << '\n';
      out.flush();
      if (!out) throw RunError("cannot write " + (fresh / "run.json").string());
    }
    archive::sync(fresh / "run.json");
    archive::sync(fresh);
    // Swapped in whole; wherever a kill comes, one whole checkpoint is left
    // (checkpoint_dir takes the latest of checkpoint/, .new/ and .old/).
    const fs::path current = folder.path("checkpoint"), old = folder.path("checkpoint.old");
    if (fs::exists(current)) {
      fs::remove_all(old);
      fs::rename(current, old);
    }
    fs::rename(fresh, current);
    archive::sync(folder.dir());
    fs::remove_all(old);
    summary["checkpoint"] = written;
    summary.erase("checkpoint_error");
    spdlog::info("checkpoint {} at cycle {} in {} ({:.1f} s)",
                 next_segment > 0 ? fmt::format("in stage {}, after {} of its {} segments", next_stage + 1,
                                                next_segment, segments)
                                  : fmt::format("after stage {}", next_stage),
                 cycle_now, current.string(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
  };
  // A checkpoint that cannot be written (a full disk, servers that do not
  // see the run folder) costs the chance to resume, not the run.
  const auto checkpoint = [&](std::size_t next_stage, std::size_t next_segment, const json& stage) {
    try {
      write_checkpoint(next_stage, next_segment, stage);
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception& e) {
      spdlog::warn("no checkpoint at cycle {}: {}", cycle_now, e.what());
      summary["checkpoint_error"] = e.what();
    }
    if (options.save_summary) {
      record_totals();
      options.save_summary();
    }
  };
  bool mach_stop = false;  // the flow passed Mach 0.3 after the ring had turned catastrophic
  // Set when the lattice cannot carry the flow: the run records the state it
  // failed in (a last row, snapshots, the interrupted stage, the numerics)
  // and then fails with this message.
  std::string failure;
  // More produced than the catastrophic fraction of the grains left after drilling.
  const auto past_fraction = [&] {
    return static_cast<double>(produced_total) > cat.produced_fraction * static_cast<double>(after_drilling);
  };
  for (std::size_t s = first_stage; s < sch.confining_stress_pa.size(); ++s) {
    const double sigma = sch.confining_stress_pa[s];
    v1::DemLoad load;
    load.set_kind(v1::DemLoad::KIND_RING_STRESS);
    load.set_stress_pa(sigma);
    load.set_boundary_speed_limit_m_s(c.dem.specimen.boundary_speed_limit_m_s.value_or(0.0));
    // The new stress is reached in about ten increments over the stage's first
    // `ramp` cycles: a sudden step shakes the ring (grains at metres per
    // second, the lattice past Mach 0.1) in a way the study's quasi-static
    // loading does not mean.
    LoadRamp stress_ramp(previous_sigma, sigma, std::min(ramp, per_stage));
    std::uint64_t stage_start = cycle_now;
    StageRecord st;
    st.stress = sigma;
    st.per_segment.assign(segments, 0);
    std::size_t k0 = 0;  // the first segment to run
    if (s == first_stage && first_segment > 0) {
      k0 = first_segment;
      stage_start = in_progress.at("start_cycle").get<std::uint64_t>();
      stress_ramp = LoadRamp::resumed(previous_sigma, sigma, std::min(ramp, per_stage),
                                      in_progress.at("ramp_left").get<std::uint64_t>());
      st.produced = in_progress.at("produced").get<std::uint64_t>();
      st.per_segment = in_progress.at("per_segment").get<std::vector<std::uint64_t>>();
      if (!in_progress.at("mass_drift").is_null()) st.mass_drift = in_progress.at("mass_drift").get<double>();
      // Checkpoints written before the count was kept start it from 0.
      st.unloaded = in_progress.value("boundary_unloaded", std::uint64_t{0});
      if (st.per_segment.size() != segments) throw RunError("the checkpoint's stage has another number of segments");
    }
    v1::DemStatus status;
    // The stage's stress, zones and type from the last status the run holds.
    const auto close_stage = [&] {
      st.mean_stress = status.mean_stress_pa();
      // Against the stress applied last (below sigma when a stop came during the ramp).
      const double applied = load.stress_pa();
      st.relaxation = applied > 0 ? (applied - st.mean_stress) / applied : 0.0;
      st.r_tensile = status.bonds_broken_tensile() > 0 ? std::optional(status.r_tensile_m()) : std::nullopt;
      st.r_shear = status.bonds_broken_shear() > 0 ? std::optional(status.r_shear_m()) : std::nullopt;
      st.type = sanding_type(st.per_segment);
    };
    // A stage cut short (the lattice failed, or a signal) is not one of the
    // stages: a sweep reads those as completed levels.
    // `cause`: "lattice" (the flow passed Mach 0.3) or "signal".
    const auto record_interrupted = [&](const std::string& ended_by, const char* cause) {
      close_stage();
      json j = stage_json(st);
      j["cycles_run"] = cycle_now - stage_start;
      j["ended_by"] = ended_by;
      j["cause"] = cause;
      summary["interrupted_stage"] = j;
      spdlog::info("stage {} ({:.0f} kPa) interrupted after {} cycles: {} produced ({} in all)", s + 1, sigma / 1e3,
                   cycle_now - stage_start, st.produced, produced_total);
    };
    // Production past produced_fraction makes this stage catastrophic at
    // once; with stop_at_catastrophic the run ends there, mid-stage, rather
    // than driving a collapsing ring on (grains at metres per second).
    bool stop_now = false;
    try {
      for (std::size_t k = k0; k < segments && !stop_now; ++k) {
        const double dp = sch.pressure_ramp_pa[k];
        // Equal shares; the last segment takes what the division leaves.
        const std::uint64_t share = per_stage / segments + (k + 1 == segments ? per_stage % segments : 0);
        // The outer pressure goes from the one applied (the segment before,
        // the last of the stage before, 0 Pa before the first) to dp in about
        // ten increments over the segment's first `ramp` cycles, as the
        // stress does: a step launches a sound wave that the ring focuses on
        // the cavity (Mach 0.125 after the paper case's step from 6 kPa to 0)
        // and that the nearly inviscid lattice carries for a whole segment.
        // Over at most half the segment: the drift is measured over the second.
        const double dp_from = k > 0 ? sch.pressure_ramp_pa[k - 1] : s > 0 ? sch.pressure_ramp_pa.back() : 0.0;
        LoadRamp dp_ramp(dp_from, dp, dp_from != dp ? std::min(ramp, share / 2) : 0);
        double dp_now = dp;
        if (!dp_ramp.active()) lbm.set_pressure("outer", dp);
        double segment_mass_mid = 0;
        std::uint64_t segment_done = 0;  // cycles run in this segment (a stop sets `left` to 0, not this)
        for (std::uint64_t left = share; left > 0 && !stop_now;) {
          // Erosion is checked every kErodeEvery cycles (a grain left in the
          // cavity longer would gather speed there); rows every output.every.
          std::uint64_t chunk = std::min({every, left, kErodeEvery});
          chunk = std::min({chunk, stress_ramp.max_chunk(), dp_ramp.max_chunk()});
          // Each ramp's shape follows the requests; the rounding below is a few cycles.
          load.set_stress_pa(stress_ramp.active() ? stress_ramp.advance(chunk) : sigma);
          if (dp_ramp.active()) {
            dp_now = dp_ramp.advance(chunk);
            lbm.set_pressure("outer", dp_now);
          }
          status = dem.run_coupled(chunk, load, /*frozen=*/false, kMachLimit);
          // What ran (whole exchanges of n_sub), not what was asked.
          const std::uint64_t ran = status.cycle() - cycle_now;
          cycle_now = status.cycle();
          segment_done += ran;
          left -= std::min(left, ran);
          done += ran;
          max_mach = std::max(max_mach, status.max_mach());
          row_mach = std::max(row_mach, status.max_mach());
          st.unloaded += status.boundary_unloaded();
          // Erosion: every grain whose centre is in the cavity is produced.
          dem.state(state);
          grains_now = static_cast<std::uint64_t>(state.id_size());
          inside.clear();
          for (int g = 0; g < state.id_size(); ++g) {
            if (std::hypot(state.x(g), state.y(g)) < cavity_r) {
              inside.push_back(state.id(g));
              events.row_text({std::to_string(state.cycle()), "produced", std::to_string(state.id(g)),
                               format_number(state.x(g)), format_number(state.y(g)), ""});
            }
          }
          if (!inside.empty()) {
            dem.remove(inside);
            grains_now -= inside.size();
            produced_total += inside.size();
            st.produced += inside.size();
            st.per_segment[k] += inside.size();
          }
          if (sch.stop_at_catastrophic && past_fraction()) {
            stop_now = true;
            left = 0;  // the row below is written, then the stage ends
          }
          for (int e = 0; e < status.event_cycle_size(); ++e) {
            events.row_text({std::to_string(status.event_cycle(e)), "bond_broken",
                             std::to_string(status.event_grain(e)), format_number(status.event_x(e)),
                             format_number(status.event_y(e)),
                             status.event_type(e) == v1::BOND_BREAK_TENSILE ? "tensile" : "shear"});
          }
          if (status.max_mach() > 0.1 && !mach_warned) {
            spdlog::warn("the Mach number reached {:.3f} (above 0.1) at cycle {}: compressibility errors grow; "
                         "lower the pressures or refine the lattice",
                         status.max_mach(), status.cycle());
            mach_warned = true;
          }
          // Past Mach 0.3 the run ends here. A ring that has already produced past
          // the catastrophic fraction is catastrophic at this stage (recorded as
          // such); otherwise the lattice has failed: the state is recorded and
          // the run fails after it.
          if (status.max_mach() > kMachLimit && !mach_stop && failure.empty()) {
            if (past_fraction()) {
              spdlog::warn("the Mach number reached {:.3f} at cycle {} with {} grains produced (past the catastrophic "
                           "fraction): the stage ends here and so does the run",
                           status.max_mach(), status.cycle(), produced_total);
              mach_stop = true;
            } else {
              failure = "the Mach number reached " + format_number(status.max_mach()) + " at cycle " +
                        std::to_string(status.cycle()) + " (stage " + std::to_string(s + 1) + ", " +
                        std::to_string(produced_total) + " grains produced): the lattice cannot carry this flow";
            }
            stop_now = true;
            left = 0;
          }
          // Bond breaks are reported (above) at every check; a row only every output.every.
          if (status.cycle() - last_row < every && left > 0) continue;
          last_row = status.cycle();
          TimeseriesRow row = dem_status_row(status);
          row.set("confining_stress", load.stress_pa())
              .set("pressure_difference", dp_now)
              .set("produced", static_cast<double>(produced_total))
              .set("max_mach", row_mach)
              .set("fluid_mass", status.fluid_mass_kg());
          // Drift over the second half of a constant-pressure segment, once the
          // flow has settled after the pressure step.
          if (segment_done >= share / 2) {
            if (segment_mass_mid == 0) segment_mass_mid = status.fluid_mass_kg();
            if (segment_mass_mid > 0) {
              const double drift = std::fabs(status.fluid_mass_kg() - segment_mass_mid) / segment_mass_mid;
              st.mass_drift = std::max(st.mass_drift.value_or(0.0), drift);
            }
          }
          if (status.bonds_broken_tensile() > 0) row.set("r_tensile", status.r_tensile_m());
          if (status.bonds_broken_shear() > 0) row.set("r_shear", status.r_shear_m());
          timeseries.row(row.values());
          row_mach = 0;
          // A failing run also leaves the state it failed in.
          if (fluid.due(status.cycle(), /*last=*/!failure.empty())) {
            lbm.field(field);
            fluid.write(field, status.cycle());
          }
          if (particles.due(status.cycle(), /*last=*/!failure.empty())) {
            dem.state(snapshot, /*outlines=*/true);
            particles.write(snapshot);
          }
          const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const double rate = static_cast<double>(done - done_before) / std::max(elapsed, 1e-9);
          // The cycle as in the rows (preparation included); the share done counts the schedule's alone.
          progress.update(fmt::format("sand production: stage {}/{} ({:.0f} kPa), dp {:.0f} Pa, cycle {} "
                                      "(schedule {}/{}), produced {}, {:.0f} cycles/s, {} left",
                                      s + 1, sch.confining_stress_pa.size(), sigma / 1e3, dp, status.cycle(), done,
                                      total_cycles,
                                      produced_total, rate,
                                      // `done` can pass the total by the rounding to whole exchanges.
                                      format_duration(static_cast<double>(done < total_cycles ? total_cycles - done : 0) /
                                                      std::max(rate, 1e-9))));
        }
        // After every segment the stage goes on from (its end has the
        // checkpoint below): a level of the study's case is over an hour here.
        if (!stop_now && k + 1 < segments) {
          json stage;
          stage["start_cycle"] = stage_start;
          stage["ramp_left"] = stress_ramp.left();
          stage["produced"] = st.produced;
          stage["per_segment"] = st.per_segment;
          stage["mass_drift"] = st.mass_drift ? json(*st.mass_drift) : json(nullptr);
          stage["boundary_unloaded"] = st.unloaded;
          checkpoint(s, k + 1, stage);
        }
      }
    } catch (const Interrupted& e) {
      // A signal (SIGINT, SIGTERM): the summary keeps what this process
      // holds, and nothing more is asked of the peers.
      record_interrupted(e.what(), "signal");
      publish(/*ask_dem=*/false);
      record_totals();
      throw;
    }
    previous_sigma = sigma;
    if (!failure.empty()) {
      record_interrupted(failure, "lattice");
      break;
    }
    close_stage();
    spdlog::info("stage {} ({:.0f} kPa): {} produced ({} in all), mean stress {:.4g} Pa (relaxation {:.3f}), {}",
                 s + 1, sigma / 1e3, st.produced, produced_total, st.mean_stress, st.relaxation, st.type);
    if (limited)
      spdlog::info("stage {}: the boundary speed limit left a boundary grain unloaded in {} grain-cycles", s + 1,
                   st.unloaded);
    if (!initiation && st.produced > 0) initiation = sigma;
    const bool cat_now = stop_now ||
                         past_fraction() ||
                         st.relaxation > cat.stress_relaxation;
    stages.push_back(stage_json(st));
    publish();
    if (cat_now && !catastrophic) {
      catastrophic = sigma;
      publish();
      spdlog::info("catastrophic sanding at {:.0f} kPa", sigma / 1e3);
      if (sch.stop_at_catastrophic) break;
    }
    if (mach_stop) break;
    if (s + 1 < sch.confining_stress_pa.size()) checkpoint(s + 1, 0, json(nullptr));
  }
  progress.done();

  publish();
  record_totals();
  if (!failure.empty()) throw RunError(failure);
}

}  // namespace bdl::orchestrator
