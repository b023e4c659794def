// coupled_bench: where the wall time of a coupled exchange goes, for the
// study's TWHC problem size (650 x 650 lattice at h = 0.2 mm, 2000 octagons,
// tau = 0.521), over ipc:// and tcp://127.0.0.1 in the same run.
//
//   coupled_bench [--exchanges N] [--prepare-cycles N] [--lbm-threads N]
//                 [--liggghts-script PATH]
//
// It starts lbm_server and dem_adapter (next to this executable) as separate
// processes, prepares a bonded, drilled ring (a short compaction: the timing
// does not depend on how settled it is), couples them and runs N exchanges
// under the ring load with the inner and outer pressure regions of DESIGN.md
// section 7. dem_adapter reports the split (DemStatus): LBM = inside
// lbm_server, DEM = the n_sub sub-steps, messaging = packing, transport and
// unpacking (round trip minus LBM). Then the two DEM backends side by side
// over ipc:// with the same 2000 grains as discs, unbonded (what the
// liggghts backend can model): native against LIGGGHTS (with the 2D
// monolayer script), each from the same native-prepared packing. One JSON
// object on standard output.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <thread>

#include "bdl/orchestrator/child_process.hpp"
#include "bdl/orchestrator/dem_link.hpp"
#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/test/dem_config.hpp"

namespace fs = std::filesystem;
namespace v1 = bdl::v1;
using namespace bdl::orchestrator;

namespace {

v1::LbmConfig twhc_lbm(int threads) {
  const double h = 2e-4, half = 0.065, outer = 0.060, cavity_r = 0.010;
  v1::LbmConfig c;
  c.set_spacing_m(h);
  c.set_tau(0.521);
  c.set_density_kg_m3(803);
  c.set_viscosity_m2_s(3e-5);
  c.mutable_domain()->set_x_min(-half);
  c.mutable_domain()->set_y_min(-half);
  c.mutable_domain()->set_x_max(half);
  c.mutable_domain()->set_y_max(half);
  c.set_hydraulic_radius_multiplier(0.8);
  c.set_depth_m(1.0);
  c.set_expected_velocity_m_s(0.05);
  c.set_characteristic_length_m(2.85e-3);
  c.set_threads(static_cast<std::uint32_t>(threads));
  auto* o = c.add_pressure_regions();
  o->set_name("outer");
  o->set_kind(v1::PressureRegion::KIND_FRAME);
  const double f = outer + 2e-3, i = 0.9 * cavity_r / std::sqrt(2.0);
  o->mutable_box()->set_x_min(-f);
  o->mutable_box()->set_y_min(-f);
  o->mutable_box()->set_x_max(f);
  o->mutable_box()->set_y_max(f);
  o->set_pressure_pa(1500);
  auto* in = c.add_pressure_regions();
  in->set_name("inner");
  in->set_kind(v1::PressureRegion::KIND_RECT);
  in->mutable_box()->set_x_min(-i);
  in->mutable_box()->set_y_min(-i);
  in->mutable_box()->set_x_max(i);
  in->mutable_box()->set_y_max(i);
  in->set_pressure_pa(0);
  return c;
}

struct Measure {
  std::string transport = "ipc";
  std::string backend = "native";
  bool discs = false;  // unbonded discs instead of the study's bonded octagons
  std::uint64_t exchanges = 200, prepare_cycles = 20000;
  int lbm_threads = 1;
};

nlohmann::ordered_json measure(const Measure& m, LbmLink& lbm, DemLink& dem) {
  const std::uint64_t exchanges = m.exchanges;
  const v1::ConfigureReply lc = lbm.configure(twhc_lbm(m.lbm_threads));
  v1::DemConfig dc = bdl::test::study_dem_config(2000, 500, 42);  // the study's assembly, 500 N bonds
  if (m.discs) {
    dc.mutable_particles()->set_circle(true);
    dc.clear_bond();
  }
  dem.configure(dc);
  v1::DemPrepare p;
  p.mutable_ring()->set_outer_radius_m(0.060);
  p.mutable_ring()->set_cavity_diameter_m(0.020);
  p.mutable_compaction()->set_stress_pa(12.5e3);
  p.mutable_compaction()->set_friction(0.3);
  p.mutable_compaction()->set_target_void_ratio(0.2);
  p.mutable_compaction()->set_max_cycles(m.prepare_cycles);
  p.set_bond(!m.discs);
  p.set_drill(true);
  const v1::DemPrepared prep = dem.prepare(p);
  const v1::DemCoupled cp = dem.couple(lbm.endpoint(), lc.dt_s(), std::chrono::milliseconds(30000));
  v1::DemLoad load;
  load.set_kind(v1::DemLoad::KIND_RING_STRESS);
  load.set_stress_pa(50e3);
  const std::uint64_t n = cp.sub_steps();
  const v1::DemStatus warm = dem.run_coupled(20 * n, load);  // first mappings, buffers grown
  const auto t0 = std::chrono::steady_clock::now();
  const v1::DemStatus st = dem.run_coupled(exchanges * n, load);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double k = static_cast<double>(st.exchanges() - warm.exchanges());
  const double lbm_s = (st.lbm_wall_s() - warm.lbm_wall_s()) / k;
  const double dem_s = (st.dem_wall_s() - warm.dem_wall_s()) / k;
  const double msg_s = (st.messaging_wall_s() - warm.messaging_wall_s()) / k;
  nlohmann::ordered_json j;
  j["transport"] = m.transport;
  j["backend"] = m.backend;
  j["grains"] = prep.grains();
  j["shape"] = m.discs ? "disc, unbonded" : "octagon, 500 N bonds";
  j["nx"] = lc.nx();
  j["ny"] = lc.ny();
  j["n_sub"] = n;
  j["exchanges"] = k;
  j["lbm_threads"] = m.lbm_threads;
  j["per_exchange_ms"] = {{"total", 1e3 * wall / k}, {"lbm", 1e3 * lbm_s}, {"dem", 1e3 * dem_s},
                          {"messaging", 1e3 * msg_s}};
  j["messaging_fraction"] = msg_s / (lbm_s + dem_s + msg_s);
  j["lbm_mlups"] = static_cast<double>(lc.nx()) * lc.ny() / lbm_s / 1e6;
  j["grain_steps_per_s"] = static_cast<double>(prep.grains()) * static_cast<double>(n) / dem_s;
  std::cerr << "coupled_bench: " << m.backend << " (" << j["shape"].get<std::string>() << ") over " << m.transport << ": " << j["per_exchange_ms"].dump() << " messaging "
            << 100 * j["messaging_fraction"].get<double>() << " %\n";
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"coupled exchange timing at the TWHC problem size"};
  Measure base;
  std::string script = std::string(BDL_SOURCE_DIR) + "/cases/liggghts/monolayer_2d.in";
  app.add_option("--exchanges", base.exchanges, "timed exchanges per run");
  app.add_option("--prepare-cycles", base.prepare_cycles, "compaction cycles of the ring");
  app.add_option("--lbm-threads", base.lbm_threads, "lbm_server solver threads");
  app.add_option("--liggghts-script", script, "LIGGGHTS script of the liggghts backend run (empty: skip it)");
  CLI11_PARSE(app, argc, argv);
  const fs::path bin = fs::canonical("/proc/self/exe").parent_path();
  const fs::path dir = fs::temp_directory_path() / ("bdl-coupled-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  nlohmann::ordered_json out;
  out["bench"] = "coupled_bench";
  out["runs"] = nlohmann::json::array();
  // One run over ipc:// with children in `dir` (the liggghts input when given).
  const auto ipc_run = [&](const Measure& m, std::optional<LiggghtsInput> liggghts) {
    LbmLinkOptions lo;
    lo.server_program = (bin / "lbm_server").string();
    lo.run_dir = dir.string();
    DemLinkOptions dlo;
    dlo.adapter_program = (bin / "dem_adapter").string();
    dlo.run_dir = dir.string();
    dlo.backend = m.backend;
    dlo.liggghts = std::move(liggghts);
    LbmLink lbm(lo);
    DemLink dem(dlo);
    out["runs"].push_back(measure(m, lbm, dem));
    dem.shutdown();
    lbm.shutdown();
  };
  try {
    ipc_run(base, std::nullopt);
    {
      Measure m = base;
      m.transport = "tcp";
      auto ls = spawn_tcp_server((bin / "lbm_server").string(), {}, (dir / "lbm_tcp.log").string());
      auto ds = spawn_tcp_server((bin / "dem_adapter").string(), {"--backend", "native"}, (dir / "dem_tcp.log").string());
      LbmLinkOptions lo;
      lo.endpoint = ls.endpoint;
      DemLinkOptions dlo;
      dlo.endpoint = ds.endpoint;
      LbmLink lbm(lo);
      DemLink dem(dlo);
      out["runs"].push_back(measure(m, lbm, dem));
      dem.shutdown();
      lbm.shutdown();
      ls.process.wait_for(std::chrono::seconds(10));
      ds.process.wait_for(std::chrono::seconds(10));
    }
    Measure discs = base;
    discs.discs = true;
    ipc_run(discs, std::nullopt);
    if (!script.empty()) {
      std::ifstream in(script);
      if (!in) throw std::runtime_error("cannot read the LIGGGHTS script " + script);
      LiggghtsInput li;
      li.script.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      li.script_name = script;
      discs.backend = "liggghts";
      ipc_run(discs, li);
    }
  } catch (const std::exception& e) {
    std::cerr << "coupled_bench: " << e.what() << "\n";
    fs::remove_all(dir);
    return 1;
  }
  fs::remove_all(dir);
  std::cout << out.dump() << "\n";  // one line: bench/run_all.sh reads the last JSON line
  return 0;
}
